#!/usr/bin/env bash
# Throughput and peak memory of `georay sim` on the corridor: a 200 m and a 1000 m run.
# Usage: benches/sim_throughput.sh [LONG_M] (default 1000; use 500 on slow machines).
# Needs target/release/georay (cargo build --release) and python3; peak RSS needs GNU time
# (/usr/bin/time, Debian package `time`). Rates are the run's totals over its whole wall time
# (trajectory, IMU, images and LiDAR are written one after another).
set -euo pipefail

cd "$(dirname "$0")/.."
BIN=target/release/georay
LONG_M=${1:-1000}
[[ -x $BIN ]] || { echo "build first: cargo build --release" >&2; exit 1; }
TIME=/usr/bin/time
[[ -x $TIME ]] || TIME=""

run() {
    local length_m=$1 out=$2
    rm -rf "$out"
    local start end
    start=$(date +%s.%N)
    if [[ -n $TIME ]]; then
        "$TIME" -v -o "$out.time" "$BIN" sim --scene corridor --length-m "$length_m" --out "$out" --json >"$out.json"
    else
        "$BIN" sim --scene corridor --length-m "$length_m" --out "$out" --json >"$out.json"
    fi
    end=$(date +%s.%N)
    python3 - "$length_m" "$out" "$start" "$end" <<'EOF'
import json, re, sys
length_m, out, start, end = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
summary = json.load(open(out + ".json"))
wall_s = end - start
rss = "n/a (no /usr/bin/time)"
try:
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", open(out + ".time").read())
    rss = f"{int(m.group(1)) / 1024:.0f} MiB"
except OSError:
    pass
print(f"{length_m:>5} m corridor: wall {wall_s:.1f} s, {summary['lidar_points']} LiDAR points "
      f"({summary['lidar_points'] / wall_s / 1e6:.2f} M points/s), {summary['image_pixels']} pixels "
      f"({summary['image_pixels'] / wall_s / 1e6:.2f} M pixels/s), {summary['images']} images, "
      f"drive {summary['duration_s']:.1f} s, peak RSS {rss}")
EOF
}

run 200 /tmp/sim200m
run "$LONG_M" "/tmp/sim${LONG_M}m"
