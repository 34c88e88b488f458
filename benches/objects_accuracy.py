#!/usr/bin/env python3
"""Object-map error statistics against the simulator's truth.

usage: objects_accuracy.py SIM_DIR OBJECTS_OUT_DIR [--json]

Reads SIM_DIR/ground_truth/object_map_truth.json and OBJECTS_OUT_DIR/objects.csv (and
observations.csv) written by `georay objects`. Each confirmed object is matched to the nearest true
object of its class (horizontal distance for trunk/pole/hydrant axes, 3D for traffic-light
housings); prints per class: true objects seen at least twice by the detector, confirmed objects,
matched, unmatched, median / p90 / max error of the map and of single observations.
"""
import csv, json, math, sys

def pct(v, q):
    if not v:
        return float("nan")
    v = sorted(v)
    return v[max(1, math.ceil(q * len(v))) - 1]

def med(v):
    if not v:
        return float("nan")
    v = sorted(v); n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])

def dist(truth, p):
    t = truth["position_m"]
    d = [p[0] - t[0], p[1] - t[1], p[2] - t[2]]
    if truth["anchor"] == "vertical_axis":
        d[2] = 0.0
    return math.sqrt(sum(x * x for x in d))

def main():
    sim, out = sys.argv[1], sys.argv[2]
    truth = json.load(open(f"{sim}/ground_truth/object_map_truth.json"))["objects"]
    objects = [r for r in csv.DictReader(open(f"{out}/objects.csv")) if r["confirmed"] == "true"]
    obs = [r for r in csv.DictReader(open(f"{out}/observations.csv")) if r["status"] == "ok"]
    report = {}
    for cls in sorted({t["class"] for t in truth}):
        ts = [t for t in truth if t["class"] == cls]
        mine = [o for o in objects if o["class"] == cls]
        errors, used = [], set()
        for o in mine:
            p = [float(o["x"]), float(o["y"]), float(o["z"])]
            best = min(range(len(ts)), key=lambda i: dist(ts[i], p))
            errors.append(dist(ts[best], p))
            used.add(best)
        single = []
        for o in obs:
            if o["class"] != cls:
                continue
            p = [float(o["corrected_world_x"]), float(o["corrected_world_y"]), float(o["corrected_world_z"])]
            single.append(min(dist(t, p) for t in ts))
        report[cls] = {
            "true_seen_twice": sum(1 for t in ts if t["detections_emitted"] >= 2),
            "confirmed": len(mine),
            "distinct_truth_matched": len(used),
            "map_median_m": med(errors), "map_p90_m": pct(errors, 0.9), "map_max_m": max(errors, default=float("nan")),
            "observation_median_m": med(single), "observation_p90_m": pct(single, 0.9),
        }
    if "--json" in sys.argv:
        print(json.dumps(report, indent=2))
    else:
        for cls, r in report.items():
            print(f"{cls:14s} " + " ".join(f"{k}={v:.3f}" if isinstance(v, float) else f"{k}={v}" for k, v in r.items()))

main()
