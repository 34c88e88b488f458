#!/usr/bin/env python3
"""georay odometry against KISS-ICP on the same KITTI-style sequences, same machine, one run.

Usage:
  python3 benches/odometry_vs_kiss_icp.py [--georay target/release/georay] [--sequence DIR ...]
                                          [--corridor-m 300] [--scans N] [--out DIR]
Peers: pip install kiss-icp numpy (KISS-ICP 1.3.0 measured; its KissICP pipeline with the default
KISSConfig: voxel = max_range / 100 = 1.0 m, adaptive threshold, deskew on/off as the row says).

Each sequence folder holds velodyne/NNNNNN.bin, times.txt, poses.txt (truth, lidar0_from_lidar at the
sweep start), optionally NNNNNN.time (per-point seconds after the sweep start), imu.csv and
sequence.json. Without --sequence the script simulates the corridor (`georay sim --length-m M`,
VLP-16, no per-point times, no IMU in its KITTI folder). Rows per sequence:
  georay lidar-only (deskew, no deskew), georay + IMU (deskew, no deskew) when imu.csv exists,
  KISS-ICP (deskew, no deskew).
Deskewing needs per-point times: rows that ask for it on a sequence without .time files say so.
Figures: KITTI t_err (%) / r_err (deg/100 m) and ATE RMSE (m, no alignment: both start at the truth's
first pose) from `georay eval --kitti-metric --json`; per-scan wall time (the whole run divided by
the scans; georay's includes reading the scans and writing the map, KISS-ICP's only register_frame)
and CPU time per scan (all threads; on a shared machine the CPU time is the steadier figure: Hz on an
idle 2-core machine is at best 2000 / cpu ms).
KISS-ICP deskews to the end of the sweep, so its pose k is also scored against the truth at k+1
(the next sweep's start) and the better of the two is reported.
Last, the real KITTI scan pair (GEORAY_DATA/kitti_overlapnet_pair): one odometry step of each tool
against the ground-truth step of its SOURCE.md (0.8588, 0.0465, 0.0222 m in the Velodyne frame).
"""
import argparse, json, os, resource, shutil, subprocess, sys, tempfile, time
from pathlib import Path

import numpy as np


def run(cmd, **kw):
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if p.returncode != 0:
        sys.exit(f"failed: {' '.join(map(str, cmd))}\n{p.stderr}")
    return p.stdout


def read_kitti_poses(path):
    rows = [list(map(float, l.split())) for l in Path(path).read_text().splitlines() if l.strip()]
    return [np.vstack([np.array(r).reshape(3, 4), [0, 0, 0, 1]]) for r in rows]


def write_kitti_poses(path, poses):
    Path(path).write_text("".join(" ".join(f"{v:.9f}" for v in p[:3].reshape(-1)) + "\n" for p in poses))


def georay_eval(georay, seq, est, times):
    """`georay eval --json` of one estimate: its EvalSummary."""
    out = run([georay, "eval", seq / "poses.txt", est, "--ref-times", seq / "times.txt", "--est-times", times,
               "--kitti-metric", "--json"])
    return json.loads(out)


def figures(e):
    km = (e.get("kitti") or {}).get("average") or {}
    return {
        "t_err_pct": km.get("t_err_percent"),
        "r_err_deg_per_100m": km.get("r_err_deg_per_100m"),
        "ate_rmse_m": e["ape"]["stats"]["rmse"],
    }


def children_cpu_s():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_georay(georay, seq, out, extra):
    start, cpu0 = time.perf_counter(), children_cpu_s()
    summary = json.loads(run([georay, "odometry", seq, "--out", out, "--json", *extra]))
    wall = time.perf_counter() - start
    return summary, wall, children_cpu_s() - cpu0


def run_kiss(seq, out, deskew, scans):
    from kiss_icp.config import KISSConfig
    from kiss_icp.kiss_icp import KissICP
    cfg = KISSConfig()
    cfg.data.deskew = deskew
    cfg.data.max_range = 100.0
    cfg.mapping.voxel_size = cfg.data.max_range / 100.0
    k = KissICP(cfg)
    poses, spent, cpu = [], 0.0, 0.0
    n = len([l for l in (seq / "times.txt").read_text().splitlines() if l.strip()])
    n = min(n, scans) if scans else n
    for i in range(n):
        pts = np.fromfile(seq / "velodyne" / f"{i:06d}.bin", dtype=np.float32).reshape(-1, 4)[:, :3].astype(np.float64)
        tp = seq / "velodyne" / f"{i:06d}.time"
        ts = np.fromfile(tp, dtype="<f4").astype(np.float64) if tp.exists() else np.zeros(0)
        if len(ts) != len(pts):
            ts = np.zeros(0)
        t0, c0 = time.perf_counter(), time.process_time()
        k.register_frame(pts, ts)
        spent += time.perf_counter() - t0
        cpu += time.process_time() - c0
        poses.append(k.last_pose.copy())
    write_kitti_poses(out, poses)
    return n, spent, cpu


def shifted_times(seq, out, n):
    """times.txt moved on by one sweep (KISS-ICP's deskewed pose is the sweep end's)."""
    t = [float(l) for l in (seq / "times.txt").read_text().split()]
    period = t[1] - t[0]
    Path(out).write_text("".join(f"{x + period:.6f}\n" for x in t[:n]))


