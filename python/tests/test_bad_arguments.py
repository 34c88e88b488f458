"""Bad arguments raise clear exceptions (TypeError / georay.InvalidInputError, a ValueError) that
name the argument, never crash the interpreter; library errors keep the CLI's message."""

import numpy as np
import pytest

import georay

CAMERA = georay.Camera.pinhole(640, 480, 500, 500, 319.5, 239.5)


def test_wrong_dtype_is_a_type_error():
    with pytest.raises(TypeError, match=r"points must be a float64 .* got dtype int64"):
        CAMERA.project(np.zeros((4, 3), dtype=np.int64))
    with pytest.raises(TypeError, match="source_xyz"):
        georay.register(np.array([["a", "b", "c"]]), np.zeros((3, 3)))


def test_wrong_shape_nan_and_empty_are_value_errors():
    with pytest.raises(georay.InvalidInputError, match=r"points must have shape \(N, 3\), got \[4, 2\]"):
        CAMERA.project(np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"points must have shape \(N, 3\), got \[3\]"):
        CAMERA.project(np.zeros(3))
    bad = np.ones((5, 3))
    bad[3, 1] = np.nan
    with pytest.raises(georay.InvalidInputError, match=r"points\[3\] is not finite"):
        CAMERA.project(bad)
    with pytest.raises(ValueError, match="target_xyz is empty"):
        georay.register(np.ones((10, 3)), np.zeros((0, 3)))
    with pytest.raises(ValueError, match=r"pose_at|times\[1\] is not finite"):
        georay.Trajectory(np.array([0.0, 1.0]), np.zeros((2, 3)), np.array([[0, 0, 0, 1.0]] * 2)).pose_at([0.5, np.inf])


def test_invalid_options_name_the_choices():
    with pytest.raises(georay.InvalidInputError, match='backend must be "cpu", "gpu" or "auto"'):
        georay.register(np.random.rand(100, 3), np.random.rand(100, 3), backend="tpu")
    with pytest.raises(georay.InvalidInputError, match="OpenCV distortion needs 4, 5 or 8 coefficients"):
        georay.Camera.pinhole(640, 480, 500, 500, 319.5, 239.5, [0.1, 0.2, 0.3])
    with pytest.raises(georay.InvalidInputError, match="not a rotation"):
        georay.register(np.random.rand(100, 3), np.random.rand(100, 3), init=np.ones((4, 4)))


def test_library_errors_are_georay_errors_with_the_cli_message(tmp_path):
    missing = tmp_path / "missing.laz"
    with pytest.raises(georay.IoError) as info:
        georay.read_points(missing)
    assert str(missing) in str(info.value)
    assert isinstance(info.value, georay.Error) and isinstance(info.value, OSError)
    with pytest.raises(georay.UnsupportedError, match=r"unsupported: point cloud extension"):
        georay.read_points(tmp_path / "points.xyz")
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\nend_header\n\x00")
    with pytest.raises(georay.FormatError, match="bad.ply"):
        georay.read_points(bad)
    traj = georay.Trajectory(np.array([0.0, 1.0]), np.zeros((2, 3)), np.array([[0, 0, 0, 1.0]] * 2))
    with pytest.raises(georay.TimeOutOfRangeError, match=r"time 2.000000 s is outside the trajectory span"):
        traj.pose_at(2.0)
    with pytest.raises(georay.UnsupportedError, match="point cloud output needs a .las, .laz, .ply or .bin name"):
        georay.write_points(tmp_path / "out.pcd", {"xyz": np.zeros((2, 3))})


def test_write_points_checks_columns(tmp_path):
    xyz = np.zeros((3, 3))
    with pytest.raises(georay.InvalidInputError, match="intensity has 2 values for 3 points"):
        georay.write_points(tmp_path / "a.las", {"xyz": xyz, "intensity": np.array([1, 2], dtype=np.uint16)})
    with pytest.raises(georay.InvalidInputError, match=r"classification has values -1\.\.4, outside uint8"):
        georay.write_points(tmp_path / "a.las", {"xyz": xyz, "classification": np.array([-1, 2, 4])})
    with pytest.raises(TypeError, match="intensity must be an integer array"):
        georay.write_points(tmp_path / "a.las", {"xyz": xyz, "intensity": np.array([0.5, 1, 2])})
    with pytest.raises(georay.InvalidInputError, match='points has no "xyz" key'):
        georay.write_points(tmp_path / "a.las", {})
    assert not list(tmp_path.iterdir()), "nothing is left behind"


def test_backend_gpu_without_adapter_or_with_lavapipe_is_clear():
    info = georay.device_info("auto")
    assert info["backend"] in ("cpu", "gpu")
    try:
        gpu = georay.device_info("gpu")
    except georay.NoAdapterError as e:
        assert "no GPU adapter found" in str(e)
    else:
        assert gpu["backend"] == "gpu" and gpu["adapter"]


def test_the_message_is_the_one_the_cli_prints(tmp_path):
    import subprocess

    from test_register import georay_bin

    bad = tmp_path / "truncated.ply"
    bad.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\nproperty float y\n"
                    b"property float z\nend_header\n" + bytes(20))
    with pytest.raises(georay.FormatError) as info:
        georay.read_points(bad)
    cli = subprocess.run([georay_bin(), "inspect", str(bad)], capture_output=True, text=True)
    assert cli.returncode == 3
    assert str(info.value) in cli.stderr, (str(info.value), cli.stderr)


def test_float64_c_contiguous_points_are_borrowed_others_converted():
    from georay import _georay

    assert _georay._borrows_points(np.zeros((4, 3)))
    assert not _georay._borrows_points(np.zeros((4, 3), order="F"))
    assert not _georay._borrows_points(np.zeros((4, 3), dtype=np.float32))
    # A list becomes one float64 array through numpy.asarray, which is then used without a second copy.
    assert _georay._borrows_points([[0.0, 0.0, 1.0]])
