"""Trajectory.read / pose_at against the files' own numbers (parsed here with numpy) and the
SBET sample's decoded values."""

import numpy as np
import pytest

import georay
from conftest import shared_data


def quat_xyzw_to_matrix(q):
    x, y, z, w = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def test_tum_poses_at_stamps_and_between():
    path = shared_data("evo_test_trajectories") / "fr2_desk_groundtruth.txt"
    rows = np.loadtxt(path, comments="#")
    # The file repeats one stamp; the reader keeps the later pose of a repeated time (and warns).
    repeated = np.flatnonzero(np.diff(rows[:, 0]) <= 0)
    assert len(repeated) == 1
    rows = np.delete(rows, repeated, axis=0)
    traj = georay.Trajectory.read(path)
    assert traj.format == "tum" and len(traj) == len(rows)
    np.testing.assert_array_equal(traj.times_s, rows[:, 0])
    picks = [0, 17, len(rows) - 1]
    poses = traj.pose_at(rows[picks, 0])
    for pose, row in zip(poses, rows[picks]):
        np.testing.assert_allclose(pose[:3, 3], row[1:4], atol=1e-12)
        np.testing.assert_allclose(pose[:3, :3], quat_xyzw_to_matrix(row[4:8]), atol=1e-12)
        np.testing.assert_array_equal(pose[3], [0, 0, 0, 1])
    # Half-way between two stamps the position is the mean (linear interpolation).
    mid = traj.pose_at(0.5 * (rows[10, 0] + rows[11, 0]))
    assert mid.shape == (4, 4)
    np.testing.assert_allclose(mid[:3, 3], 0.5 * (rows[10, 1:4] + rows[11, 1:4]), atol=1e-12)
    with pytest.raises(georay.TimeOutOfRangeError):
        traj.pose_at(rows[-1, 0] + 1.0)


def test_kitti_with_times_and_euroc():
    folder = shared_data("evo_test_trajectories")
    traj = georay.Trajectory.read(folder / "KITTI_00_gt.txt", times=folder / "KITTI_00_gt_times.txt")
    rows = np.loadtxt(folder / "KITTI_00_gt.txt")
    times = np.loadtxt(folder / "KITTI_00_gt_times.txt")
    assert len(traj) == 4541
    np.testing.assert_allclose(traj.pose_at(times[100])[:3, :], rows[100].reshape(3, 4), atol=1e-9)
    euroc = georay.Trajectory.read(folder / "V102_groundtruth.csv")
    data = np.loadtxt(folder / "V102_groundtruth.csv", delimiter=",", comments="#")
    np.testing.assert_allclose(euroc.positions_m[5], data[5, 1:4], atol=1e-12)
    np.testing.assert_allclose(euroc.times_s[5], data[5, 0] * 1e-9, rtol=1e-15)


def test_sbet_sample_times():
    traj = georay.Trajectory.read(shared_data("pdal_las_sbet_samples") / "sbet" / "2-points.sbet")
    assert traj.format == "sbet"
    np.testing.assert_allclose(traj.times_s, [151631.00284, 151631.00783], atol=1e-5)


def test_arrays_constructor_round_trips():
    times = np.array([0.0, 1.0, 2.0])
    positions = np.array([[0, 0, 0], [1, 2, 3], [2, 4, 6.0]])
    quats = np.array([[0, 0, 0, 1.0], [0, 0, np.sin(0.25), np.cos(0.25)], [0, 0, np.sin(0.5), np.cos(0.5)]])
    traj = georay.Trajectory(times, positions, quats)
    np.testing.assert_allclose(traj.quaternions_xyzw, quats, atol=1e-15)
    pose = traj.pose_at(0.5)
    # slerp half-way to a 0.5 rad yaw: 0.25 rad.
    np.testing.assert_allclose(pose[:3, :3], quat_xyzw_to_matrix(np.array([0, 0, np.sin(0.125), np.cos(0.125)])),
                               atol=1e-12)
    np.testing.assert_allclose(traj.matrices()[2][:3, 3], [2, 4, 6])
