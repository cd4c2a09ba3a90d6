#!/usr/bin/env bash
# Installs every Debian package libautosculpt needs to build, test and run.
# Idempotent: packages already present are skipped, and when nothing is
# missing it touches neither the network nor apt's lists.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake pkgconf ccache git
  clang libclang-rt-14-dev
  # library
  libeigen3-dev libceres-dev libsuitesparse-dev libnanoflann-dev
  nlohmann-json3-dev libtinygltf-dev libstb-dev
  # tests and benchmarks
  catch2 libbenchmark-dev
  # viewer (optional at build time; the build skips it when absent)
  libglfw3-dev libimgui-dev libgl-dev libx11-dev libxi-dev
  xvfb xauth libgl1-mesa-dri xdotool
  # Python bindings (optional at build time; the build skips them when absent)
  pybind11-dev python3-dev python3-numpy python3-pytest
  # Blender add-on test (skipped when absent)
  blender
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
# Refresh the lists only when a package is missing from them.
if ! apt-cache show "${missing[0]}" >/dev/null 2>&1 || [ -z "$(ls -A /var/lib/apt/lists 2>/dev/null | grep -v lock)" ]; then
  $SUDO apt-get update -qq
fi
if ! $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/tmp/autosculpt-apt.log 2>&1; then
  # Lists may be stale: refresh once and retry.
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
