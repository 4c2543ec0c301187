#!/usr/bin/env bash
# Installs every Debian package orate needs (Debian 12, as root or with sudo) and builds it.
# Idempotent: packages already there are skipped by apt, the build is incremental.
#
#   tools/setup.sh                # install + configure + build into build/
#   ORATE_BUILD_DIR=out tools/setup.sh
#   ORATE_SKIP_APT=1 tools/setup.sh   # build only
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${ORATE_BUILD_DIR:-$root/build}"
jobs="${ORATE_JOBS:-2}"

packages=(
  # toolchain
  cmake ninja-build g++ pkg-config
  # core
  libfmt-dev libspdlog-dev libeigen3-dev nlohmann-json3-dev libcli11-dev
  # audio
  libsndfile1-dev libsamplerate0-dev libfftw3-dev
  # speech
  libespeak-ng-dev espeak-ng-data flite1-dev libpocketsphinx-dev libsphinxbase-dev
  pocketsphinx-en-us
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev python3 sox
)

if [[ "${ORATE_SKIP_APT:-0}" != 1 ]]; then
  sudo=""
  if [[ "$(id -u)" != 0 ]]; then sudo="sudo"; fi
  missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "setup: installing ${missing[*]}"
    $sudo apt-get update -q
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
  fi
fi

cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo ${ORATE_CMAKE_ARGS:-}
cmake --build "$build_dir" -j "$jobs"
echo "setup: built $build_dir/orate"
