#!/usr/bin/env python3
"""Python call overhead of georay's bindings, against the same library work timed in Rust, and the
peers' Python calls on the same data in the same run.

    pip install numpy opencv-python-headless small-gicp  (+ the georay wheel: scripts/python_test.sh)
    python3 benches/python_overhead.py [--reps 7] [--points 1000000] [--json]

Work measured (median of --reps, the variants interleaved per repetition so load drift hits all;
Python and Rust alternate which runs first):
  * register on the koide pair (GEORAY_DATA/koide_gicp_pair, source.ply -> target.ply), backend cpu,
    register()'s defaults (multi-scale point-to-plane, voxel 0.25 m):
      - `georay.register(source, target)` from Python (float64 C-contiguous arrays: borrowed);
      - the same library call timed in Rust inside the module (`georay._georay._rust_register_s`: the
        clouds converted once before the clock, no Python in the loop);
      - small_gicp's `align` (PLANE_ICP and GICP, its own preprocessing included, downsampling 0.25 m,
        max correspondence 0.75 m, 50 iterations, all cores): a peer's Python call, not the same algorithm.
  * projection of --points points (camera frame, in front, within the image) through an OpenCV pinhole
    with 5 distortion coefficients, 1600 x 1200:
      - `Camera.project(points)` from Python -> (uv, valid);
      - the same library call (`fusion::project_batch::project_points_f64`, output buffers allocated
        per call) timed in Rust (`georay._georay._rust_project_s`);
      - `cv2.projectPoints(points, 0, 0, K, dist)` (OpenCV's own Python call; single-threaded).
Overhead = (Python - Rust) / Rust, of the medians and of the minima (the least disturbed runs on a
loaded machine). The goal is < 5 %.
"""

import argparse
import json
import os
import pathlib
import statistics
import sys
import time

import numpy as np

import georay
from georay import _georay

REPO = pathlib.Path(__file__).resolve().parents[1]


def timed(fn):
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def data_dir():
    root = pathlib.Path(os.environ.get("GEORAY_DATA", REPO.parent / "shared" / "data"))
    folder = root / "koide_gicp_pair"
    if not folder.is_dir():
        sys.exit(f"{folder} is missing (set GEORAY_DATA)")
    return folder


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=7)
    parser.add_argument("--points", type=int, default=1_000_000)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()

    folder = data_dir()
    source = georay.read_points(folder / "source.ply")["xyz"]
    target = georay.read_points(folder / "target.ply")["xyz"]
    assert _georay._borrows_points(source) and _georay._borrows_points(target)
    times = {k: [] for k in ["register_python", "register_rust", "small_gicp_plane_icp", "small_gicp_gicp",
                             "project_python", "project_rust", "cv2_project_points"]}
    try:
        import small_gicp
    except ImportError:
        small_gicp = None
    import cv2

    rng = np.random.default_rng(1)
    n = args.points
    z = rng.uniform(1.0, 60.0, n)
    points = np.stack([rng.uniform(-0.7, 0.7, n) * z, rng.uniform(-0.5, 0.5, n) * z, z], axis=1)
    dist = np.array([-0.28, 0.07, 1e-3, -5e-4, 0.01])
    camera = georay.Camera.pinhole(1600, 1200, 1000.0, 1000.0, 799.5, 599.5, dist)
    K = camera.K

    # Warm-up: rayon's pool, page faults, caches.
    georay.register(source, target, backend="cpu")
    camera.project(points)
    cv2.projectPoints(points, np.zeros(3), np.zeros(3), K, dist)
    results = {}
    def python_register():
        times["register_python"].append(timed(lambda: results.setdefault("r", georay.register(
            source, target, backend="cpu"))))

    def rust_register():
        times["register_rust"].extend(_georay._rust_register_s(source, target, 1, "cpu"))

    def python_project():
        times["project_python"].append(timed(lambda: camera.project(points)))

    def rust_project():
        times["project_rust"].extend(_georay._rust_project_s(camera, points, 1))

    for rep in range(args.reps):
        # Python and Rust alternate which goes first (ABBA), so neither always follows the peers.
        pairs = [(python_register, rust_register), (python_project, rust_project)]
        for first, second in pairs:
            (first if rep % 2 == 0 else second)()
            (second if rep % 2 == 0 else first)()
        if small_gicp is not None:
            for key, kind in [("small_gicp_plane_icp", "PLANE_ICP"), ("small_gicp_gicp", "GICP")]:
                times[key].append(timed(lambda: small_gicp.align(
                    target, source, registration_type=kind, downsampling_resolution=0.25,
                    max_correspondence_distance=0.75, num_threads=os.cpu_count(), max_iterations=50)))
        times["cv2_project_points"].append(timed(lambda: cv2.projectPoints(points, np.zeros(3), np.zeros(3), K,
                                                                           dist)))
    med = {k: statistics.median(v) for k, v in times.items() if v}
    best = {k: min(v) for k, v in times.items() if v}
    uv, valid = camera.project(points)
    expected, _ = cv2.projectPoints(points, np.zeros(3), np.zeros(3), K, dist)
    agree_px = float(np.abs(uv[valid] - expected.reshape(-1, 2)[valid]).max())
    out = {
        "cores": os.cpu_count(),
        "reps": args.reps,
        "koide_points": [len(source), len(target)],
        "project_points": n,
        "median_s": med,
        "min_s": best,
        "register_overhead_percent_of_min": 100 * (best["register_python"] - best["register_rust"]) / best["register_rust"],
        "project_overhead_percent_of_min": 100 * (best["project_python"] - best["project_rust"]) / best["project_rust"],
        "register_overhead_percent": 100 * (med["register_python"] - med["register_rust"]) / med["register_rust"],
        "project_overhead_percent": 100 * (med["project_python"] - med["project_rust"]) / med["project_rust"],
        "project_valid": int(valid.sum()),
        "project_max_abs_diff_vs_cv2_px": agree_px,
        "register_result": repr(results["r"]),
    }
    if args.json:
        print(json.dumps(out, indent=1))
        return
    print(f"{out['cores']} cores, median of {args.reps} (interleaved)")
    print(f"register, koide pair ({len(source)} -> {len(target)} points), backend cpu:")
    print(f"  georay.register (Python)    {med['register_python'] * 1e3:9.1f} ms")
    print(f"  same library call in Rust   {med['register_rust'] * 1e3:9.1f} ms   overhead "
          f"{out['register_overhead_percent']:+.2f} % (goal < 5 %; of the minima "
          f"{out['register_overhead_percent_of_min']:+.2f} %)")
    for key in ["small_gicp_plane_icp", "small_gicp_gicp"]:
        if key in med:
            print(f"  {key:<27} {med[key] * 1e3:9.1f} ms")
    print(f"projection of {n} points (pinhole + 5 distortion coefficients):")
    print(f"  Camera.project (Python)     {med['project_python'] * 1e3:9.1f} ms")
    print(f"  same library call in Rust   {med['project_rust'] * 1e3:9.1f} ms   overhead "
          f"{out['project_overhead_percent']:+.2f} % (goal < 5 %; of the minima "
          f"{out['project_overhead_percent_of_min']:+.2f} %)")
    print(f"  cv2.projectPoints           {med['cv2_project_points'] * 1e3:9.1f} ms   "
          f"(max |uv - cv2| {agree_px:.2e} px over {out['project_valid']} valid points)")


if __name__ == "__main__":
    main()
