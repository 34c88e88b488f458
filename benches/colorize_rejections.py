#!/usr/bin/env python3
"""Which truly visible points a colorize output leaves uncoloured, and why (issue 13 item 2).

Usage: benches/colorize_rejections.py SIM_DIR COLORIZED.laz [--time-window-s 4]
SIM_DIR from `georay sim --surface-ids`; run benches/colorize_quality.py on it first (it caches the
truth hits in SIM_DIR/ground_truth/colorize_truth_hits_facing.npz). For every (point, image) pair where the
image truly sees the point (true pose: the pixel shows the point's object and the point faces
the camera, as colorize_quality.py defines it) it computes, in that
image: the time gap to the point's scan, the range, the incidence angle (normal by PCA of the 12
nearest true points), whether another surface lies within 3 px (a depth edge: a splat's silhouette)
and the LiDAR's local point spacing there in pixels. A point takes the figures of its nearest seeing
image within the time window. Printed: per class, truly visible points, uncoloured ones and the rate.
"""
import argparse, importlib.util, os
import numpy as np, laspy
from PIL import Image
from scipy.spatial import cKDTree

spec = importlib.util.spec_from_file_location("cq", os.path.join(os.path.dirname(__file__), "colorize_quality.py"))
cq = importlib.util.module_from_spec(spec)
spec.loader.exec_module(cq)


def table(title, labels, visible_cls, uncol_cls, n_visible):
    print(f"\n{title}: class | truly visible | uncoloured | rate | share of all visible-uncoloured")
    total_uncol = max(int(uncol_cls.size and np.isin(uncol_cls, range(len(labels))).sum()), 1)
    for k, name in enumerate(labels):
        v, u = int((visible_cls == k).sum()), int((uncol_cls == k).sum())
        print(f"  {name:28s} {v:9d} {u:8d} {u / max(v, 1):7.2%} {u / total_uncol:7.1%}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("sim")
    ap.add_argument("colorized")
    ap.add_argument("--time-window-s", type=float, default=4.0)
    a = ap.parse_args()
    proj, views = cq.load_views(a.sim)
    truth = laspy.read(f"{a.sim}/ground_truth/{proj['lidars'][0]['name']}_truth.laz")
    pts = np.vstack([truth.x, truth.y, truth.z]).T
    obj = np.asarray(truth["object_id"], dtype=np.int64)
    t_pt = np.asarray(truth.gps_time)
    z = np.load(f"{a.sim}/ground_truth/colorize_truth_hits_facing.npz")
    out = laspy.read(a.colorized)
    colored = np.asarray(out["image_id"], dtype=np.int64) != 0xFFFFFFFF
    n = len(pts)
    # Per point: the nearest seeing image within the window (range), and the smallest gap of any.
    best_range = np.full(n, np.inf)
    best_view = np.full(n, -1)
    best_uv = np.zeros((n, 2), np.int64)
    min_gap = np.full(n, np.inf)
    for i, v in enumerate(views):
        idx, ui, vi = z[f"idx_{i}"], z[f"ui_{i}"], z[f"vi_{i}"]
        gap = np.abs(t_pt[idx] - v["time_s"])
        np.minimum.at(min_gap, idx, gap)
        rng = np.linalg.norm(pts[idx] - v["t_wc"], axis=1)
        ok = (gap <= a.time_window_s) & (rng < best_range[idx])
        sel = idx[ok]
        best_range[sel], best_view[sel] = rng[ok], i
        best_uv[sel] = np.stack([ui[ok], vi[ok]], axis=1)
    visible = np.isfinite(min_gap)
    uncol = visible & ~colored
    print(f"{n} points, truly visible {visible.sum()}, visible-uncoloured {uncol.sum()} ({uncol.sum() / visible.sum():.2%})")
    gap_cls = np.digitize(min_gap, [2.0, a.time_window_s, np.inf - 1])
    table("smallest time gap to a seeing image", ["<= 2 s", f"2-{a.time_window_s:g} s", f"> {a.time_window_s:g} s"],
          gap_cls[visible], gap_cls[uncol], visible.sum())
    inwin = visible & (best_view >= 0)
    kinds = {o["id"]: o["kind"] for o in cq.json.load(open(f"{a.sim}/ground_truth/objects.json"))}
    kind_names = ["ground"] + sorted(set(kinds.values()))
    kind_of = np.array([0] + [kind_names.index(kinds.get(i, "ground")) for i in range(1, obj.max() + 1)])
    kc = kind_of[obj]
    table("object kind (seen within the window)", kind_names, kc[inwin], kc[inwin & uncol], inwin.sum())
    rc = np.digitize(best_range, [5, 10, 20, 30, 45, 70])
    table("range to the nearest seeing camera, m", ["<5", "5-10", "10-20", "20-30", "30-45", "45-70", ">70"],
          rc[inwin], rc[inwin & uncol], inwin.sum())
    # Incidence: PCA normal of the 12 nearest true points (a sample of the in-window visible points).
    rng_gen = np.random.default_rng(1)
    sample = np.nonzero(inwin)[0]
    sample = np.sort(rng_gen.choice(sample, min(len(sample), 300_000), replace=False))
    tree = cKDTree(pts)
    _, nn = tree.query(pts[sample], k=12, workers=2)
    nb = pts[nn] - pts[nn].mean(axis=1, keepdims=True)
    _, vec = np.linalg.eigh(np.einsum("nki,nkj->nij", nb, nb))
    normal = vec[:, :, 0]
    spacing = np.sort(np.linalg.norm(pts[nn[:, 1:4]] - pts[sample][:, None], axis=2), axis=1)[:, -1]
    cam = np.array([views[v]["t_wc"] for v in best_view[sample]])
    ray = pts[sample] - cam
    inc = np.degrees(np.arccos(np.clip(np.abs(np.sum(normal * ray, 1)) / np.linalg.norm(ray, axis=1), 0, 1)))
    ic = np.digitize(inc, [30, 60, 75, 82, 86, 88])
    su = uncol[sample]
    table("incidence at the nearest seeing camera, deg (300k sample)",
          ["<30", "30-60", "60-75", "75-82", "82-86", "86-88", ">88"], ic, ic[su], len(sample))
    fx = views[0]["model"]["fx"]
    spacing_px = fx * spacing / np.linalg.norm(ray, axis=1)
    sc = np.digitize(spacing_px, [1, 2, 4, 8, 16])
    table("3rd-neighbour LiDAR spacing in that image, px (sample)", ["<1", "1-2", "2-4", "4-8", "8-16", ">16"],
          sc, sc[su], len(sample))
    # Depth edge: another surface id within 3 px of the pixel in the nearest seeing image.
    edge = np.zeros(len(sample), bool)
    bv = best_view[sample]
    for i in np.unique(bv):
        m = bv == i
        ids = np.asarray(Image.open(f"{a.sim}/ground_truth/surface_ids/{views[i]['camera']}/{views[i]['name']}"), dtype=np.int64)
        h, w = ids.shape
        uu, vv = best_uv[sample[m], 0], best_uv[sample[m], 1]
        own = ids[vv, uu]
        e = np.zeros(m.sum(), bool)
        for dv in range(-3, 4):
            for du in range(-3, 4):
                e |= ids[np.clip(vv + dv, 0, h - 1), np.clip(uu + du, 0, w - 1)] != own
        edge[m] = e
    ec = edge.astype(int)
    table("another surface within 3 px (sample)", ["no", "yes (depth edge)"], ec, ec[su], len(sample))


if __name__ == "__main__":
    main()
