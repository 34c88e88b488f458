"""register() on the real koide pair (small_gicp's data): within the tolerance the Rust test of
the same library call holds (0.05 m, 0.5 deg of small_gicp's T_target_source), and equal to the
`georay register --json` CLI's matrix on the same files (same library, same defaults)."""

import json
import os
import threading
import pathlib
import subprocess

import numpy as np
import pytest

import georay
from conftest import REPO, shared_data

TRANSLATION_TOL_M = 0.05
ROTATION_TOL_DEG = 0.5


def pose_error(estimate, reference):
    d = np.linalg.inv(reference) @ estimate
    angle = np.degrees(np.arccos(np.clip((np.trace(d[:3, :3]) - 1) / 2, -1, 1)))
    return np.linalg.norm(d[:3, 3]), angle


@pytest.fixture(scope="module")
def koide():
    folder = shared_data("koide_gicp_pair")
    source = georay.read_points(folder / "source.ply")["xyz"]
    target = georay.read_points(folder / "target.ply")["xyz"]
    reference = np.loadtxt(folder / "T_target_source.txt")
    return folder, source, target, reference


def georay_bin():
    """The CLI beside the wheel's build (scripts/python_test.sh builds it and sets GEORAY_BIN)."""
    path = os.environ.get("GEORAY_BIN")
    if path:
        assert pathlib.Path(path).is_file(), f"GEORAY_BIN={path} is missing"
        return path
    default = REPO / "target" / "release" / "georay"
    if not default.is_file():
        pytest.skip("no georay CLI built and GEORAY_BIN unset")
    return str(default)


@pytest.mark.parametrize("method", ["plane", "point"])
def test_koide_pair_within_the_reference_and_equal_to_the_cli(koide, method):
    folder, source, target, reference = koide
    result = georay.register(source, target, method=method, backend="cpu")
    t_m, r_deg = pose_error(result.target_from_source, reference)
    assert t_m < TRANSLATION_TOL_M and r_deg < ROTATION_TOL_DEG, f"{t_m} m, {r_deg} deg"
    assert result.converged and not result.degenerate, result
    assert 0.5 < result.fitness <= 1.0 and 0 < result.inlier_rmse < 0.25
    out = subprocess.run(
        [georay_bin(), "register", str(folder / "source.ply"), str(folder / "target.ply"), "--method", method,
         "--backend", "cpu", "--json"],
        check=True, capture_output=True, text=True,
    )
    cli = json.loads(out.stdout)
    cli_matrix = np.array(cli["target_from_source_matrix"])
    cli_t, cli_r = pose_error(cli_matrix, reference)
    # The CLI prints 9 decimals: the same pose to that precision, and the same error.
    np.testing.assert_allclose(result.target_from_source, cli_matrix, rtol=0, atol=2e-9)
    assert abs(t_m - cli_t) < 1e-6 and abs(r_deg - cli_r) < 1e-5
    assert result.iterations == cli["result"]["iterations"]
    assert result.fitness == pytest.approx(cli["result"]["fitness"], rel=1e-12)


def test_known_synthetic_transform_is_recovered():
    rng = np.random.default_rng(5)
    # A room-like scene: three orthogonal walls and a floor, so every direction is constrained.
    n = 4000
    u, v = rng.uniform(0, 10, (2, n))
    target = np.concatenate([
        np.stack([u, v, np.zeros(n)], 1), np.stack([u, np.zeros(n), v * 0.4], 1),
        np.stack([np.zeros(n), u, v * 0.4], 1), np.stack([u, np.full(n, 10.0), v * 0.4], 1),
    ])
    angle = np.radians(3.0)
    truth = np.eye(4)
    truth[:3, :3] = [[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]]
    truth[:3, 3] = [0.3, -0.2, 0.05]
    source = (target - truth[:3, 3]) @ truth[:3, :3]  # source = truth^-1 * target
    result = georay.register(source, target, voxel_m=0.2)
    t_m, r_deg = pose_error(result.target_from_source, truth)
    # Voxel centroids of random samples are not the samples: a few millimetres of bias remain.
    assert t_m < 5e-3 and r_deg < 0.05, (t_m, r_deg)
    # The caller's arrays are borrowed, never written.
    assert np.array_equal(source, (target - truth[:3, 3]) @ truth[:3, :3])
    d = result.as_dict()
    assert d["result"]["converged"] is True and d["backend"] in ("cpu", "gpu")


def test_register_releases_the_gil(koide):
    """While register runs on a worker thread, the main thread keeps running Python code."""
    _, source, target, _ = koide
    started, done = threading.Event(), threading.Event()

    def work():
        started.set()
        georay.register(source, target, backend="cpu")
        done.set()

    worker = threading.Thread(target=work)
    worker.start()
    started.wait()
    ticks = 0
    while not done.is_set():
        ticks += 1
    worker.join()
    # Holding the GIL for the whole call would leave this loop a few switch intervals (5 ms each)
    # of a call that takes ~0.1 s; released, it spins freely (millions of iterations).
    assert ticks > 100_000, ticks
