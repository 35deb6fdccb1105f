#!/usr/bin/env bash
# Installs the Debian 12 packages spt needs, only those that are missing. Idempotent and quiet
# when everything is already there. Run as root (or with sudo available).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libvulkan-dev glslang-tools spirv-tools mesa-vulkan-drivers vulkan-validationlayers vulkan-tools
  libglfw3-dev libglm-dev libopenimageio-dev openimageio-tools libopenexr-dev libpng-dev libflann-dev
  libimgui-dev libgtest-dev libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev
  libbenchmark-dev xvfb xauth libx11-dev
  slurm-wlm munge parallel  # the structure database's distributed builds and their test (scripts/db)
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
((${#missing[@]})) || exit 0

echo "bootstrap: installing ${#missing[@]} missing package(s): ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "bootstrap: done"
