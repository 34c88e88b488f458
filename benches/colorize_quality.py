#!/usr/bin/env python3
"""Colorization quality against the simulator's exact truth (issue 13 item 4).

Usage: benches/colorize_quality.py SIM_DIR [--bin target/release/georay] [--setting NAME=FLAGS ...]
SIM_DIR comes from `georay sim --surface-ids` (the per-pixel surface-id images are the truth of
which object each pixel shows; ground_truth/<lidar>_truth.laz the true position, colour and object
of each point, in the delivered LAZ's order). Per setting (default: georay depth-test and naive):
time, points/s, peak RSS (GNU time), then
  coverage              coloured points / points
  visible-uncoloured    points some image truly sees (pixel id == the point's object id) left
                        uncoloured / truly visible points
  painted-through       coloured points whose chosen image (image_id) shows another surface at their
                        pixel (or does not contain them) / coloured points
  colour MAE            mean |RGB - true RGB| (8-bit units, per channel) over coloured points
  held-out              every 5th image of each camera withheld, the rest colourise; each point a
                        withheld image truly sees vs its pixel there: RGB L2 median, p90, share <= 20
Peer anchors (open-source numpy z-buffer colorizer, 200 m corridor, 4.8 M points): coverage 97.0 %,
visible-uncoloured 0.1 %, painted-through 3.2 %, held-out p90 33, share within 20 0.87; 270 s, 4.4 GiB.
Needs python3 with numpy, laspy[lazrs], Pillow; GNU time for peak RSS.
"""
import argparse, json, os, re, shlex, subprocess, sys, tempfile, time, tomllib
import numpy as np, laspy
from PIL import Image

HELD_OUT_EVERY = 5
PEER = {"coverage": 0.970, "visible_uncolored": 0.001, "painted_through": 0.032, "heldout_p90": 33.0, "heldout_within20": 0.87}


def quat_xyzw_to_mat(q):
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def load_views(sim):
    """Every image of the project: camera, file, time, true world_from_camera (R, t), intrinsics."""
    proj = tomllib.load(open(f"{sim}/project.toml", "rb"))
    tum = np.loadtxt(f"{sim}/ground_truth/trajectory_true.tum", comments="#")
    calib = {c["name"]: c["mounting"] for c in json.load(open(f"{sim}/ground_truth/calibration_true.json"))}
    views = []
    for cam in proj["cameras"]:
        m = calib[cam["name"]]
        assert not any(m["boresight_rad"]), "truth calibration has a boresight"
        r_bc, t_bc = quat_xyzw_to_mat(m["base_rotation_xyzw"]), np.array(m["lever_arm_m"])
        lines = open(f"{sim}/{cam['timestamps']}").read().split("\n")[1:]
        for k, line in enumerate(l for l in lines if l.strip()):
            name, t = line.split(",")
            i = int(np.argmin(np.abs(tum[:, 0] - float(t))))
            assert abs(tum[i, 0] - float(t)) < 1e-6, "image time is not a truth sample"
            r_wb, t_wb = quat_xyzw_to_mat(tum[i, 4:8]), tum[i, 1:4]
            views.append(dict(camera=cam["name"], k=k, name=name, time_s=float(t), model=cam["model"],
                              r_wc=r_wb @ r_bc, t_wc=r_wb @ t_bc + t_wb))
    return proj, views


def project(view, pts):
    """Pixels (u, v) and a mask of points in front and inside (OpenCV Brown-Conrady, 8 coefficients)."""
    m = view["model"]
    pc = (pts - view["t_wc"]) @ view["r_wc"]
    z = pc[:, 2]
    front = z > 0.1
    x, y = pc[:, 0] / np.where(front, z, 1), pc[:, 1] / np.where(front, z, 1)
    k1, k2, p1, p2, k3, k4, k5, k6 = (m.get("distortion", []) + [0.0] * 8)[:8]
    r2 = x * x + y * y
    radial = (1 + r2 * (k1 + r2 * (k2 + r2 * k3))) / (1 + r2 * (k4 + r2 * (k5 + r2 * k6)))
    xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
    yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    u, v = m["fx"] * xd + m["cx"], m["fy"] * yd + m["cy"]
    ui, vi = np.floor(u + 0.5).astype(np.int64), np.floor(v + 0.5).astype(np.int64)
    inside = front & (ui >= 0) & (vi >= 0) & (ui < m["width"]) & (vi < m["height"]) & (r2 < 4.0)
    return u, v, ui, vi, inside


