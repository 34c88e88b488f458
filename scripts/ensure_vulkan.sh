#!/usr/bin/env bash
# Installs lavapipe (Mesa's software Vulkan) when no Vulkan driver is present. Debian/Ubuntu only.
set -euo pipefail
if ls /usr/share/vulkan/icd.d/*.json >/dev/null 2>&1 && ldconfig -p | grep -q libvulkan.so.1; then
  exit 0
fi
echo "No Vulkan driver found: installing lavapipe (mesa-vulkan-drivers libvulkan1)..." >&2
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq mesa-vulkan-drivers libvulkan1 >/dev/null
