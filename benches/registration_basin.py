#!/usr/bin/env python3
"""Convergence basin of `georay register` vs Open3D's multi-scale point-to-plane ICP on the koide pair.

Starts: the reference transform (koide_gicp_pair/T_target_source.txt, small_gicp's) perturbed by a yaw
of -30..30 deg (10 deg steps) about the source origin and a horizontal offset of 0 or 2 m along +-x and
+-y (35 starts). Both tools get the same initial guess `T_ref @ delta` and the same schedule: voxel edges
2.5, 1.5, 1.0 x VOXEL (0.25 m), max correspondence 3 x the stage's voxel (georay's default for every
stage; --open3d-coarse-per-voxel changes Open3D's coarse stages), at most 50 iterations per stage,
target normals from the 10 nearest neighbours of each stage's downsampled cloud (both tools; georay's
`--coarse-normals averaged` averages the finest stage's normals instead). --dense: 117 starts. A start succeeds when the result is within 0.1 m and
1 deg of the reference. Prints a table per start and the success counts; exits non-zero when georay's
basin is narrower than Open3D's.

Usage: python3 benches/registration_basin.py [--georay target/release/georay] [--data ../shared/data]
Needs: pip install open3d numpy (Open3D also needs apt-get install -y libusb-1.0-0).
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

VOXEL = 0.25
SCALES = (2.5, 1.5, 1.0)
TOL_M, TOL_DEG = 0.1, 1.0


def error(T, R):
    D = np.linalg.inv(R) @ T
    angle = math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(D[:3, :3]) - 1) / 2))))
    return float(np.linalg.norm(D[:3, 3])), angle


def delta(yaw_deg, dx, dy):
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    D = np.eye(4)
    D[:2, :2] = [[c, -s], [s, c]]
    D[:3, 3] = [dx, dy, 0.0]
    return D


def open3d_multiscale(o3d, src, tgt, init, coarse_per_voxel=3.0):
    reg = o3d.pipelines.registration
    T = init
    for k, scale in enumerate(SCALES):
        v = VOXEL * scale
        s, t = src.voxel_down_sample(v), tgt.voxel_down_sample(v)
        t.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(10))
        reach = 3.0 if k == len(SCALES) - 1 else coarse_per_voxel
        r = reg.registration_icp(s, t, reach * v, T, reg.TransformationEstimationPointToPlane(),
                                 reg.ICPConvergenceCriteria(max_iteration=50))
        T = r.transformation
    return T


def georay_register(binary, src_path, tgt_path, init, workdir, extra=()):
    init_path = os.path.join(workdir, "init.txt")
    np.savetxt(init_path, init)
    p = subprocess.run([binary, "register", src_path, tgt_path, "--init", init_path, "--backend", "cpu",
                        "--voxel-m", str(VOXEL), "--allow-unconverged", "--json", *extra], capture_output=True, text=True)
    if p.returncode != 0:
        return None, p.stderr.strip().splitlines()[-1]
    j = json.loads(p.stdout)
    return np.array(j["target_from_source_matrix"]), j["status"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--georay", default=os.path.join(here, "..", "target", "release", "georay"))
    ap.add_argument("--data", default=os.environ.get("GEORAY_DATA", os.path.join(here, "..", "..", "shared", "data")))
    ap.add_argument("--georay-arg", action="append", default=[], metavar="ARG",
                    help="extra argument passed to georay register (repeat for each), to compare settings")
    ap.add_argument("--open3d-coarse-per-voxel", type=float, default=3.0,
                    help="Open3D's coarse-stage reach in voxel edges (georay's default is 5; the finest stage is 3 for both)")
    ap.add_argument("--dense", action="store_true",
                    help="a denser grid: yaw every 5 deg and offsets of 1 and 2 m (117 starts), to tell settings apart")
    ap.add_argument("--only", choices=("georay", "open3d"), help="run one tool only")
    args = ap.parse_args()
    import open3d as o3d

    d = os.path.join(args.data, "koide_gicp_pair")
    src_path, tgt_path = os.path.join(d, "source.ply"), os.path.join(d, "target.ply")
    R = np.loadtxt(os.path.join(d, "T_target_source.txt"))
    src, tgt = o3d.io.read_point_cloud(src_path), o3d.io.read_point_cloud(tgt_path)
    wins = {"georay": 0, "open3d": 0}
    yaw_step, reaches = (5, (1, 2)) if args.dense else (10, (2,))
    offsets = [(0, 0)] + [o for r in reaches for o in [(r, 0), (-r, 0), (0, r), (0, -r)]]
    starts = [(yaw, dx, dy) for yaw in range(-30, 31, yaw_step) for dx, dy in offsets]
    print("| yaw deg | offset m | georay dt m / drot deg | open3d dt m / drot deg |")
    print("|---|---|---|---|")
    with tempfile.TemporaryDirectory() as work:
        for yaw, dx, dy in starts:
            init = R @ delta(yaw, dx, dy)
            cells = []
            for name in ("georay", "open3d"):
                if args.only and name != args.only:
                    cells.append("-")
                    continue
                if name == "georay":
                    T, note = georay_register(args.georay, src_path, tgt_path, init, work, args.georay_arg)
                else:
                    T, note = open3d_multiscale(o3d, src, tgt, init, args.open3d_coarse_per_voxel), ""
                if T is None:
                    cells.append(f"failed ({note})")
                    continue
                e_m, e_deg = error(T, R)
                ok = e_m < TOL_M and e_deg < TOL_DEG
                wins[name] += ok
                cells.append(f"{e_m:.3f} / {e_deg:.2f} {'ok' if ok else 'MISS'} {note}".strip())
            print(f"| {yaw} | ({dx}, {dy}) | {cells[0]} | {cells[1]} |")
    n = len(starts)
    print(f"\nconverged within {TOL_M} m / {TOL_DEG} deg: georay {wins['georay']}/{n}, Open3D {wins['open3d']}/{n}")
    sys.exit(0 if wins["georay"] >= wins["open3d"] else 1)


if __name__ == "__main__":
    main()
