#!/usr/bin/env python3
"""Benchmark `georay register` against peer scan-registration libraries on two real LiDAR pairs.

Peers (pip install open3d small-gicp kiss-icp numpy; Open3D also needs `apt-get install -y libusb-1.0-0`):
  * Open3D `registration_icp`, point-to-plane and point-to-point
  * small_gicp `align`, registration types ICP, PLANE_ICP, GICP
  * KISS-ICP (its `KissICP` odometry pipeline with a `KISSConfig`: the target scan is registered first,
    which only builds the local map from it; then the source scan is registered against that map with an
    identity initial guess; the resulting pose of the source scan is target_from_source). Two configs:
    KISS-ICP's own defaults (voxel_size = max_range/100 = 1.0 m, adaptive threshold starting at 2.0 m,
    so max correspondence 6 m) and a "matched" one (map voxel = VOXEL, initial threshold = MAX_CORR/3, so the
    first registration's max correspondence distance is MAX_CORR). Deskewing is off (no per-point times).

Pairs (from /work/shared/data, see their SOURCE.md):
  * koide: koide_gicp_pair source.ply -> target.ply; references T_target_source.txt (small_gicp) and
    fast_gicp_relative.txt (fast_gicp); both map source points into the target frame.
  * kitti: kitti_overlapnet_pair 000001.bin -> 000000.bin; reference = KITTI seq-00 GT,
    T_0<-1 = inv(Tr) inv(P0) P1 Tr (velodyne frame), and the median of the peers' results (component-wise
    median of translation and of rotation vector). Every peer lands ~0.17 m short of the GT step, so the GT
    is not a tight reference on this pair.

Common settings: identity initial guess for everyone; voxel edge VOXEL (default 0.25 m) for every
single-scale peer (georay's final stage is VOXEL; its coarser stages are 2.5x and 1.5x VOXEL) and max
correspondence distance MAX_CORR (default 3*VOXEL, which is georay's per-stage distance at its final
stage: --correspondence-per-voxel MAX_CORR/VOXEL); normals / covariances from k=10 nearest neighbours
(georay's and small_gicp's default; Open3D given KNN(10) too); at most 50 ICP iterations (georay's
per-stage cap; Open3D and small_gicp given the same); `--threads` threads (default: all cores) wherever
the API takes a thread count.

Timings: every method is run REPS times, the methods interleaved per repetition so machine-load drift hits
all alike; the median is reported.
  * "incl. prep": downsampling + normal/covariance estimation + tree/map building + registration
    (input files already in memory for the peers).
  * "excl. prep": the registration call only (Open3D's registration_icp still builds its target KD-tree
    internally; small_gicp's align gets prebuilt trees; KISS-ICP: align_points_to_map only).
  * georay: the CLI is timed as a whole ("CLI wall": process start, reading both files, backend resolve,
    registration, JSON output) and its JSON `elapsed_s` (multi-scale registration including all three
    stages' downsampling, normals and indexing, i.e. preprocessing included, file reading excluded) is
    reported as "incl. prep". georay reports no preprocessing-free time, so "excl. prep" is n/a.
    "CLI wall minus `georay inspect` wall" of the same two files is also printed as a rough read-time
    estimate (note: `inspect` may not decode every point, so this is only indicative).

Errors: translation (m) and rotation (deg) of inv(T_ref) @ T_est for each reference.
Fitness: each tool's own (different definitions: Open3D's inlier fraction, small_gicp's num_inliers /
downsampled source size, georay's final-stage fraction); plus a common one computed identically for all
(and for the references): Open3D evaluate_registration on both clouds downsampled at VOXEL, within MAX_CORR.

Usage:  python3 benches/registration_vs_peers.py [--reps 5] [--voxel 0.25] [--max-corr 0.75]
            [--georay target/release/georay] [--georay-baseline OTHER_BINARY] [--threads N] [--json-out FILE]
Build georay first: cargo build --release.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

DATA = "/work/shared/data"


# ----------------------------------------------------------------------------- helpers


def read_matrix(path):
    vals = [float(v) for v in open(path).read().split()]
    if len(vals) == 12:
        vals += [0, 0, 0, 1]
    return np.array(vals[:16]).reshape(4, 4)


def rot_angle_deg(R):
    c = (np.trace(R) - 1.0) / 2.0
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def rotvec(R):
    ang = np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))
    if ang < 1e-12:
        return np.zeros(3)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / (2 * np.sin(ang))
    return w * ang


def rot_from_rotvec(v):
    ang = np.linalg.norm(v)
    if ang < 1e-15:
        return np.eye(3)
    k = v / ang
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(ang) * K + (1 - np.cos(ang)) * K @ K


def error(T_est, T_ref):
    D = np.linalg.inv(T_ref) @ T_est
    return float(np.linalg.norm(D[:3, 3])), rot_angle_deg(D[:3, :3])


def read_ply_xyz(path):
    """Binary little-endian PLY with float properties (the koide files); returns Nx3 float64."""
    with open(path, "rb") as f:
        header = []
        while True:
            line = f.readline().decode("ascii").strip()
            header.append(line)
            if line == "end_header":
                break
        body = f.read()
    n = next(int(l.split()[2]) for l in header if l.startswith("element vertex"))
    props = [l.split() for l in header if l.startswith("property")]
    assert "binary_little_endian" in " ".join(header), "only binary little-endian PLY supported"
    types = {"float": "<f4", "float32": "<f4", "double": "<f8", "float64": "<f8", "uchar": "u1", "int": "<i4"}
    dt = np.dtype([(p[2], types[p[1]]) for p in props])
    arr = np.frombuffer(body, dtype=dt, count=n)
    return np.stack([arr["x"], arr["y"], arr["z"]], axis=1).astype(np.float64)


def read_kitti_bin(path):
    return np.fromfile(path, dtype=np.float32).reshape(-1, 4)[:, :3].astype(np.float64)


def kitti_gt(d):
    calib = {}
    for line in open(os.path.join(d, "calib.txt")):
        if ":" in line:
            k, v = line.split(":", 1)
            calib[k.strip()] = [float(x) for x in v.split()]
    Tr = np.eye(4)
    Tr[:3, :] = np.array(calib["Tr"]).reshape(3, 4)
    P = []
    for line in open(os.path.join(d, "poses_00_first2.txt")):
        M = np.eye(4)
        M[:3, :] = np.array([float(x) for x in line.split()]).reshape(3, 4)
        P.append(M)
    return np.linalg.inv(Tr) @ np.linalg.inv(P[0]) @ P[1] @ Tr


# ----------------------------------------------------------------------------- methods
# Each returns dict(T=4x4, incl=s, excl=s or None, fitness_own=float or None, note=str)


def make_methods(args, o3d, sg, kiss):
    V, D, N, IT = args.voxel, args.max_corr, args.threads, 50
    reg = o3d.pipelines.registration

    def o3d_pcd(pts):
        p = o3d.geometry.PointCloud()
        p.points = o3d.utility.Vector3dVector(pts)
        return p

    def open3d_icp(plane):
        def run(src, tgt, pair):
            ps, pt = pair["o3d_src"], pair["o3d_tgt"]  # full-resolution clouds, already in Open3D form
            t0 = time.perf_counter()
            s = ps.voxel_down_sample(V)
            t = pt.voxel_down_sample(V)
            if plane:
                t.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(10))
                est = reg.TransformationEstimationPointToPlane()
            else:
                est = reg.TransformationEstimationPointToPoint()
            t1 = time.perf_counter()
            r = reg.registration_icp(s, t, D, np.eye(4), est, reg.ICPConvergenceCriteria(max_iteration=IT))
            t2 = time.perf_counter()
            return dict(T=np.asarray(r.transformation).copy(), incl=t2 - t0, excl=t2 - t1, fitness_own=r.fitness,
                        note="")

        return run

    def small_gicp(kind):
        def run(src, tgt, pair):
            t0 = time.perf_counter()
            if kind == "ICP":
                s = sg.voxelgrid_sampling(src, V, num_threads=N)
                t = sg.voxelgrid_sampling(tgt, V, num_threads=N)
                tree = sg.KdTree(t, num_threads=N)
            elif kind == "PLANE_ICP":
                s = sg.voxelgrid_sampling(src, V, num_threads=N)
                t, tree = sg.preprocess_points(tgt, V, num_neighbors=10, num_threads=N)
            else:
                s, _ = sg.preprocess_points(src, V, num_neighbors=10, num_threads=N)
                t, tree = sg.preprocess_points(tgt, V, num_neighbors=10, num_threads=N)
            t1 = time.perf_counter()
            r = sg.align(t, s, tree, np.eye(4), registration_type=kind, max_correspondence_distance=D,
                         num_threads=N, max_iterations=IT)
            t2 = time.perf_counter()
            return dict(T=np.asarray(r.T_target_source).copy(), incl=t2 - t0, excl=t2 - t1,
                        fitness_own=r.num_inliers / max(s.size(), 1), note=f"{r.iterations} it")

        return run

    def kiss_icp(matched):
        from kiss_icp.config import KISSConfig
        from kiss_icp.kiss_icp import KissICP

        def run(src, tgt, pair):
            cfg = KISSConfig()
            cfg.data.deskew = False
            cfg.registration.max_num_threads = N
            if matched:
                cfg.mapping.voxel_size = 2.0 * V  # map keeps voxel_size/2 = VOXEL; source at 1.5*voxel_size
                cfg.adaptive_threshold.initial_threshold = D / 3.0  # first max corr = 3*sigma = MAX_CORR
            else:
                cfg.mapping.voxel_size = cfg.data.max_range / 100.0  # what load_config() does
            t0 = time.perf_counter()
            k = KissICP(cfg)
            k.register_frame(tgt, np.zeros(0))  # empty map: pose stays identity, map built from the target
            # == KissICP.register_frame for the source, with the ICP call timed on its own
            frame = k.preprocessor.preprocess(src, np.zeros(0), k.last_delta)
            source, _ = k.voxelize(frame)
            sigma = k.adaptive_threshold.get_threshold()
            guess = k.last_pose @ k.last_delta
            t1 = time.perf_counter()
            T = k.registration.align_points_to_map(points=source, voxel_map=k.local_map, initial_guess=guess,
                                                   max_correspondance_distance=3 * sigma, kernel=sigma)
            t2 = time.perf_counter()
            return dict(T=np.asarray(T).copy(), incl=t2 - t0, excl=t2 - t1, fitness_own=None,
                        note=f"map voxel {cfg.mapping.voxel_size / 2:g}, src voxel {cfg.mapping.voxel_size * 1.5:g},"
                             f" max corr {3 * sigma:g}")

        return run

    def georay(method, binary=None):
        binary = binary or args.georay

        def run(src, tgt, pair):
            cmd = [binary, "register", pair["src_path"], pair["tgt_path"], "--backend", args.backend,
                   "--method", method, "--voxel-m", str(pair.get("georay_voxel", V)),
                   "--correspondence-per-voxel", str(D / V), "--json"]
            t0 = time.perf_counter()
            p = subprocess.run(cmd, capture_output=True, text=True)
            t1 = time.perf_counter()
            if p.returncode != 0:
                raise RuntimeError(f"{' '.join(cmd)} failed: {p.stderr.strip()}")
            j = json.loads(p.stdout)
            T = np.array(j["target_from_source_matrix"], dtype=np.float64)
            t2 = time.perf_counter()
            q = subprocess.run([binary, "inspect", pair["src_path"], pair["tgt_path"], "--json"],
                               capture_output=True, text=True)
            t3 = time.perf_counter()
            return dict(T=T, incl=j["elapsed_s"], excl=None, wall=t1 - t0, inspect=t3 - t2,
                        fitness_own=j["result"]["fitness"],
                        note=f"backend {j['backend']}, {j['result']['iterations']} it, {j['result']['method_used']}")

        return run

    methods = [
        ("georay plane (cli)", georay("plane"), False),
        ("georay point (cli)", georay("point"), False),
        ("open3d point-to-plane", open3d_icp(True), True),
        ("open3d point-to-point", open3d_icp(False), True),
        ("small_gicp ICP", small_gicp("ICP"), True),
        ("small_gicp PLANE_ICP", small_gicp("PLANE_ICP"), True),
        ("small_gicp GICP", small_gicp("GICP"), True),
        ("kiss-icp default cfg", kiss_icp(False), True),
        ("kiss-icp matched cfg", kiss_icp(True), True),
    ]
    if args.georay_baseline:
        # Another georay build (e.g. before a change), interleaved with everything else in the same run.
        methods[2:2] = [("georay-baseline plane", georay("plane", args.georay_baseline), False),
                        ("georay-baseline point", georay("point", args.georay_baseline), False)]
    return methods  # (name, fn, is_peer)


# ----------------------------------------------------------------------------- main


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--voxel", type=float, default=0.25)
    ap.add_argument("--max-corr", type=float, default=None, help="default 3*voxel")
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--georay", default=os.path.join(os.path.dirname(__file__), "..", "target", "release", "georay"))
    ap.add_argument("--georay-baseline", default=None,
                    help="a second georay binary timed in the same interleaved run (before/after a change)")
    ap.add_argument("--backend", default="cpu", choices=["cpu", "gpu", "auto"])
    ap.add_argument("--kitti-georay-voxel", type=float, default=None,
                    help="override georay --voxel-m on the KITTI pair only (if the default fails)")
    ap.add_argument("--pairs", default="koide,kitti")
    ap.add_argument("--json-out", default=None)
    args = ap.parse_args()
    if args.max_corr is None:
        args.max_corr = 3.0 * args.voxel

    import open3d as o3d
    import small_gicp as sg
    import kiss_icp as kiss

    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)

    pairs = {}
    if "koide" in args.pairs:
        d = os.path.join(DATA, "koide_gicp_pair")
        pairs["koide"] = dict(
            src_path=os.path.join(d, "source.ply"), tgt_path=os.path.join(d, "target.ply"),
            src=read_ply_xyz(os.path.join(d, "source.ply")), tgt=read_ply_xyz(os.path.join(d, "target.ply")),
            refs={"T_target_source.txt": read_matrix(os.path.join(d, "T_target_source.txt")),
                  "fast_gicp_relative": read_matrix(os.path.join(d, "fast_gicp_relative.txt"))})
    if "kitti" in args.pairs:
        d = os.path.join(DATA, "kitti_overlapnet_pair")
        pairs["kitti"] = dict(
            src_path=os.path.join(d, "000001.bin"), tgt_path=os.path.join(d, "000000.bin"),
            src=read_kitti_bin(os.path.join(d, "000001.bin")), tgt=read_kitti_bin(os.path.join(d, "000000.bin")),
            refs={"KITTI GT": kitti_gt(d)})
        if args.kitti_georay_voxel:
            pairs["kitti"]["georay_voxel"] = args.kitti_georay_voxel
    for p in pairs.values():
        p["o3d_src"] = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(p["src"]))
        p["o3d_tgt"] = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(p["tgt"]))
        p["eval_src"] = p["o3d_src"].voxel_down_sample(args.voxel)
        p["eval_tgt"] = p["o3d_tgt"].voxel_down_sample(args.voxel)

    methods = make_methods(args, o3d, sg, kiss)

    def common_fitness(p, T):
        e = o3d.pipelines.registration.evaluate_registration(p["eval_src"], p["eval_tgt"], args.max_corr, T)
        return e.fitness, e.inlier_rmse

    report = {"settings": dict(voxel_m=args.voxel, max_corr_m=args.max_corr, threads=args.threads, reps=args.reps,
                               georay=os.path.abspath(args.georay), backend=args.backend, cpu_count=os.cpu_count(),
                               versions=dict(open3d=o3d.__version__, small_gicp=getattr(sg, "__version__", "?"),
                                             kiss_icp=getattr(kiss, "__version__", "?"),
                                             python=sys.version.split()[0])),
              "pairs": {}}

    for pname, p in pairs.items():
        # warm-up (page cache, lazy imports, thread pools), then interleaved repetitions
        runs = {name: [] for name, _, _ in methods}
        failures = {}
        for rep in range(args.reps + 1):
            for name, fn, _ in methods:
                if name in failures:
                    continue
                try:
                    r = fn(p["src"], p["tgt"], p)
                except Exception as e:  # noqa: BLE001 - report and carry on
                    failures[name] = str(e)
                    continue
                if rep > 0:
                    runs[name].append(r)

        rows = []
        for name, _, is_peer in methods:
            if name in failures:
                rows.append(dict(method=name, peer=is_peer, failed=failures[name]))
                continue
            rs = runs[name]
            T = rs[-1]["T"]
            spread = max(error(r["T"], T)[0] for r in rs)
            med = lambda key: statistics.median(r[key] for r in rs) if rs[0].get(key) is not None else None  # noqa
            fit_c, rmse_c = common_fitness(p, T)
            rows.append(dict(method=name, peer=is_peer, T=T.tolist(), incl_s=med("incl"), excl_s=med("excl"),
                             cli_wall_s=med("wall"), inspect_wall_s=med("inspect"),
                             fitness_own=rs[-1]["fitness_own"], fitness_common=fit_c, rmse_common_m=rmse_c,
                             rep_spread_m=spread, note=rs[-1]["note"],
                             times_incl_s=[r["incl"] for r in rs]))
        refs = dict(p["refs"])
        peers_ok = [np.array(r["T"]) for r in rows if r["peer"] and "T" in r]
        if pname == "kitti" and peers_ok:
            Tm = np.eye(4)
            Tm[:3, 3] = np.median([T[:3, 3] for T in peers_ok], axis=0)
            Tm[:3, :3] = rot_from_rotvec(np.median([rotvec(T[:3, :3]) for T in peers_ok], axis=0))
            refs["peer median"] = Tm
        for r in rows:
            if "T" in r:
                r["errors"] = {k: dict(zip(("t_m", "r_deg"), error(np.array(r["T"]), R))) for k, R in refs.items()}
        ref_rows = []
        for k, R in refs.items():
            f, rm = common_fitness(p, R)
            ref_rows.append(dict(reference=k, T=R.tolist(), t=R[:3, 3].tolist(), fitness_common=f, rmse_common_m=rm,
                                 errors_vs_other_refs={k2: dict(zip(("t_m", "r_deg"), error(R, R2)))
                                                       for k2, R2 in refs.items() if k2 != k}))
        report["pairs"][pname] = dict(source=p["src_path"], target=p["tgt_path"], source_points=len(p["src"]),
                                      target_points=len(p["tgt"]), rows=rows, references=ref_rows)
        print_table(pname, report["pairs"][pname], list(refs), args)

    verdict(report)
    blob = json.dumps(report, indent=1, default=float)
    if args.json_out:
        with open(args.json_out, "w") as f:
            f.write(blob)
    print("\n```json")
    print(blob)
    print("```")


def fmt(v, nd=4):
    return "n/a" if v is None else f"{v:.{nd}f}"


def print_table(pname, pr, refnames, args):
    print(f"\n### {pname}: {os.path.basename(pr['source'])} ({pr['source_points']} pts) -> "
          f"{os.path.basename(pr['target'])} ({pr['target_points']} pts); voxel {args.voxel} m, "
          f"max corr {args.max_corr} m, identity init, median of {args.reps} reps, {args.threads} threads\n")
    hdr = ["method", "incl. prep (s)", "excl. prep (s)", "georay CLI wall (s)", "CLI − inspect (s)", "t (x,y,z) m"]
    for k in refnames:
        hdr += [f"Δt vs {k} (m)", f"Δrot vs {k} (°)"]
    hdr += ["fitness (own)", "fitness@common", "rmse@common (m)", "note"]
    print("| " + " | ".join(hdr) + " |")
    print("|" + "---|" * len(hdr))
    for r in pr["rows"]:
        if "failed" in r:
            print(f"| {r['method']} | FAILED: {r['failed'][:200]} |")
            continue
        t = r["T"]
        cells = [r["method"], fmt(r["incl_s"]), fmt(r["excl_s"]), fmt(r["cli_wall_s"]),
                 fmt(None if r["cli_wall_s"] is None else r["cli_wall_s"] - r["inspect_wall_s"]),
                 f"{t[0][3]:.3f}, {t[1][3]:.3f}, {t[2][3]:.3f}"]
        for k in refnames:
            e = r["errors"][k]
            cells += [fmt(e["t_m"]), fmt(e["r_deg"], 3)]
        cells += [fmt(r["fitness_own"]), fmt(r["fitness_common"]), fmt(r["rmse_common_m"]), r["note"]]
        print("| " + " | ".join(cells) + " |")
    for rr in pr["references"]:
        t = rr["t"]
        cells = [f"*ref: {rr['reference']}*", "", "", "", "", f"{t[0]:.3f}, {t[1]:.3f}, {t[2]:.3f}"]
        for k in refnames:
            e = rr["errors_vs_other_refs"].get(k)
            cells += ["0" if e is None else fmt(e["t_m"]), "0" if e is None else fmt(e["r_deg"], 3)]
        cells += ["", fmt(rr["fitness_common"]), fmt(rr["rmse_common_m"]), ""]
        print("| " + " | ".join(cells) + " |")


def verdict(report):
    print("\n### Verdict (georay plane, CPU backend)\n")
    out = {}
    for pname, pr in report["pairs"].items():
        g = next((r for r in pr["rows"] if r["method"] == "georay plane (cli)" and "T" in r), None)
        peers = [r for r in pr["rows"] if r["peer"] and "T" in r]
        sg = [r for r in peers if r["method"].startswith("small_gicp")]
        if g is None:
            print(f"- {pname}: georay failed")
            continue
        lines = []
        for ref in g["errors"]:
            if ref == "peer median":
                continue
            best_t = min(peers, key=lambda r: r["errors"][ref]["t_m"])
            best_r = min(peers, key=lambda r: r["errors"][ref]["r_deg"])
            gt, gr = g["errors"][ref]["t_m"], g["errors"][ref]["r_deg"]
            lines.append(f"vs {ref}: georay {gt:.4f} m / {gr:.3f}°; best peer translation {best_t['method']} "
                         f"{best_t['errors'][ref]['t_m']:.4f} m, best peer rotation {best_r['method']} "
                         f"{best_r['errors'][ref]['r_deg']:.3f}° -> "
                         f"{'as accurate' if gt <= best_t['errors'][ref]['t_m'] and gr <= best_r['errors'][ref]['r_deg'] else 'NOT as accurate'}")
        fastest_sg = min(sg, key=lambda r: r["incl_s"]) if sg else None
        if fastest_sg:
            lines.append(f"speed: georay elapsed_s {g['incl_s']:.4f} s (prep incl., file read excl.), CLI wall "
                         f"{g['cli_wall_s']:.4f} s; fastest small_gicp incl. prep {fastest_sg['method']} "
                         f"{fastest_sg['incl_s']:.4f} s (excl. {fastest_sg['excl_s']:.4f} s) -> "
                         f"{'faster' if g['incl_s'] < fastest_sg['incl_s'] else 'NOT faster'} (elapsed_s vs incl.), "
                         f"{'faster' if g['cli_wall_s'] < fastest_sg['incl_s'] else 'NOT faster'} (CLI wall vs incl.)")
        for l in lines:
            print(f"- {pname}: {l}")
        out[pname] = lines
    report["verdict"] = out


if __name__ == "__main__":
    main()
