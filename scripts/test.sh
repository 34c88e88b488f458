#!/usr/bin/env bash
# Runs every test: installs lavapipe if needed (GPU tests fail without an adapter), then cargo test,
# then (with no arguments) the ONNX detector's feature tests and the Python bindings' pytest suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/ensure_vulkan.sh
export GEORAY_DATA="${GEORAY_DATA:-$(pwd)/../shared/data}"
[ -d "$GEORAY_DATA" ] || unset GEORAY_DATA
# Mesa's Vulkan WSI complains on every device creation when this is unset (headless machines).
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  export XDG_RUNTIME_DIR="${TMPDIR:-/tmp}/georay-xdg-$(id -u)"
  mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
fi
cargo test --workspace --release "$@"
# On a full run (a filtered run is cargo's alone): the optional ONNX detector (feature `onnx`, its
# own small test target), then the Python bindings (fresh venv, wheel, pytest).
if [ "$#" -eq 0 ]; then
  cargo test --release --features onnx --test onnx_detector
  bash scripts/python_test.sh
fi
