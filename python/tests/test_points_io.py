"""read_points equals laspy on PDAL's LAS/LAZ samples; numpy -> file -> numpy round trips in every
format georay writes; PLY/PCD of the koide pair read the same points."""

import laspy
import numpy as np
import pytest

import georay
from conftest import shared_data

LAS_FILES = ["autzen_trim.las", "autzen_trim.laz", "simple.las", "simple.laz", "extrabytes.las", "4_6_crop.las",
             "mvk-thin.las", "test1_4.las"]


@pytest.mark.parametrize("name", LAS_FILES)
def test_read_points_equals_laspy(name):
    path = shared_data("pdal_las_sbet_samples") / "las" / name
    ours = georay.read_points(path)
    las = laspy.read(path)
    xyz = np.stack([las.x, las.y, las.z], axis=1)
    assert ours["xyz"].shape == xyz.shape and ours["xyz"].dtype == np.float64
    # Both apply the header's scale and offset to the same integers: equal to the last bit.
    np.testing.assert_array_equal(ours["xyz"], xyz)
    np.testing.assert_array_equal(ours["intensity"], np.asarray(las.intensity))
    np.testing.assert_array_equal(ours["classification"], np.asarray(las.classification))
    np.testing.assert_array_equal(ours["return_number"], np.asarray(las.return_number))
    np.testing.assert_array_equal(ours["number_of_returns"], np.asarray(las.number_of_returns))
    dims = set(las.point_format.dimension_names)
    if "gps_time" in dims:
        np.testing.assert_array_equal(ours["gps_time"], np.asarray(las.gps_time))
    if "red" in dims:
        rgb = np.stack([las.red, las.green, las.blue], axis=1)
        np.testing.assert_array_equal(ours["rgb"], rgb)
    for dim in las.point_format.extra_dimensions:
        values = np.asarray(las[dim.name])
        if dim.name == "Reserved" and dim.name not in ours:
            # extrabytes.las declares it as undocumented bytes (LAS data type 0), which georay
            # keeps out of its fields; laspy shows them as 7 uint8.
            continue
        # Array fields (LAS data types 11-30) are split into name[0], name[1], ...
        columns = [dim.name] if values.ndim == 1 else [f"{dim.name}[{i}]" for i in range(values.shape[1])]
        for i, key in enumerate(columns):
            want = values if values.ndim == 1 else values[:, i]
            np.testing.assert_array_equal(ours[key], want, err_msg=key)


def test_ply_and_pcd_of_the_koide_pair_hold_the_same_points():
    folder = shared_data("koide_gicp_pair")
    ply = georay.read_points(folder / "source.ply")
    pcd = georay.read_points(folder / "fast_gicp_251371071.pcd")
    assert ply["xyz"].shape == (69792, 3)
    np.testing.assert_array_equal(ply["xyz"], pcd["xyz"])


def cloud(n=1000, seed=1):
    rng = np.random.default_rng(seed)
    return {
        "xyz": np.round(rng.uniform(-50, 50, (n, 3)), 3),
        "intensity": rng.integers(0, 65535, n).astype(np.uint16),
        "gps_time": np.sort(rng.uniform(1e5, 1e5 + 10, n)),
        "rgb": rng.integers(0, 65535, (n, 3)).astype(np.uint16),
        "classification": rng.integers(0, 31, n).astype(np.uint8),
        "return_number": np.ones(n, dtype=np.uint8),
        "number_of_returns": np.ones(n, dtype=np.uint8),
        "range_m": rng.uniform(0, 100, n).astype(np.float32),
        "ring": rng.integers(0, 64, n).astype(np.uint16),
    }


@pytest.mark.parametrize("ext", ["las", "laz"])
def test_las_round_trip_and_laspy_agrees(tmp_path, ext):
    points = cloud()
    path = tmp_path / f"cloud.{ext}"
    georay.write_points(path, points)
    back = georay.read_points(path)
    # LAS stores millimetre integers: the 3-decimal input survives exactly.
    np.testing.assert_allclose(back["xyz"], points["xyz"], rtol=0, atol=1e-9)
    for key in ["intensity", "gps_time", "rgb", "classification", "return_number", "number_of_returns", "range_m",
                "ring"]:
        np.testing.assert_array_equal(back[key], points[key], err_msg=key)
        assert back[key].dtype == points[key].dtype, key
    las = laspy.read(path)
    np.testing.assert_allclose(np.stack([las.x, las.y, las.z], axis=1), points["xyz"], atol=1e-9)
    np.testing.assert_array_equal(np.asarray(las["range_m"]), points["range_m"])


def test_ply_round_trip_keeps_every_field(tmp_path):
    points = cloud()
    points["xyz"] = np.random.default_rng(4).normal(size=(1000, 3))  # PLY stores doubles unrounded
    path = tmp_path / "cloud.ply"
    georay.write_points(path, points)
    back = georay.read_points(path)
    np.testing.assert_array_equal(back["xyz"], points["xyz"])
    for key in ["intensity", "range_m", "ring"]:
        np.testing.assert_array_equal(back[key], points[key], err_msg=key)
    # PLY colour is uchar: 16-bit colour is stored as round(c / 257) and read back times 257.
    np.testing.assert_array_equal(back["rgb"], np.rint(points["rgb"] / 257).astype(np.uint16) * 257)


def test_kitti_bin_round_trip(tmp_path):
    rng = np.random.default_rng(2)
    xyz = rng.normal(size=(500, 3)).astype(np.float32).astype(np.float64)
    reflectance = rng.uniform(0, 1, 500).astype(np.float32)
    path = tmp_path / "000000.bin"
    georay.write_points(path, {"xyz": xyz, "reflectance": reflectance})
    raw = np.fromfile(path, dtype=np.float32).reshape(-1, 4)  # the KITTI layout, read independently
    np.testing.assert_array_equal(raw[:, :3], xyz.astype(np.float32))
    np.testing.assert_array_equal(raw[:, 3], reflectance)
    back = georay.read_points(path)
    np.testing.assert_array_equal(back["xyz"], xyz)
    np.testing.assert_array_equal(back["reflectance"], reflectance)
