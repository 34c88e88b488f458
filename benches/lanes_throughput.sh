#!/usr/bin/env bash
# Lane QC benchmark (issue 15): simulate a lanes corridor (default 5 km), then time
# `georay lanes extract` (points/s) and `georay lanes show` (snapshots/s), and score the extraction
# against the simulator's truth (marking-point F1, median width error, ROI recall / false length).
# Usage: benches/lanes_throughput.sh [LENGTH_M] [WORK_DIR]   (extraction is CPU only: no kernel)
set -euo pipefail
LENGTH_M="${1:-5000}"
WORK="${2:-${TMPDIR:-/tmp}/georay_lanes_bench_${LENGTH_M}}"
cd "$(dirname "$0")/.."
cargo build --release --quiet
BIN=target/release/georay
rm -rf "$WORK"
mkdir -p "$WORK"
now() { date +%s.%N; }
t0=$(now)
"$BIN" sim --scene lanes --length-m "$LENGTH_M" --lidar-noise-m 0.01 --no-kitti --out "$WORK/sim" --json > "$WORK/sim.json"
t1=$(now)
"$BIN" lanes extract "$WORK/sim/project.toml" --out "$WORK/extract" --json > "$WORK/extract.json"
t2=$(now)
"$BIN" lanes score "$WORK/sim" "$WORK/extract" --json > "$WORK/score.json"
t3=$(now)
"$BIN" lanes show "$WORK/sim/project.toml" --rois "$WORK/extract/rois.json" --out "$WORK/show" --json > "$WORK/show.json"
t4=$(now)
python3 - "$WORK" "$t0" "$t1" "$t2" "$t3" "$t4" "$LENGTH_M" <<'PY'
import json, sys
work, t0, t1, t2, t3, t4, length = sys.argv[1], *map(float, sys.argv[2:7]), sys.argv[7]
ex = json.load(open(f"{work}/extract.json"))
sc = json.load(open(f"{work}/score.json"))
sh = json.load(open(f"{work}/show.json"))
pts = ex["stream"]["points_read"]
print(f"lanes corridor {length} m: {pts} LiDAR points, {ex['rois']} ROIs ({ex['narrow_rois']} narrow, {ex['ambiguous_rois']} ambiguous)")
print(f"sim            {t1 - t0:8.1f} s")
print(f"extract        {t2 - t1:8.1f} s   {pts / (t2 - t1):12.0f} points/s")
print(f"show           {t4 - t3:8.1f} s   {sh['pngs_written'] / (t4 - t3):12.2f} snapshots/s ({sh['pngs_written']} PNGs)")
print(f"marking F1     {100 * sc['marking_f1']:8.2f} %  (precision {100 * sc['marking_precision']:.2f} %, recall {100 * sc['marking_recall']:.2f} %)")
print(f"width error    {1000 * sc['median_width_error_m']:8.1f} mm median ({1000 * sc['median_width_error_measured_m']:.1f} mm measured samples, p95 {1000 * sc['p95_width_error_m']:.1f} mm)")
print(f"ROI recall     {100 * sc['roi_recall']:8.2f} %  of {sc['true_roi_length_m']:.1f} m true narrow/ambiguous length")
print(f"ROI false      {100 * sc['false_roi_fraction']:8.2f} %  of {sc['roi_length_m']:.1f} m ROI length")
PY
