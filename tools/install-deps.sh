#!/usr/bin/env bash
# Installs every Debian 12 package Mimic's build, tests and tools need.
# Idempotent: apt-get skips what is already installed.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git clang lld libclang-rt-14-dev
  libglfw3-dev libglm-dev libosd-dev libopenmesh-dev libceres-dev libeigen3-dev
  libusb-1.0-0-dev libhidapi-dev libtinygltf-dev libopenexr-dev libimgui-dev
  libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev libstb-dev libcli11-dev
  libegl-dev libopengl-dev libgl-dev libgles-dev libegl1 libegl-mesa0 libgl1-mesa-dri libopengl0
  xvfb xauth openexr imagemagick fonts-dejavu-core
)
# The machine image may ship its own Node.js; Debian's npm conflicts with it.
command -v npm >/dev/null 2>&1 || packages+=(nodejs npm)

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi

export DEBIAN_FRONTEND=noninteractive
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
fi

# Khronos' glTF validator, used by the export tests (npm registry).
here=$(cd "$(dirname "$0")" && pwd)
if [ ! -d "$here/gltf-validator/node_modules/gltf-validator" ]; then
  (cd "$here/gltf-validator" && npm install --no-audit --no-fund --silent)
fi
