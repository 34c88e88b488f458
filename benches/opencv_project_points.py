#!/usr/bin/env python3
"""Time cv2.projectPoints (8-coefficient rational Brown-Conrady, rvec = tvec = 0) on N points.

Usage: python3 benches/opencv_project_points.py [N] [--lattice]   (default 5,000,000)
Prints {"opencv_points_per_s": ..., ...} as one JSON line; the best of REPEATS runs counts.

--lattice: the points and camera of benches/project_points.rs instead (what
benches/project_points_vs_opencv.py compares against georay's criterion bench): point i =
(a z, 0.6 b z, z) with a = (i % 1000) / 1000 - 0.5, b = ((i / 1000) % 1000) / 1000 - 0.5,
z = 5 + i % 7; camera 1920 x 1200 px, fx = 1400, fy = 1398.5, cx = 961.3, cy = 598.7,
k1, k2, p1, p2, k3, k4, k5, k6 = -0.28, 0.09, 0.0011, -0.0007, -0.012, 0.02, -0.003, 0.001.

Points (same generator as tests/data/opencv/make_fixtures.py): numpy default_rng(SEED); directions
uniform in a cone up to 40 degrees off-axis (cos(theta) uniform), depth z uniform in [0.5, 80] m,
x = tan(theta) cos(phi) z, y = tan(theta) sin(phi) z. Camera: the fixtures' 'pinhole8'
(2048 x 1536 px, fx = fy = 1100, cx = 1021.4, cy = 770.2,
k1, k2, p1, p2, k3, k4, k5, k6 = 2.65, 1.35, -4e-4, 2e-4, 0.06, 3.02, 2.11, 0.31).
"""

import json
import sys
import time

import cv2
import numpy as np

SEED = 20240611
REPEATS = 3
K = np.array([[1100.0, 0.0, 1021.4], [0.0, 1100.0, 770.2], [0.0, 0.0, 1.0]])
D = np.array([2.65, 1.35, -4e-4, 2e-4, 0.06, 3.02, 2.11, 0.31])
# Keep in sync with benches/project_points.rs (lattice_points, camera).
LATTICE_K = np.array([[1400.0, 0.0, 961.3], [0.0, 1398.5, 598.7], [0.0, 0.0, 1.0]])
LATTICE_D = np.array([-0.28, 0.09, 0.0011, -0.0007, -0.012, 0.02, -0.003, 0.001])


def points(n):
    rng = np.random.default_rng(SEED)
    theta = np.arccos(rng.uniform(np.cos(np.deg2rad(40.0)), 1.0, n))
    phi = rng.uniform(-np.pi, np.pi, n)
    z = rng.uniform(0.5, 80.0, n)
    t = np.tan(theta)
    return np.stack([t * np.cos(phi) * z, t * np.sin(phi) * z, z], 1).reshape(-1, 1, 3)


def lattice_points(n):
    i = np.arange(n)
    a = (i % 1000) / 1000.0 - 0.5
    b = ((i // 1000) % 1000) / 1000.0 - 0.5
    z = 5.0 + (i % 7)
    return np.stack([a * z, b * z * 0.6, z], 1).reshape(-1, 1, 3)


def main():
    args = [a for a in sys.argv[1:] if a != "--lattice"]
    lattice = "--lattice" in sys.argv[1:]
    n = int(args[0]) if args else 5_000_000
    pts = lattice_points(n) if lattice else points(n)
    cam_k, cam_d = (LATTICE_K, LATTICE_D) if lattice else (K, D)
    zero = np.zeros(3)
    best_s = float("inf")
    for _ in range(REPEATS):
        start = time.perf_counter()
        cv2.projectPoints(pts, zero, zero, cam_k, cam_d)
        best_s = min(best_s, time.perf_counter() - start)
    print(json.dumps({
        "opencv_points_per_s": n / best_s,
        "points": n,
        "generator": "lattice" if lattice else "cone",
        "best_s": best_s,
        "repeats": REPEATS,
        "cv2_version": cv2.__version__,
        "cv2_threads": cv2.getNumThreads(),
    }))


if __name__ == "__main__":
    main()
