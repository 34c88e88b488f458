#!/usr/bin/env bash
# The colorization anchor workload: 4,000,000 points and ~260 images, LAZ in to LAZ out.
#
# An open-source occlusion-aware CPU colorizer reports 4 M points x 260 views in about 150 s; the
# goal for georay on a 2-core machine is under 5 s for the same work (issue 13 item 5; was 20 s). This script builds that work
# from the simulator: an 880 m corridor (3 cameras, ~88 stations -> ~260 images of 640x400 px), its
# LiDAR thinned evenly (every n/4M-th point, time order kept) to exactly 4,000,000 points with laspy,
# then `georay colorize` on it per backend, timed with GNU time (wall, peak RSS).
#
# Usage: benches/colorize_anchor.sh            Env: BIN (target/release/georay), BACKENDS ("cpu gpu"),
#        WORK (/tmp/georay_colorize_anchor), POINTS (4000000), LENGTH_M (880)
# Needs: python3 with laspy[lazrs] (pip install "laspy[lazrs]"), /usr/bin/time (apt-get install time).
set -euo pipefail

cd "$(dirname "$0")/.."
BIN=${BIN:-target/release/georay}
BACKENDS=${BACKENDS-"cpu gpu"}
WORK=${WORK:-/tmp/georay_colorize_anchor}
POINTS=${POINTS:-4000000}
LENGTH_M=${LENGTH_M:-880}
ANCHOR_S=150
GOAL_S=5
[[ -x $BIN ]] || { echo "build first: cargo build --release (or set BIN)" >&2; exit 1; }
python3 -c "import laspy, lazrs" 2>/dev/null || { echo "needs: pip install 'laspy[lazrs]'" >&2; exit 1; }
mkdir -p "$WORK"
SIM="$WORK/sim${LENGTH_M}m"
if [[ ! -f $SIM/project.toml ]]; then
    rm -rf "$SIM"
    echo "simulating a ${LENGTH_M} m corridor (about a minute per km on 2 cores)..."
    "$BIN" sim --scene corridor --length-m "$LENGTH_M" --no-kitti --out "$SIM" --json >"$SIM.sim.json"
fi
THIN="$WORK/thinned_${POINTS}.laz"
if [[ ! -f $THIN ]]; then
    python3 - "$SIM" "$THIN" "$POINTS" <<'EOF'
import glob, sys
import laspy, numpy as np
sim, out, n_out = sys.argv[1], sys.argv[2], int(sys.argv[3])
src = sorted(glob.glob(f"{sim}/lidar/*.laz"))[0]
las = laspy.read(src)
n = len(las.points)
if n < n_out:
    sys.exit(f"{src} has {n} points, fewer than {n_out}: simulate a longer corridor (LENGTH_M)")
keep = np.floor(np.arange(n_out) * (n / n_out)).astype(np.int64)
thin = laspy.LasData(las.header)
thin.points = las.points[keep]
thin.write(out)
print(f"thinned {src}: {n} -> {n_out} points ({out})")
EOF
fi
IMAGES=$(find "$SIM/cameras" -name '*.png' | wc -l)
echo "work: $POINTS points, $IMAGES images in the project"
TIME=/usr/bin/time
[[ -x $TIME ]] || TIME=""
for backend in $BACKENDS; do
    tag="$WORK/out_${backend}"
    cmd=("$BIN" colorize "$SIM/project.toml" --input "$THIN" --out "$tag.laz" --backend "$backend" --json)
    rc=0
    start=$(date +%s.%N)
    if [[ -n $TIME ]]; then "$TIME" -v -o "$tag.time" "${cmd[@]}" >"$tag.json" 2>"$tag.err" || rc=$?
    else "${cmd[@]}" >"$tag.json" 2>"$tag.err" || rc=$?; fi
    end=$(date +%s.%N)
    python3 - "$backend" "$tag" "$start" "$end" "$rc" "$ANCHOR_S" "$GOAL_S" <<'EOF'
import json, re, sys
backend, tag, start, end, rc, anchor_s, goal_s = sys.argv[1:8]
wall = float(end) - float(start)
if rc != "0":
    err = open(tag + ".err").read().strip().splitlines()
    print(f"{backend}: FAILED ({err[-1] if err else 'rc ' + rc})")
    sys.exit(0)
s = json.load(open(tag + ".json"))
rss, cpu = "n/a", "n/a"
try:
    text = open(tag + ".time").read()
    kib = re.search(r"Maximum resident set size .kbytes.: ([0-9]+)", text).group(1)
    rss = f"{int(kib) / 1024:.0f} MiB"
    # CPU seconds (user + sys): the fairer figure when other work shares the cores.
    cpu = sum(float(re.search(rf"{k} time .seconds.: ([0-9.]+)", text).group(1)) for k in ("User", "System"))
    cpu = f"{cpu:.1f} s"
except (OSError, AttributeError):
    pass
print(f"{backend}: wall {wall:.1f} s, {s['points_in'] / wall / 1e6:.2f} M points/s end to end, "
      f"{s['visibility_tests'] / 1e6:.1f} M visibility tests ({s['visibility_tests'] / wall / 1e6:.1f} M/s), "
      f"images used {s['images_used']}, coloured {s['points_coloured'] / s['points_in']:.1%}, CPU {cpu}, peak RSS {rss}; "
      f"anchor {anchor_s} s / ours = {float(anchor_s) / wall:.1f}x, goal {goal_s} s {'met' if wall < float(goal_s) else 'NOT met'}")
EOF
done
