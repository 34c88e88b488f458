#!/usr/bin/env bash
# The Python bindings end to end: a fresh venv, the wheel built by maturin (release, reusing the
# workspace's target/ so the library is not compiled twice), installed, then pytest (python/tests,
# which also runs examples/python/colorize_demo.py). Exits non-zero on any failure, and when
# pytest collected no test (its exit 5).
set -euo pipefail
cd "$(dirname "$0")/.."
started=$(date +%s)
bash scripts/ensure_vulkan.sh   # render_points needs a wgpu adapter (lavapipe will do)
export GEORAY_DATA="${GEORAY_DATA:-$(pwd)/../shared/data}"
[ -d "$GEORAY_DATA" ] || unset GEORAY_DATA
# Absolute: pytest runs from python/, and CI passes a relative ../shared/data.
if [ -n "${GEORAY_DATA:-}" ]; then GEORAY_DATA="$(cd "$GEORAY_DATA" && pwd)"; export GEORAY_DATA; fi
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  export XDG_RUNTIME_DIR="${TMPDIR:-/tmp}/georay-xdg-$(id -u)"
  mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 -m venv "$work/venv"
py="$work/venv/bin/python"
"$py" -m pip install -q --upgrade pip
"$py" -m pip install -q maturin numpy pytest opencv-python-headless evo 'laspy[lazrs]' matplotlib
# The CLI the tests compare the bindings with (same library build as the wheel's).
cargo build --release --bin georay
export GEORAY_BIN="$(pwd)/target/release/georay"
(cd python && "$work/venv/bin/maturin" build --release --out "$work/wheels")
"$py" -m pip install -q "$work"/wheels/georay-*.whl
rc=0
(cd python && "$py" -m pytest -q tests) || rc=$?
echo "python_test.sh: $(( $(date +%s) - started )) s (pytest exit $rc)"
if [ "$rc" -eq 5 ]; then
  echo "python_test.sh: pytest collected no test" >&2
  exit 1
fi
exit "$rc"
