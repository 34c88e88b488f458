#!/usr/bin/env bash
# Fuzz georay's file readers and grow the committed corpora (tests/data/fuzz/<format>/).
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]     default: 60 s for each of the 12 targets
#
# Targets (one per format georay reads): las laz ply pcd kitti_bin sbet tum kitti_poses euroc csv
# kitti_calib project (tests/integration/fuzz_targets.rs). The driver, examples/fuzz_readers, is a
# mutation fuzzer on stable Rust: proptest draws a corpus entry plus a few byte/word/token/splice
# edits, the result goes through the format's reader and `georay inspect`'s summary, and proptest's
# shrinking minimises what is kept. Kept: inputs that gave an outcome not seen before (new-*), bugs
# (panic-*, unnamed-* = the error does not name the file, unlocated-* = it does not say where) and
# inputs that hang (hang-*) or kill the process (abort-*, e.g. a huge allocation). Each folder stays
# under a size budget (48 KiB). Bugs make the script exit 1: fix the reader, keep the input as a
# regression case (rename it fixed-*), rerun.
#
# CI does not fuzz: `cargo test --release --test integration fuzz_replay` replays every corpus file
# (no panic; every error names the file and where). New formats add a target there and a seed here.
# Runs niced (the machine is shared); FUZZ_RNG=N picks the first random seed (default 1).
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-60}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    targets=(las laz ply pcd kitti_bin sbet tum kitti_poses euroc csv kitti_calib project)
fi
corpus=tests/data/fuzz
work=$(mktemp -d "${TMPDIR:-/tmp}/georay-fuzz.XXXXXX")
trap 'rm -rf "$work"' EXIT

cargo build --release --example fuzz_readers
driver=target/release/examples/fuzz_readers
if [ ! -d "$corpus/las" ]; then
    "$driver" --write-seeds --corpus "$corpus"
fi

status=0
for target in "${targets[@]}"; do
    rng=${FUZZ_RNG:-1}
    left=$seconds
    # A crash ends the driver: save its last input, then go on with another random seed.
    while [ "$left" -gt 0 ]; do
        start=$(date +%s)
        set +e
        nice -n 19 timeout $((left + 120)) "$driver" --target "$target" --seconds "$left" \
            --corpus "$corpus" --work "$work" --rng-seed "$rng"
        rc=$?
        set -e
        if [ $rc -eq 1 ] || [ $rc -eq 2 ]; then
            status=1   # bugs found (1) or a hang saved by the driver (2)
        elif [ $rc -ne 0 ]; then
            input=$(find "$work/$target" -maxdepth 1 -name 'fuzz*' -o -maxdepth 1 -name 'calib.txt' \
                -o -maxdepth 1 -name 'project.toml' | head -1)
            if [ -n "$input" ]; then
                ext=${input##*.}
                hash=$(sha256sum "$input" | cut -c1-16)
                cp "$input" "$corpus/$target/abort-$hash.$ext"
                echo "fuzz $target: driver died (exit $rc): input saved as $corpus/$target/abort-$hash.$ext" >&2
            fi
            status=1
        fi
        left=$((left - ($(date +%s) - start)))
        rng=$((rng + 1))
        [ $rc -eq 0 ] && break
    done
done
du -sh "$corpus"/* | sort -h
exit $status