def surface_normals(sim, pts, obj):
    """Outward unit normal of each true point from its object's analytic shape (ground: +z)."""
    normals = np.zeros_like(pts)
    normals[:, 2] = 1.0
    for o in json.load(open(f"{sim}/ground_truth/objects.json")):
        m = np.nonzero(obj == o["id"])[0]
        if len(m) == 0:
            continue
        p, (kind, s), n = pts[m], next(iter(o["shape"].items())), np.zeros((len(m), 3))
        if kind == "box":
            lo, hi = np.array(s["min"]), np.array(s["max"])
            d = np.abs(np.concatenate([p - lo, hi - p], axis=1))  # -x -y -z +x +y +z faces
            face = np.argmin(d, axis=1)
            n[np.arange(len(m)), face % 3] = np.where(face < 3, -1.0, 1.0)
        elif kind == "cylinder":
            c, r, h = np.array(s["base_center"]), s["radius_m"], s["height_m"]
            radial = p[:, :2] - c[:2]
            dist = np.linalg.norm(radial, axis=1)
            d = np.stack([np.abs(dist - r), np.abs(p[:, 2] - c[2] - h), np.abs(p[:, 2] - c[2])], axis=1)
            face = np.argmin(d, axis=1)
            n[face == 0, :2] = radial[face == 0] / np.maximum(dist[face == 0, None], 1e-12)
            n[face == 1, 2], n[face == 2, 2] = 1.0, -1.0
        elif kind == "sphere":
            q = p - np.array(s["center"])
            n = q / np.maximum(np.linalg.norm(q, axis=1, keepdims=True), 1e-12)
        else:
            sys.exit(f"unknown shape {kind} of object {o['id']}")
        normals[m] = n
    return normals


def truth_hits(sim, views, pts, obj, normals):
    """Per view: indices of the points it truly sees and their nearest pixel. Truly seen = the pixel
    shows the point's object AND the point's surface faces the camera (normal . (camera - point) > 0):
    every scene shape is convex, so a point facing away is hidden by its own object's front, which
    the object-level id image cannot tell (a box's side face behind its front, a sphere's far side)."""
    hits = []
    for view in views:
        near = np.nonzero(np.sum((pts - view["t_wc"]) ** 2, axis=1) < 120.0 ** 2)[0]
        u, v, ui, vi, inside = project(view, pts[near])
        ids = np.asarray(Image.open(f"{sim}/ground_truth/surface_ids/{view['camera']}/{view['name']}"), dtype=np.int64)
        facing = np.sum(normals[near] * (view["t_wc"] - pts[near]), axis=1) > 0
        sel = np.nonzero(inside & facing)[0]
        seen = ids[vi[sel], ui[sel]] == obj[near[sel]]
        idx = sel[seen]
        hits.append((near[idx], u[idx], v[idx], ui[idx], vi[idx]))
    return hits


def uniform_3x3(sim, view, image, hit):
    """Per truth pair of `hit`: whether the withheld pixel's 3x3 neighbourhood shows one surface in
    one colour (every channel within 2 of the centre). Only there does the pixel's colour equal the
    colour at the point: elsewhere the pixel centre's ray hits the texture up to half a pixel (often
    > 0.25 m on the surface) away, so even the exact true colours score p90 ~42 on the corridor."""
    idx, u, v, ui, vi = hit
    ids = np.asarray(Image.open(f"{sim}/ground_truth/surface_ids/{view['camera']}/{view['name']}"), dtype=np.int64)
    h, w, _ = image.shape
    centre, uniform = image[vi, ui], np.ones(len(idx), bool)
    for dv in (-1, 0, 1):
        for du in (-1, 0, 1):
            y, x = np.clip(vi + dv, 0, h - 1), np.clip(ui + du, 0, w - 1)
            uniform &= (np.abs(image[y, x] - centre).max(axis=1) <= 2) & (ids[y, x] == ids[vi, ui])
    return uniform


def run_colorize(bin_path, project, inp, out, flags):
    cmd = [bin_path, "colorize", project, "--input", inp, "--out", out, "--json"] + flags
    tfile = out + ".time"
    timer = ["/usr/bin/time", "-v", "-o", tfile] if os.path.exists("/usr/bin/time") else []
    start = time.time()
    res = subprocess.run(timer + cmd, capture_output=True, text=True)
    wall = time.time() - start
    if res.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed: {res.stderr[-2000:]}")
    rss = None
    if timer:
        m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", open(tfile).read())
        rss = int(m.group(1)) / 1024 if m else None
    return json.loads(res.stdout), wall, rss


