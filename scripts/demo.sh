#!/usr/bin/env bash
# The main job on its embedded default: simulate a small corridor and run every capability on it.
# Needs only Rust; no GPU (the CPU twin runs when no real GPU exists).
set -euo pipefail
cd "$(dirname "$0")/.."
# The Vulkan loader (probed for an adapter) complains on stderr without a runtime dir.
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  export XDG_RUNTIME_DIR="${TMPDIR:-/tmp}/georay-xdg-$(id -u)"
  mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
fi
cargo run --release -- demo --out demo_out "$@"
