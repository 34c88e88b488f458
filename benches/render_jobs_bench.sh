#!/usr/bin/env bash
# Batch rendering throughput: `georay render` of perspective views at 1920x1080 over a synthetic
# tile of N points (1 M and 10 M, uniform over 60 m x 60 m around the simulated corridor's
# trajectory, heights 0..10 m, written as LAZ with laspy), every view drawing every point (range
# 200 m). Prints views/s and peak RSS (GNU time) per N as a table and JSON.
# Usage: benches/render_jobs_bench.sh [WORK_DIR]   (needs `pip install 'laspy[lazrs]' numpy`)
set -euo pipefail
cd "$(dirname "$0")/.."
WORK=${1:-target/bench_render_jobs}
GEORAY=target/release/georay
[ -x "$GEORAY" ] || cargo build --release
mkdir -p "$WORK"
[ -f "$WORK/sim/project.toml" ] || "$GEORAY" sim --scene corridor --length-m 60 --out "$WORK/sim" > /dev/null
results=()
for N in 1000000 10000000; do
  python3 - "$WORK" "$N" <<'EOF'
import sys, numpy as np, laspy
import os
work, n = os.path.abspath(sys.argv[1]), int(sys.argv[2])
rng = np.random.default_rng(7)
header = laspy.LasHeader(point_format=1, version="1.2")
header.scales = [0.001, 0.001, 0.001]
header.offsets = [0, 0, 0]
las = laspy.LasData(header)
las.x = rng.uniform(0, 60, n); las.y = rng.uniform(-30, 30, n); las.z = rng.uniform(0, 10, n)
las.gps_time = np.full(n, 302401.0)
las.write(f"{work}/tile_{n}.laz")
text = open(f"{work}/sim/project.toml").read()
import re
text = re.sub(r'paths = \[[^\]]*\]', f'paths = ["{work}/tile_{n}.laz"]', text, count=1)
open(f"{work}/sim/project_{n}.toml", "w").write(text)
open(f"{work}/job_{n}.toml", "w").write(
    f'project = "sim/project_{n}.toml"\n\n[[views]]\nkind = "perspective"\nevery_m = 4.0\nrange_m = 200.0\nsize_px = [1920, 1080]\n')
EOF
  rm -rf "$WORK/out_$N"
  /usr/bin/time -f "%e %M" -o "$WORK/time_$N" "$GEORAY" render "$WORK/job_$N.toml" --out "$WORK/out_$N" --json > "$WORK/render_$N.json"
  read -r wall rss_kb < "$WORK/time_$N"
  views=$(python3 -c "import json;print(json.load(open('$WORK/render_$N.json'))['rendered'])")
  results+=("{\"points\": $N, \"views\": $views, \"wall_s\": $wall, \"views_per_s\": $(python3 -c "print(round($views/$wall,3))"), \"peak_rss_mb\": $(python3 -c "print(round($rss_kb/1024,1))")}")
done
echo "| points per view | views | wall, s | views/s | peak RSS, MB |"
echo "|---|---|---|---|---|"
for r in "${results[@]}"; do python3 -c "import json;d=json.loads('$r');print(f\"| {d['points']:,} | {d['views']} | {d['wall_s']} | {d['views_per_s']} | {d['peak_rss_mb']} |\")"; done
printf '[%s]\n' "$(IFS=,; echo "${results[*]}")"
