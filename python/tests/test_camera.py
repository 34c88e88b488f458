"""Camera.project against cv2.projectPoints / cv2.fisheye.projectPoints (independent
implementation of the same OpenCV models) to 1e-6 px, and its reject rules."""

import cv2
import numpy as np
import pytest

import georay

TOL_PX = 1e-6
W, H = 1600, 1200
FX, FY, CX, CY = 1000.0, 990.0, 801.3, 598.7


def camera_points(n=5000, seed=3):
    """Points in front of the camera within about 30 deg of the axis (inside every model's domain)."""
    rng = np.random.default_rng(seed)
    z = rng.uniform(1.0, 50.0, n)
    x = rng.uniform(-0.5, 0.5, n) * z
    y = rng.uniform(-0.4, 0.4, n) * z
    return np.stack([x, y, z], axis=1)


@pytest.mark.parametrize(
    "dist",
    [
        [-0.28, 0.07, 1e-3, -5e-4],
        [-0.28, 0.07, 1e-3, -5e-4, 0.01],
        [0.1, -0.05, 2e-4, 3e-4, 0.002, 0.05, -0.02, 0.004],
    ],
    ids=["4 coefficients", "5 coefficients", "8 coefficients"],
)
def test_pinhole_equals_cv2_project_points(dist):
    camera = georay.Camera.pinhole(W, H, FX, FY, CX, CY, dist)
    points = camera_points()
    uv, valid = camera.project(points)
    K = np.array([[FX, 0, CX], [0, FY, CY], [0, 0, 1]])
    expected, _ = cv2.projectPoints(points, np.zeros(3), np.zeros(3), K, np.array(dist, dtype=float))
    expected = expected.reshape(-1, 2)
    inside = (expected[:, 0] >= -0.5) & (expected[:, 0] < W - 0.5) & (expected[:, 1] >= -0.5) & (expected[:, 1] < H - 0.5)
    assert valid.sum() > 0.5 * len(points)
    np.testing.assert_array_equal(valid, inside)
    err = np.abs(uv[valid] - expected[valid]).max()
    assert err < TOL_PX, f"max |uv - cv2| = {err} px >= {TOL_PX}"
    assert np.isnan(uv[~valid]).all()


def test_world_points_through_camera_from_world_equal_cv2():
    dist = [-0.2, 0.05, 0.0, 0.0, 0.0]
    camera = georay.Camera.pinhole(W, H, FX, FY, CX, CY, dist)
    rvec = np.array([0.1, -0.2, 0.05])
    tvec = np.array([0.3, -0.1, 2.0])
    R, _ = cv2.Rodrigues(rvec)
    camera_from_world = np.eye(4)
    camera_from_world[:3, :3] = R
    camera_from_world[:3, 3] = tvec
    points_cam = camera_points(2000, seed=7)
    points_world = (points_cam - tvec) @ R  # R^T (p - t)
    uv, valid = camera.project(points_world, camera_from_world)
    K = camera.K
    expected, _ = cv2.projectPoints(points_world, rvec, tvec, K, np.array(dist))
    expected = expected.reshape(-1, 2)
    assert valid.sum() > 1000
    err = np.abs(uv[valid] - expected[valid]).max()
    assert err < TOL_PX, f"{err} px"


def test_fisheye_equals_cv2_fisheye():
    k = (-0.05, 0.01, -0.002, 0.0005)
    camera = georay.Camera.fisheye(W, H, 500.0, 500.0, CX, CY, k)
    points = camera_points(3000, seed=11)
    uv, valid = camera.project(points)
    K = np.array([[500.0, 0, CX], [0, 500.0, CY], [0, 0, 1]])
    expected, _ = cv2.fisheye.projectPoints(points.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, np.array(k))
    expected = expected.reshape(-1, 2)
    assert valid.all()
    err = np.abs(uv - expected).max()
    assert err < TOL_PX, f"{err} px"


def test_equirectangular_round_trip_and_reasons():
    camera = georay.Camera.equirectangular(2000, 1000)
    points = camera_points(500, seed=5)
    uv, valid = camera.project(points)
    assert valid.all()
    rays = camera.pixel_to_ray(uv)
    expected = points / np.linalg.norm(points, axis=1, keepdims=True)
    assert np.abs(rays - expected).max() < 1e-9


def test_reject_reasons_are_named():
    camera = georay.Camera.pinhole(640, 480, 500, 500, 319.5, 239.5, max_range_m=100.0)
    points = np.array([[0, 0, 5.0], [0, 0, -5.0], [4.0, 0, 5.0], [0, 0, 500.0]])
    uv, valid = camera.project(points)
    assert valid.tolist() == [True, False, False, False]
    np.testing.assert_allclose(uv[0], [319.5, 239.5], atol=1e-12)
    assert camera.reject_reasons(points) == ["", "behind_camera", "outside_image", "beyond_range"]


def test_pixel_to_ray_inverts_project():
    camera = georay.Camera.pinhole(W, H, FX, FY, CX, CY, [-0.28, 0.07, 1e-3, -5e-4])
    points = camera_points(1000, seed=9)
    uv, valid = camera.project(points)
    rays = camera.pixel_to_ray(uv[valid])
    expected = points[valid] / np.linalg.norm(points[valid], axis=1, keepdims=True)
    assert np.abs(rays - expected).max() < 1e-9


def test_float32_and_strided_inputs_give_the_same_pixels():
    camera = georay.Camera.pinhole(W, H, FX, FY, CX, CY)
    points = camera_points(100)
    uv, _ = camera.project(points)
    wide = np.zeros((100, 6))
    wide[:, ::2] = points  # a strided (non-contiguous) view
    uv_strided, _ = camera.project(wide[:, ::2])
    np.testing.assert_array_equal(uv, uv_strided)
    uv_fortran, _ = camera.project(np.asfortranarray(points))
    np.testing.assert_array_equal(uv, uv_fortran)
    uv32, _ = camera.project(points.astype(np.float32))
    assert np.nanmax(np.abs(uv32 - uv)) < 1e-3