def held_out_project(sim, proj, views, work):
    """A copy of the project without every HELD_OUT_EVERY-th image of each camera."""
    os.makedirs(work, exist_ok=True)
    text = open(f"{sim}/project.toml").read()
    for cam in proj["cameras"]:
        rows = [f"{v['name']},{v['time_s']!r}" for v in views if v["camera"] == cam["name"] and v["k"] % HELD_OUT_EVERY != 2]
        ts = f"{work}/{cam['name']}_timestamps.txt"
        open(ts, "w").write("# image,time_s\n" + "\n".join(rows) + "\n")
        text = text.replace(f'timestamps = "{cam["timestamps"]}"', f'timestamps = "{ts}"')
        text = text.replace(f'images = "{cam["images"]}"', f'images = "{os.path.abspath(sim)}/{cam["images"]}"')
    text = text.replace(f'path = "{proj["trajectory"]["path"]}"', f'path = "{os.path.abspath(sim)}/{proj["trajectory"]["path"]}"')
    for lid in proj.get("lidars", []):
        for p in lid["paths"]:
            text = text.replace(f'"{p}"', f'"{os.path.abspath(sim)}/{p}"')
    open(f"{work}/project.toml", "w").write(text)
    return f"{work}/project.toml"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("sim")
    ap.add_argument("--bin", default="target/release/georay")
    ap.add_argument("--setting", action="append", help="NAME=FLAGS (georay colorize flags)")
    ap.add_argument("--work", default=None)
    ap.add_argument("--reuse", action="store_true", help="score WORK/NAME.laz and NAME_heldout.laz if present")
    a = ap.parse_args()
    settings = [s.split("=", 1) for s in (a.setting or ["depth-test=", "naive=--no-depth-test"])]
    work = a.work or tempfile.mkdtemp(prefix="georay_colq_")
    proj, views = load_views(a.sim)
    lidar = proj["lidars"][0]
    inp = f"{a.sim}/{lidar['paths'][0]}"
    truth = laspy.read(f"{a.sim}/ground_truth/{lidar['name']}_truth.laz")
    pts = np.vstack([truth.x, truth.y, truth.z]).T
    obj = np.asarray(truth["object_id"], dtype=np.int64)
    true_rgb = np.vstack([truth.red, truth.green, truth.blue]).T.astype(np.float64) / 257.0
    n = len(pts)
    t0 = time.time()
    cache = f"{a.sim}/ground_truth/colorize_truth_hits_facing.npz"
    if os.path.exists(cache):
        z = np.load(cache)
        hits = [tuple(z[f"{k}_{i}"] for k in "idx u v ui vi".split()) for i in range(len(views))]
    else:
        hits = truth_hits(a.sim, views, pts, obj, surface_normals(a.sim, pts, obj))
        np.savez(cache, **{f"{k}_{i}": h[j] for i, h in enumerate(hits) for j, k in enumerate("idx u v ui vi".split())})
    visible = np.zeros(n, bool)
    for idx, *_ in hits:
        visible[idx] = True
    print(f"{n} points, {len(views)} images, {visible.mean():.1%} truly visible in some image "
          f"(truth {time.time() - t0:.0f} s); work {work}")
    held = [i for i, v in enumerate(views) if v["k"] % HELD_OUT_EVERY == 2]
    held_project = held_out_project(a.sim, proj, views, f"{work}/heldout")
    held_images = {vid: np.asarray(Image.open(f"{a.sim}/cameras/{views[vid]['camera']}/{views[vid]['name']}")
                                   .convert("RGB"), dtype=np.float64) for vid in held}
    held_uniform = {vid: uniform_3x3(a.sim, views[vid], held_images[vid], hits[vid]) for vid in held}

    def held_out_errors(hrgb, hcol, uniform_only=False):
        """RGB L2 of each (point, withheld image that truly sees it) pair: colour vs nearest pixel
        (uniform_only: only the pairs whose pixel's 3x3 neighbourhood is one colour and surface)."""
        errs = []
        for vid in held:
            idx, u, v, ui, vi = hits[vid]
            keep = hcol[idx] & (held_uniform[vid] if uniform_only else True)
            errs.append(np.linalg.norm(hrgb[idx[keep]] - held_images[vid][vi[keep], ui[keep]], axis=1))
        return np.concatenate(errs)

    def held_out_figures(hrgb, hcol):
        out = {}
        for prefix, uniform_only in (("heldout", False), ("uniform", True)):
            errs = held_out_errors(hrgb, hcol, uniform_only)
            out.update({f"{prefix}_median": float(np.median(errs)), f"{prefix}_p90": float(np.percentile(errs, 90)),
                        f"{prefix}_within20": float((errs <= 20).mean()), f"{prefix}_pairs": int(len(errs))})
        return out

    # The measure's floor: every point given its exact true colour.
    floor = held_out_figures(true_rgb, np.ones(n, bool))
    print("exact true colours:", json.dumps(floor))
    rows = []
    for name, flags in settings:
        flags = shlex.split(flags)
        out, hout = f"{work}/{name}.laz", f"{work}/{name}_heldout.laz"
        if a.reuse and os.path.exists(out) and os.path.exists(hout):
            s, wall, rss = {"backend": "reused"}, float("nan"), None
        else:
            s, wall, rss = run_colorize(a.bin, f"{a.sim}/project.toml", inp, out, flags)
            run_colorize(a.bin, held_project, inp, hout, flags)
        las = laspy.read(out)
        rgb = np.vstack([las.red, las.green, las.blue]).T.astype(np.float64) / 257.0
        image_id = np.asarray(las["image_id"], dtype=np.int64)
        colored = image_id != 0xFFFFFFFF
        # Painted through: the chosen image does not truly see the point.
        seen_by_chosen = np.zeros(n, bool)
        for vid, (idx, *_rest) in enumerate(hits):
            seen_by_chosen[idx[image_id[idx] == vid]] = True
        painted = colored & ~seen_by_chosen
        mae = np.abs(rgb[colored] - true_rgb[colored]).mean()
        hl = laspy.read(hout)
        hrgb = np.vstack([hl.red, hl.green, hl.blue]).T.astype(np.float64) / 257.0
        hcol = np.asarray(hl["image_id"], dtype=np.int64) != 0xFFFFFFFF
        row = dict(setting=name, flags=" ".join(flags), wall_s=wall, points_per_s=n / wall, peak_rss_mib=rss,
                   coverage=colored.mean(), visible_uncolored=(visible & ~colored).sum() / max(visible.sum(), 1),
                   painted_through=painted.sum() / max(colored.sum(), 1), color_mae=mae,
                   **held_out_figures(hrgb, hcol), backend=s["backend"])
        rows.append(row)
        print(json.dumps(row))
    print("\n| setting | wall | points/s | peak RSS | coverage | visible-uncoloured | painted-through | colour MAE | held-out median / p90 / share <= 20 | uniform-region held-out median / p90 / share <= 20 |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        rss = f"{r['peak_rss_mib']:.0f} MiB" if r["peak_rss_mib"] else "n/a"
        print(f"| {r['setting']} ({r['backend']}) | {r['wall_s']:.1f} s | {r['points_per_s'] / 1e6:.2f} M | {rss} | {r['coverage']:.1%} | "
              f"{r['visible_uncolored']:.2%} | {r['painted_through']:.2%} | {r['color_mae']:.1f} | "
              f"{r['heldout_median']:.1f} / {r['heldout_p90']:.1f} / {r['heldout_within20']:.3f} | "
              f"{r['uniform_median']:.1f} / {r['uniform_p90']:.1f} / {r['uniform_within20']:.3f} |")
    print(f"| exact true colours | | | | 100.0% | 0.00% | 0.00% | 0.0 | {floor['heldout_median']:.1f} / "
          f"{floor['heldout_p90']:.1f} / {floor['heldout_within20']:.3f} | {floor['uniform_median']:.1f} / "
          f"{floor['uniform_p90']:.1f} / {floor['uniform_within20']:.3f} |")
    print(f"| peer (anchor) | 270 s | 0.02 M | 4.4 GiB | {PEER['coverage']:.1%} | {PEER['visible_uncolored']:.2%} | "
          f"{PEER['painted_through']:.2%} | n/a | n/a / {PEER['heldout_p90']:.0f} / {PEER['heldout_within20']:.2f} | n/a |")


if __name__ == "__main__":
    main()
