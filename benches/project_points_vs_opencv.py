#!/usr/bin/env python3
"""georay's project_points (CPU twin and GPU kernel) vs cv2.projectPoints, same points, same camera.

Usage: python3 benches/project_points_vs_opencv.py [--json-out FILE]

1. `cargo bench --bench georay_benches -- project_points --output-format bencher` (criterion 0.5):
   ns/iter of `project_points/cpu_twin_1M` and `project_points/gpu_1M` (1,000,000 points; the GPU
   line is absent when no adapter exists).
2. `python3 benches/opencv_project_points.py 1000000 --lattice`: the same lattice and 8-coefficient
   camera as benches/project_points.rs, best of 3.
3. Prints a table and one JSON object: points/s of each and the ratios cpu_twin / opencv and
   gpu / opencv (> 1 means georay is faster).

Both sides time the whole call: georay's includes f64 -> local f32 conversion and (GPU) upload and
readback; OpenCV's is one cv2.projectPoints on f64 points. Caveats: the Python binding always
fills the 2N x 18 Jacobian (288 MB for 1 M points), which C++ callers can skip, and projectPoints is
single-threaded, while the CPU twin is f32 and rayon-parallel; the ratio is "georay vs what a Python
user of OpenCV gets", not a like-for-like kernel comparison. Run from anywhere; it cds to the repo.
"""

import argparse
import json
import os
import platform
import re
import subprocess
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
POINTS = 1_000_000  # keep in sync with POINTS in benches/project_points.rs
BENCHES = {"cpu_twin": "project_points/cpu_twin_1M", "gpu": "project_points/gpu_1M"}
# criterion's bencher format: "test NAME ... bench:   1,234,567 ns/iter (+/- 8,901)"
BENCHER_LINE = re.compile(r"^test\s+(\S+)\s+\.\.\.\s+bench:\s+([\d,]+)\s+ns/iter\s+\(\+/-\s+([\d,]+)\)")


def run(cmd):
    print("$ " + " ".join(cmd), file=sys.stderr, flush=True)
    proc = subprocess.run(cmd, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if proc.returncode != 0:
        sys.stderr.write(proc.stderr[-4000:])
        sys.exit(f"command failed ({proc.returncode}): {' '.join(cmd)}")
    return proc


def georay_bench():
    proc = run(["cargo", "bench", "--bench", "georay_benches", "--", "project_points", "--output-format", "bencher"])
    found = {}
    for line in proc.stdout.splitlines():
        m = BENCHER_LINE.match(line.strip())
        if m:
            found[m.group(1)] = (int(m.group(2).replace(",", "")), int(m.group(3).replace(",", "")))
    adapter = next((l.strip() for l in proc.stderr.splitlines() if "GPU bench" in l), None)
    if BENCHES["cpu_twin"] not in found:
        sys.exit(f"no {BENCHES['cpu_twin']} line in the bench output:\n{proc.stdout}")
    return found, adapter


def opencv_bench():
    proc = run([sys.executable, os.path.join("benches", "opencv_project_points.py"), str(POINTS), "--lattice"])
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    if result.get("points") != POINTS or result.get("generator") != "lattice":
        sys.exit(f"opencv_project_points.py did not time the {POINTS}-point lattice: {result}")
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json-out", help="also write the JSON result to this file")
    args = parser.parse_args()

    found, adapter = georay_bench()
    cv = opencv_bench()
    rows = []
    for key, name in BENCHES.items():
        if name in found:
            ns, spread = found[name]
            rows.append((f"georay {key}", POINTS / (ns * 1e-9), ns * 1e-6, spread * 1e-6))
    rows.append((f"opencv {cv['cv2_version']} ({cv['cv2_threads']} threads)", cv["opencv_points_per_s"],
                 cv["best_s"] * 1e3, None))

    result = {
        "points": POINTS,
        "generator": "lattice (benches/project_points.rs)",
        "cpu_twin_points_per_s": POINTS / (found[BENCHES["cpu_twin"]][0] * 1e-9),
        "gpu_points_per_s": POINTS / (found[BENCHES["gpu"]][0] * 1e-9) if BENCHES["gpu"] in found else None,
        "opencv_points_per_s": cv["opencv_points_per_s"],
        "cv2_version": cv["cv2_version"],
        "cv2_threads": cv["cv2_threads"],
        "gpu_adapter": adapter,
        "cpu_count": os.cpu_count(),
        "machine": platform.machine(),
    }
    result["ratio_cpu_twin_over_opencv"] = result["cpu_twin_points_per_s"] / result["opencv_points_per_s"]
    result["ratio_gpu_over_opencv"] = (
        result["gpu_points_per_s"] / result["opencv_points_per_s"] if result["gpu_points_per_s"] else None
    )

    print(f"{'implementation':<32} {'points/s':>14} {'ms / 1M':>10} {'+/- ms':>8}")
    for label, pps, ms, spread in rows:
        print(f"{label:<32} {pps:>14,.0f} {ms:>10.2f} {'' if spread is None else f'{spread:.2f}':>8}")
    print(f"cpu_twin / opencv = {result['ratio_cpu_twin_over_opencv']:.2f}")
    if result["ratio_gpu_over_opencv"] is not None:
        print(f"gpu / opencv      = {result['ratio_gpu_over_opencv']:.2f}  ({adapter})")
    text = json.dumps(result)
    print(text)
    if args.json_out:
        with open(args.json_out, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
