#!/usr/bin/env bash
# Speed of `georay sim --scene sequence` on the KITTI 00 excerpt: scans/s, points per scan, rays/s
# and peak RSS, VLP-16 and HDL-64 side by side in one run.
# Usage: benches/sim_sequence_throughput.sh [LENGTH_M] [WORK_DIR] (default 1000 m, /tmp/georay_seq_bench).
# Needs target/release/georay, python3, GEORAY_DATA (or ../shared/data) with evo_test_trajectories;
# peak RSS needs GNU time (/usr/bin/time). The rate is over the whole wall time (scene build, scans,
# IMU and truth files).
set -euo pipefail

cd "$(dirname "$0")/.."
BIN=target/release/georay
LENGTH_M=${1:-1000}
WORK=${2:-/tmp/georay_seq_bench}
[[ -x $BIN ]] || { echo "build first: cargo build --release" >&2; exit 1; }
TIME=/usr/bin/time
[[ -x $TIME ]] || TIME=""
mkdir -p "$WORK"

for lidar in vlp16 hdl64; do
    out="$WORK/kitti00_${lidar}"
    rm -rf "$out"
    start=$(date +%s.%N)
    if [[ -n $TIME ]]; then
        "$TIME" -v -o "$out.time" "$BIN" sim --scene sequence --path kitti00 --lidar "$lidar" \
            --length-m "$LENGTH_M" --out "$out" --json >"$out.json"
    else
        "$BIN" sim --scene sequence --path kitti00 --lidar "$lidar" --length-m "$LENGTH_M" --out "$out" --json >"$out.json"
    fi
    end=$(date +%s.%N)
    python3 - "$lidar" "$out" "$start" "$end" "$LENGTH_M" <<'PY'
import json, re, sys
lidar, out, start, end, length_m = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
s = json.load(open(out + ".json"))
meta = json.load(open(out + "/sequence.json"))
model = meta["lidar"]["model"]
rays = len(model["elevations_rad"]) * model["firings_per_revolution"] * s["scans"]
wall = end - start
rss = "n/a"
try:
    rss = f'{int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", open(out + ".time").read()).group(1)) / 1024:.0f} MiB'
except (OSError, AttributeError):
    pass
print(f"{lidar}: {length_m} m, {s['scans']} scans in {wall:.1f} s = {s['scans'] / wall:.2f} scans/s, "
      f"{s['points'] / s['scans']:.0f} points/scan, {rays / wall / 1e6:.2f} M rays/s, "
      f"{s['scene_objects']} objects, peak RSS {rss}")
PY
done
