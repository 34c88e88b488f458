#!/usr/bin/env bash
# The main job on its embedded default: simulate a small corridor and run every capability on it.
# Needs only Rust; no GPU (the CPU twin runs when no real GPU exists).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release -- demo --out demo_out "$@"