def kitti_pair(georay, data, work):
    src = data / "kitti_overlapnet_pair"
    seq = work / "kitti_pair"
    (seq / "velodyne").mkdir(parents=True, exist_ok=True)
    for i in (0, 1):
        shutil.copy(src / f"00000{i}.bin", seq / "velodyne" / f"00000{i}.bin")
    (seq / "times.txt").write_text((src / "times_first2.txt").read_text())
    truth = np.array([0.8588, 0.0465, 0.0222])
    rows = {}
    out = work / "kitti_pair_georay"
    run([georay, "odometry", seq, "--out", out, "--json", "--lidar-only", "--no-deskew"])
    step = read_kitti_poses(out / "trajectory.kitti.txt")[1][:3, 3]
    rows["georay odometry"] = step
    try:
        run_kiss(seq, work / "kitti_pair_kiss.txt", False, 0)
        rows["kiss-icp"] = read_kitti_poses(work / "kitti_pair_kiss.txt")[1][:3, 3]
    except ImportError:
        pass
    print("\nReal KITTI 00 scans 0 -> 1 (truth step 0.8588, 0.0465, 0.0222 m; ICP peers land at 0.68-0.71 m forward):")
    for name, s in rows.items():
        print(f"  {name:18s} step ({s[0]:.4f}, {s[1]:.4f}, {s[2]:.4f}) m, error {np.linalg.norm(s - truth):.3f} m")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--georay", default="target/release/georay")
    ap.add_argument("--sequence", action="append", type=Path, default=[])
    ap.add_argument("--corridor-m", type=float, default=300.0)
    ap.add_argument("--scans", type=int, default=0, help="first N scans only (0 = all)")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    work = args.out or Path(tempfile.mkdtemp(prefix="odometry_bench_"))
    work.mkdir(parents=True, exist_ok=True)
    georay = str(Path(args.georay).resolve())
    seqs = list(args.sequence)
    if not seqs:
        sim = work / "corridor"
        run([georay, "sim", "--out", sim, "--length-m", str(args.corridor_m), "--json"])
        seqs = [next((sim / "kitti").iterdir())]
    try:
        import kiss_icp
        kiss_version = getattr(kiss_icp, "__version__", "?")
    except ImportError:
        kiss_version = None
    print(f"machine: {os.cpu_count()} cores; kiss-icp {kiss_version or 'not installed'}")
    extra_scans = ["--scans", str(args.scans)] if args.scans else []
    for seq in seqs:
        seq = seq.resolve()
        has_imu = (seq / "imu.csv").exists()
        has_times = (seq / "velodyne" / "000000.time").exists()
        print(f"\n{seq} (imu.csv: {has_imu}, per-point times: {has_times})")
        print(f"  {'method':34s} {'t_err %':>8s} {'r_err deg/100m':>15s} {'ATE m':>8s} {'ms/scan':>8s} {'cpu ms':>7s}  note")
        variants = [("georay lidar-only", ["--lidar-only"]), ("georay lidar-only no-deskew", ["--lidar-only", "--no-deskew"])]
        if has_imu:
            variants += [("georay + IMU", []), ("georay + IMU no-deskew", ["--no-deskew"])]
        for name, extra in variants:
            out = work / f"{seq.name}_{name.replace(' ', '_')}"
            summary, wall, cpu = run_georay(georay, seq, out, extra + extra_scans)
            n = summary["scans"]
            times = out / "times.txt"
            Path(times).write_text("".join(l + "\n" for l in (seq / "times.txt").read_text().split()[:n]))
            f = figures(georay_eval(georay, seq, out / "trajectory.kitti.txt", times))
            note = f"{summary['accepted']} accepted, {summary['rejected']} rejected, {summary['deskewed']} deskewed"
            print(f"  {name:34s} {f['t_err_pct'] or float('nan'):8.3f} {f['r_err_deg_per_100m'] or float('nan'):15.4f} "
                  f"{f['ate_rmse_m'] or float('nan'):8.3f} {1e3 * wall / n:8.1f} {1e3 * cpu / n:7.1f}  {note}")
        if kiss_version is None:
            continue
        for deskew in (True, False):
            name = "kiss-icp" + ("" if deskew else " no-deskew")
            est = work / f"{seq.name}_{name.replace(' ', '_')}.txt"
            n, spent, cpu = run_kiss(seq, est, deskew, args.scans)
            t_start = work / f"{seq.name}_times_start.txt"
            Path(t_start).write_text("".join(l + "\n" for l in (seq / "times.txt").read_text().split()[:n]))
            t_end = work / f"{seq.name}_times_end.txt"
            shifted_times(seq, t_end, n)
            a = figures(georay_eval(georay, seq, est, t_start))
            try:
                b = figures(georay_eval(georay, seq, est, t_end))
            except SystemExit:
                b = {"t_err_pct": None}
            best, which = (b, "end") if (b["t_err_pct"] or 1e9) < (a["t_err_pct"] or 1e9) else (a, "start")
            print(f"  {name:34s} {best['t_err_pct'] or float('nan'):8.3f} {best['r_err_deg_per_100m'] or float('nan'):15.4f} "
                  f"{best['ate_rmse_m'] or float('nan'):8.3f} {1e3 * spent / n:8.1f} {1e3 * cpu / n:7.1f}  scored at the sweep {which}")
    data = Path(os.environ.get("GEORAY_DATA", "../shared/data"))
    if (data / "kitti_overlapnet_pair").is_dir():
        kitti_pair(georay, data, work)
    print(f"\noutputs in {work}")


if __name__ == "__main__":
    main()
