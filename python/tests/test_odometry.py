"""`georay.odometry` on a short simulated sequence against the simulator's exact truth (poses.txt),
and the same trajectory as the CLI's on the same input."""

import pathlib
import subprocess

import numpy as np
import pytest

import georay
from test_register import georay_bin

SCANS = 40  # 40 m of the straight corridor drive at 10 m/s, VLP-16


@pytest.fixture(scope="module")
def sequence(tmp_path_factory):
    out = tmp_path_factory.mktemp("sequence")
    subprocess.run(
        [georay_bin(), "sim", "--scene", "sequence", "--path", "corridor", "--length-m", str(SCANS),
         "--out", str(out), "--json"],
        check=True, capture_output=True,
    )
    return out


def kitti_rows(path):
    return np.loadtxt(path).reshape(-1, 3, 4)


def test_odometry_follows_the_simulated_truth_and_equals_the_cli(sequence, tmp_path):
    summary, trajectory = georay.odometry(sequence, tmp_path / "py")
    truth = kitti_rows(sequence / "poses.txt")
    n = summary["scans"]
    assert n == len(truth) and summary["registered"] == n - 1 and summary["mode"] == "lidar_inertial"
    poses = trajectory.matrices()
    assert poses.shape == (n, 4, 4)
    np.testing.assert_allclose(trajectory.times_s, np.loadtxt(sequence / "times.txt")[:n])
    # Both start at the identity (lidar0_from_lidar); the end point within 1 % of the distance driven.
    driven_m = np.sum(np.linalg.norm(np.diff(truth[:, :, 3], axis=0), axis=1))
    end_error_m = np.linalg.norm(poses[-1, :3, 3] - truth[-1, :, 3])
    assert driven_m > 30 and end_error_m < 0.01 * driven_m, (end_error_m, driven_m)
    for name in summary["outputs"]:
        assert (tmp_path / "py" / name).is_file(), name
    np.testing.assert_allclose(kitti_rows(tmp_path / "py" / "trajectory.kitti.txt"), poses[:, :3, :], atol=1e-8)
    subprocess.run([georay_bin(), "odometry", str(sequence), "--out", str(tmp_path / "cli"), "--json"],
                   check=True, capture_output=True)
    cli = (tmp_path / "cli" / "trajectory.kitti.txt").read_text()
    assert cli == (tmp_path / "py" / "trajectory.kitti.txt").read_text()


def test_odometry_bad_arguments_raise(sequence, tmp_path):
    with pytest.raises(georay.FormatError):
        georay.odometry(tmp_path / "missing", tmp_path / "out")
    with pytest.raises(georay.InvalidInputError):
        georay.odometry(sequence, tmp_path / "out", imu=sequence / "imu.csv", lidar_only=True)
    with pytest.raises(georay.InvalidInputError):
        georay.odometry(sequence, tmp_path / "out", voxel_m=float("nan"))


def test_odometry_reads_the_project_file_as_the_cli_does(sequence, tmp_path):
    project = sequence / "project.toml"
    summary, _ = georay.odometry(project, tmp_path / "py", scans=10)
    assert summary["input"] == str(project) and summary["scans"] == 10
    cli = subprocess.run([georay_bin(), "odometry", str(project), "--out", str(tmp_path / "cli"), "--scans", "10",
                          "--json"], check=True, capture_output=True, text=True)
    assert '"input": "%s"' % project in cli.stdout
    assert (tmp_path / "cli" / "trajectory.kitti.txt").read_text() == (tmp_path / "py" / "trajectory.kitti.txt").read_text()
    with pytest.raises(georay.Error):
        georay.odometry(project, tmp_path / "bad", lidar="no_such_lidar")
