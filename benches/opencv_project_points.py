#!/usr/bin/env python3
"""Time cv2.projectPoints (8-coefficient rational Brown-Conrady, rvec = tvec = 0) on N points.

Usage: python3 benches/opencv_project_points.py [N]   (default 5,000,000)
Prints {"opencv_points_per_s": ..., ...} as one JSON line; the best of REPEATS runs counts.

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


def points(n):
    rng = np.random.default_rng(SEED)
    theta = np.arccos(rng.uniform(np.cos(np.deg2rad(40.0)), 1.0, n))
    phi = rng.uniform(-np.pi, np.pi, n)
    z = rng.uniform(0.5, 80.0, n)
    t = np.tan(theta)
    return np.stack([t * np.cos(phi) * z, t * np.sin(phi) * z, z], 1).reshape(-1, 1, 3)


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 5_000_000
    pts = points(n)
    zero = np.zeros(3)
    best_s = float("inf")
    for _ in range(REPEATS):
        start = time.perf_counter()
        cv2.projectPoints(pts, zero, zero, K, D)
        best_s = min(best_s, time.perf_counter() - start)
    print(json.dumps({
        "opencv_points_per_s": n / best_s,
        "points": n,
        "best_s": best_s,
        "repeats": REPEATS,
        "cv2_version": cv2.__version__,
        "cv2_threads": cv2.getNumThreads(),
    }))


if __name__ == "__main__":
    main()
