#!/usr/bin/env bash
# Installs the Debian bookworm packages floorbench needs, skipping what is already there.
# Run as root (or with sudo). Idempotent: a second run installs nothing.
set -euo pipefail

packages=(
  cmake g++ make pkg-config
  libeigen3-dev libceres-dev libopencv-dev
  libcli11-dev nlohmann-json3-dev
  libgtest-dev libbenchmark-dev
  libembree-dev libtinygltf-dev libstb-dev libtbb-dev
  libpng-dev libdeflate-dev libjpeg-dev libopenexr-dev  # core's image codecs (core/image_codecs.h)
  libopenni2-dev libfreenect-dev libsqlite3-dev
  python3-matplotlib
  clang libclang-rt-14-dev  # tools/sanitize.sh (CI too): libFuzzer, ASan, UBSan (TSan is GCC's)
  lld  # links five times faster than GNU ld (CMakeLists.txt)
  slurm-wlm munge iproute2  # the one-node Slurm cluster of tests/tools/sweep_slurm_test.cc
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null; then SUDO=sudo; else
    echo "install-deps: missing ${missing[*]}; run as root to install them" >&2
    exit 2
  fi
fi
echo "install-deps: installing ${missing[*]}"
${SUDO:-} apt-get update -q
DEBIAN_FRONTEND=noninteractive ${SUDO:-} apt-get install -y -q --no-install-recommends "${missing[@]}"
