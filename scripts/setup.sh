#!/usr/bin/env bash
# One set-up step: install the Debian 12 packages the project needs (only those missing), then
# configure and build with CMake. Idempotent; downloads nothing but Debian packages.
#
#   scripts/setup.sh [build-dir]          (default: build; extra CMake args via ONSAC_CMAKE_ARGS)
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev libboost-dev libboost-filesystem-dev libtomlplusplus-dev
  libcli11-dev nlohmann-json3-dev
  libmujoco-dev libqhull-dev libbullet-dev libode-dev libtinyxml2-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-matplotlib python3-numpy
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "setup: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
    SUDO="sudo"
  fi
  # (env: sudo does not pass the caller's environment on)
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

BUILD_DIR="${1:-build}"
JOBS="${ONSAC_JOBS:-$(nproc)}"
# shellcheck disable=SC2086
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release ${ONSAC_CMAKE_ARGS:-}
cmake --build "$BUILD_DIR" -j "$JOBS"
