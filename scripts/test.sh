#!/usr/bin/env bash
# Runs every test: installs lavapipe if needed (GPU tests fail without an adapter), then cargo test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/ensure_vulkan.sh
export GEORAY_DATA="${GEORAY_DATA:-$(pwd)/../shared/data}"
[ -d "$GEORAY_DATA" ] || unset GEORAY_DATA
cargo test --workspace --release "$@"
