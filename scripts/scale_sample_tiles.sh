#!/usr/bin/env bash
# docs/scale_out.md's sample tiles of the 100 km corridor: for each tile index k, simulate only the
# stretch around it (the same world: `--length-m 100000 --from-m 100k-80 --to-m 100(k+1)+80`, the
# tile plus 80 m each side, more than its 60 m of colorize windows and 30 m buffer), plan that
# stretch with the paper plan's tiles (100 m, buffer 30 m), run the tile, and print its marker's
# figures beside the plan's prediction. Usage: scripts/scale_sample_tiles.sh OUT_DIR K... 
# (env GEORAY: the binary, default target/release/georay; BACKEND: cpu or gpu, default cpu).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
G=${GEORAY:-$ROOT/target/release/georay}
OUT=$1; shift
mkdir -p "$OUT"
for k in "$@"; do
  d=$OUT/s$k
  rm -rf "$d"
  /usr/bin/time -f "sim $k: %e s wall %U s user %M KiB" "$G" sim --length-m 100000 \
      --from-m $((k * 100 - 80)) --to-m $(((k + 1) * 100 + 80)) --out "$d" >"$d.sim.log" 2>&1 || { cat "$d.sim.log"; exit 1; }
  tail -1 "$d.sim.log"
  "$G" plan "$d/project.toml" --tile-m 100 --buffer-m 30 --out "$d/plan.json" --json >"$d/plan.out"
  task=$(python3 -c "
import json,sys; p=json.load(open(sys.argv[1])); k=int(sys.argv[2])
t=[x for x in p['tiles'] if abs(x['station_m'][0]-k*100)<1e-6][0]
print([i for i,ids in enumerate(p['tasks']) if t['id'] in ids][0])" "$d/plan.json" "$k")
  /usr/bin/time -f "run-shard $k: %e s wall %U s user %S s sys %M KiB" "$G" run-shard "$d/plan.json" --index "$task" \
      --backend "${BACKEND:-cpu}" --json >"$d/shard.out" 2>"$d.shard.log" || { cat "$d.shard.log"; exit 1; }
  tail -1 "$d.shard.log"
  python3 - "$d" "$k" <<'PY'
import json, sys
d, k = sys.argv[1], int(sys.argv[2])
p = json.load(open(f"{d}/plan.json"))
t = [x for x in p["tiles"] if abs(x["station_m"][0] - k * 100) < 1e-6][0]
m = json.load(open(f"{d}/plan.tiles/tile_{t['id']:05d}.done.json"))
print(f"tile {k}: {m['points']} points owned, {m['points_read']} read, {m['images_used']} images, "
      f"{m['elapsed_s']:.2f} s ({m['backend']}), predicted {t['cost']['predicted_cpu_s']:.2f} CPU-s, "
      f"peak {m['peak_rss_mib']:.0f} MiB, {m['elapsed_s'] / max(m['points_colored'], 1):.3e} s per coloured point")
PY
done
