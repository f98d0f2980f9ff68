#!/usr/bin/env bash
# Installs the Debian 12 packages bridgelb needs to build, test and plot — only those missing.
# Run as root (or with sudo available). Used by tools/quickstart.sh and tools/test.sh.
set -euo pipefail

PACKAGES=(
  build-essential cmake git pkg-config
  libeigen3-dev libhdf5-dev libvtk9-dev
  libtomlplusplus-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev
  libopenmpi-dev openmpi-bin
  python3 python3-matplotlib python3-numpy python3-lz4
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null; then SUDO=sudo; else
    echo "install-deps: missing ${missing[*]} — run as root or install them" >&2; exit 2
  fi
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
