#!/usr/bin/env bash
# Throughput and peak memory of `georay colorize` on the simulated corridor.
# Usage: benches/colorize_throughput.sh [LENGTH_M ...]   (default: 200 400)
# Env: BIN (default target/release/georay), BACKENDS (default "cpu gpu"), CHUNKS (default
# "262144 1048576"), WORK (default /tmp/georay_colorize_bench).
# Per backend and chunk size: wall time, points/s and visibility tests/s from the --json summary,
# and peak RSS and CPU time (user + sys) from GNU time (/usr/bin/time, Debian package `time`). Memory should be bounded by
# the chunk size (about three chunks plus the images in the time window), not by the corridor
# length: the corridors (200 m and 400 m by default) are compared at each chunk size. A gpu run on a machine
# without an adapter fails and is reported as such.
set -euo pipefail

cd "$(dirname "$0")/.."
BIN=${BIN:-target/release/georay}
LENGTHS=("$@")
[[ ${#LENGTHS[@]} -gt 0 ]] || LENGTHS=(200 400)
BACKENDS=${BACKENDS:-"cpu gpu"}
CHUNKS=${CHUNKS:-"262144 1048576"}
WORK=${WORK:-/tmp/georay_colorize_bench}
[[ -x $BIN ]] || { echo "build first: cargo build --release (or set BIN)" >&2; exit 1; }
TIME=/usr/bin/time
[[ -x $TIME ]] || { echo "peak RSS needs GNU time: apt-get install -y time" >&2; TIME=""; }
mkdir -p "$WORK"

sim() {
    local length_m=$1 out="$WORK/sim${1}m"
    if [[ ! -f $out/project.toml ]]; then
        rm -rf "$out"
        "$BIN" sim --scene corridor --length-m "$length_m" --no-kitti --out "$out" --json >"$out.sim.json"
    fi
}

colorize() {
    local length_m=$1 backend=$2 chunk=$3
    local tag="$WORK/c${length_m}m_${backend}_${chunk}"
    local cmd=("$BIN" colorize "$WORK/sim${length_m}m/project.toml" --out "$tag.laz" --backend "$backend"
        --chunk-points "$chunk" --json)
    local start end rc=0
    start=$(date +%s.%N)
    if [[ -n $TIME ]]; then
        "$TIME" -v -o "$tag.time" "${cmd[@]}" >"$tag.json" 2>"$tag.err" || rc=$?
    else
        "${cmd[@]}" >"$tag.json" 2>"$tag.err" || rc=$?
    fi
    end=$(date +%s.%N)
    python3 - "$length_m" "$backend" "$chunk" "$tag" "$start" "$end" "$rc" <<'EOF'
import json, re, sys
length_m, backend, chunk, tag, start, end, rc = sys.argv[1:8]
wall_s = float(end) - float(start)
if rc != "0":
    err = open(tag + ".err").read().strip().splitlines()
    print(f"{length_m:>5} m  {backend:<3} chunk {int(chunk):>8}: FAILED ({err[-1] if err else 'rc ' + rc})")
    sys.exit(0)
s = json.load(open(tag + ".json"))
rss, cpu = "n/a", "n/a"
try:
    text = open(tag + ".time").read()
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", text)
    rss = f"{int(m.group(1)) / 1024:.0f} MiB"
    # CPU seconds (user + sys) are the fairer figure on a shared machine than the wall time.
    user, system = (float(re.search(rf"{k} time \(seconds\): ([0-9.]+)", text).group(1)) for k in ("User", "System"))
    cpu = f"{user + system:.1f} s"
except (OSError, AttributeError):
    pass
print(f"{length_m:>5} m  {s['backend']:<3} chunk {int(chunk):>8}: {s['points_in']:>9} points, "
      f"{s['points_coloured'] / max(s['points_in'], 1):.2f} coloured, {s['chunks']:>3} chunks, "
      f"colorize {s['elapsed_s']:.1f} s (wall {wall_s:.1f} s), {s['points_per_s'] / 1e6:.3f} M points/s, "
      f"{s['visibility_tests_per_s'] / 1e6:.3f} M visibility tests/s, CPU {cpu}, peak RSS {rss}")
EOF
    rm -f "$tag.laz"
}

for length_m in "${LENGTHS[@]}"; do
    sim "$length_m"
done
for backend in $BACKENDS; do
    for chunk in $CHUNKS; do
        for length_m in "${LENGTHS[@]}"; do
            colorize "$length_m" "$backend" "$chunk"
        done
    done
done
