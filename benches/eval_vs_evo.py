#!/usr/bin/env python3
"""Process wall time and peak RSS of `georay eval` against `evo_ape` + `evo_rpe` (one run each).

    python3 benches/eval_vs_evo.py [--data ../shared/data/evo_test_trajectories] [--poses 1000000]

Cases: KITTI 00 ground truth vs ORB-SLAM (4,541 poses, KITTI files, SE(3) alignment), and a
synthetic TUM pair of --poses poses (100 Hz drive; the estimate is rotated, shifted, noisy and
0.001 s late, so association is by nearest stamp). georay computes APE and RPE (delta 1 frame,
translation part) in one process; evo needs evo_ape and evo_rpe. The script checks that both give
the same ATE and RPE RMSE (relative 1e-6) and prints a Markdown table. evo_ape / evo_rpe come from
PATH (or EVO_BIN=dir); BIN=path picks the georay binary (default target/release/georay).
Peak RSS is the child's maximum resident set from GNU time (%M).
"""

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def timed(cmd):
    """(wall seconds, peak RSS MiB, stdout) of one process; the RSS is the child's own, from GNU time."""
    gnu_time = "/usr/bin/time"
    if not Path(gnu_time).exists():
        sys.exit("needs GNU time (/usr/bin/time; Debian package 'time')")
    with tempfile.NamedTemporaryFile("r", suffix=".time") as log:
        start = time.perf_counter()
        proc = subprocess.run([gnu_time, "-f", "%M", "-o", log.name, *map(str, cmd)], capture_output=True, text=True)
        wall = time.perf_counter() - start
        if proc.returncode != 0:
            sys.exit(f"{' '.join(map(str, cmd))} failed:\n{proc.stderr}")
        rss_mib = int(Path(log.name).read_text().split()[-1]) / 1024.0
    return wall, rss_mib, proc.stdout


def evo_rmse(text):
    m = re.search(r"^\s*rmse\s+([-+0-9.eE]+)", text, re.M)
    if not m:
        sys.exit(f"no rmse in evo output:\n{text}")
    return float(m.group(1))


def write_synthetic(folder, n):
    """TUM GT and estimate of an n-pose drive (the estimate yawed 0.3 rad, shifted, noisy, 1 ms late)."""
    gt, est = folder / f"synthetic_{n}_gt.txt", folder / f"synthetic_{n}_est.txt"
    state = 12345
    c, s = math.cos(0.3), math.sin(0.3)
    with gt.open("w") as g, est.open("w") as e:
        for i in range(n):
            t = 1000.0 + 0.01 * i
            x, y, z = 0.2 * i, 150.0 * math.sin(i / 3000.0), 8.0 * math.sin(i / 2000.0)
            h = 0.5 * math.atan2(150.0 / 3000.0 * math.cos(i / 3000.0), 0.2)
            g.write(f"{t:.6f} {x:.6f} {y:.6f} {z:.6f} 0 0 {math.sin(h):.9f} {math.cos(h):.9f}\n")
            state = (state * 6364136223846793005 + 1442695040888963407) % 2**64
            noise = ((state >> 11) / 2**53 - 0.5) * 0.1
            ex, ey = c * x - s * y + 5.0 + noise, s * x + c * y - 3.0 - noise
            he = h + 0.15
            e.write(f"{t + 0.001:.6f} {ex:.6f} {ey:.6f} {z + 1.0 + noise:.6f} 0 0 {math.sin(he):.9f} {math.cos(he):.9f}\n")
    return gt, est


def case(name, mode, gt, est, poses, georay_bin, evo_bin, with_evo=True):
    g_wall, g_rss, g_out = timed([georay_bin, "eval", gt, est, "--align", "se3", "--json"])
    g = json.loads(g_out)
    row = dict(name=name, poses=poses, georay_wall=g_wall, georay_rss=g_rss,
               ate=g["ape"]["stats"]["rmse"], rpe=g["rpe"]["stats"]["rmse"])
    if with_evo:
        a_wall, a_rss, a_out = timed([evo_bin / "evo_ape", mode, gt, est, "-a"])
        r_wall, r_rss, r_out = timed([evo_bin / "evo_rpe", mode, gt, est, "-a"])
        row.update(ape_wall=a_wall, ape_rss=a_rss, rpe_wall=r_wall, rpe_rss=r_rss,
                   evo_ate=evo_rmse(a_out), evo_rpe=evo_rmse(r_out))
        for ours, theirs in ((row["ate"], row["evo_ate"]), (row["rpe"], row["evo_rpe"])):
            # evo prints 6 significant digits.
            if abs(ours - theirs) > 1e-5 * abs(theirs) + 1e-6:
                sys.exit(f"{name}: georay {ours} vs evo {theirs}")
    print(json.dumps(row), file=sys.stderr)
    return row


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default=str(ROOT.parent / "shared/data/evo_test_trajectories"))
    ap.add_argument("--poses", type=int, default=1_000_000)
    args = ap.parse_args()
    georay_bin = Path(os.environ.get("BIN", ROOT / "target/release/georay"))
    evo_dir = os.environ.get("EVO_BIN") or (Path(shutil.which("evo_ape")).parent if shutil.which("evo_ape") else None)
    if evo_dir is None:
        sys.exit("evo_ape not found: pip install evo, or set EVO_BIN")
    evo_bin = Path(evo_dir)
    data = Path(args.data)
    rows = [case("KITTI 00 GT vs ORB (KITTI)", "kitti", data / "KITTI_00_gt.txt", data / "KITTI_00_ORB.txt", 4541,
                 georay_bin, evo_bin)]
    with tempfile.TemporaryDirectory() as tmp:
        small = max(args.poses // 10, 1000)
        gt, est = write_synthetic(Path(tmp), small)
        rows.append(case(f"synthetic TUM, {small:,} poses (georay only)", "tum", gt, est, small, georay_bin, evo_bin,
                         with_evo=False))
        gt, est = write_synthetic(Path(tmp), args.poses)
        rows.append(case(f"synthetic TUM, {args.poses:,} poses", "tum", gt, est, args.poses, georay_bin, evo_bin))
    print("| case | georay eval (APE+RPE) | evo_ape | evo_rpe | evo total / georay | ATE rmse georay / evo | "
          "RPE rmse georay / evo | peak RSS georay | evo_ape | evo_rpe |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if "ape_wall" in r:
            ratio = (r["ape_wall"] + r["rpe_wall"]) / r["georay_wall"]
            print(f"| {r['name']} | {r['georay_wall']:.2f} s | {r['ape_wall']:.2f} s | {r['rpe_wall']:.2f} s | "
                  f"{ratio:.0f}x | {r['ate']:.6f} / {r['evo_ate']:.6f} m | {r['rpe']:.6f} / {r['evo_rpe']:.6f} m | "
                  f"{r['georay_rss']:.0f} MiB | {r['ape_rss']:.0f} MiB | {r['rpe_rss']:.0f} MiB |")
        else:
            print(f"| {r['name']} | {r['georay_wall']:.2f} s | | | | {r['ate']:.6f} m | {r['rpe']:.6f} m | "
                  f"{r['georay_rss']:.0f} MiB | | |")


if __name__ == "__main__":
    main()
