#!/usr/bin/env python3
"""An independent KITTI odometry metric written from the devkit's definition
(devkit_odometry/cpp/evaluate_odometry.cpp), making kitti_metric_reference.json for
tests/integration/eval_kitti_metric.rs. Needs numpy only.

    python3 tests/data/eval/kitti_metric_reference.py [../shared/data/evo_test_trajectories]

Definition: distances along the ground truth (sum of frame-to-frame translation norms); for every
10th first frame and each length L in 100..800 m, the last frame is the first whose distance exceeds
dist[first] + L (no segment when there is none); with 4x4 poses and general matrix inverses,
E = inv(inv(P_first) P_last) inv(G_first) G_last; t_err = |t_E| / L, r_err = acos(clamp((tr(R_E) - 1) / 2, -1, 1)) / L.
Averages are over segments (per length, and over all segments); reported as percent and deg/100 m.

Cases: a synthetic pair defined by closed-form formulas (reproduced in the Rust test), and, when the
folder of evo's test trajectories is given, KITTI 00 ground truth against the ORB and S-PTAM estimates
(the files' printed 3x4 matrices, used as stored). Only statistics are written.
"""

import json
import math
import sys
from pathlib import Path

import numpy as np

LENGTHS = [100.0, 200.0, 300.0, 400.0, 500.0, 600.0, 700.0, 800.0]
STEP = 10


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def pose(r, t):
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = t
    return m


def synthetic(n=3000):
    """The pair the Rust test builds with the same formulas."""
    gt, est = [], []
    for i in range(n):
        f = float(i)
        r = rot_z(0.4 * math.sin(f / 250.0)) @ rot_y(0.03 * math.sin(f / 90.0)) @ rot_x(0.02 * math.cos(f / 70.0))
        t = np.array([1.2 * f, 30.0 * math.sin(f / 300.0), 2.0 * math.sin(f / 500.0)])
        gt.append(pose(r, t))
        r_est = r @ rot_z(0.003 * math.sin(f / 45.0)) @ rot_x(0.002 * math.cos(f / 38.0))
        t_est = 1.002 * t + np.array([0.3 * math.sin(f / 40.0), 0.2 * math.cos(f / 55.0), 0.1 * math.sin(f / 33.0)])
        est.append(pose(r_est, t_est))
    return gt, est


def read_kitti(path):
    poses = []
    for line in Path(path).read_text().splitlines():
        v = [float(x) for x in line.split()]
        if len(v) == 12:
            poses.append(np.vstack([np.array(v).reshape(3, 4), [0.0, 0.0, 0.0, 1.0]]))
    return poses


def metric(gt, est):
    dist = [0.0]
    for a, b in zip(gt, gt[1:]):
        dist.append(dist[-1] + float(np.linalg.norm(b[:3, 3] - a[:3, 3])))
    segments = []
    for first in range(0, len(gt), STEP):
        for length in LENGTHS:
            last = next((i for i in range(first, len(gt)) if dist[i] > dist[first] + length), None)
            if last is None:
                continue
            delta_gt = np.linalg.inv(gt[first]) @ gt[last]
            delta_est = np.linalg.inv(est[first]) @ est[last]
            e = np.linalg.inv(delta_est) @ delta_gt
            d = 0.5 * (e[0, 0] + e[1, 1] + e[2, 2] - 1.0)
            r_err = math.acos(max(min(d, 1.0), -1.0))
            t_err = float(np.linalg.norm(e[:3, 3]))
            segments.append((length, t_err / length, r_err / length))

    def summary(rows, length):
        t = sum(r[1] for r in rows) / len(rows)
        r = sum(r[2] for r in rows) / len(rows)
        return {"length_m": length, "segments": len(rows), "t_err_percent": 100.0 * t,
                "r_err_deg_per_100m": 100.0 * math.degrees(r)}

    per_length = [summary([s for s in segments if s[0] == L], L) for L in LENGTHS if any(s[0] == L for s in segments)]
    return {"per_length": per_length, "average": summary(segments, 0.0)}


def main():
    cases = [dict(name="synthetic", **metric(*synthetic()))]
    if len(sys.argv) > 1:
        folder = Path(sys.argv[1])
        gt = read_kitti(folder / "KITTI_00_gt.txt")
        for est_name in ("KITTI_00_ORB.txt", "KITTI_00_SPTAM.txt"):
            cases.append(dict(name=est_name, reference="KITTI_00_gt.txt", **metric(gt, read_kitti(folder / est_name))))
    out = {"generator": "tests/data/eval/kitti_metric_reference.py", "numpy_version": np.__version__, "cases": cases}
    path = Path(__file__).with_name("kitti_metric_reference.json")
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {len(cases)} cases to {path}", file=sys.stderr)


if __name__ == "__main__":
    main()
