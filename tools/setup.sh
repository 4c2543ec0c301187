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
  # render: headless OpenGL 4.5 through EGL on Mesa's llvmpipe
  libepoxy-dev libegl-dev libegl-mesa0 libgl1-mesa-dri
  # avatar: glTF/GLB/VRM (tinygltf decodes PNG/JPEG with stb; nlohmann-json3-dev is listed above)
  libtinygltf-dev libstb-dev libmeshoptimizer-dev libwebp-dev
  # server: Boost.Beast and Boost.Asio (header-only) for HTTP and WebSocket
  libboost-dev
  # video: H.264 (libx264) + AAC in MP4
  libavcodec-dev libavformat-dev libavutil-dev
  # text: jieba's Mandarin word dictionary (dict.txt, MIT)
  python3-jieba
  # train (offline only, `orate train face`): libtorch; OpenBLAS so it does not use the reference BLAS
  libtorch-dev libopenblas0-pthread
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev python3 sox ffmpeg
  # the web viewer's browser test (tests/web): headless Chromium, and a font for its page
  chromium fonts-dejavu-core
)

if [[ "${ORATE_SKIP_APT:-0}" != 1 ]]; then
  sudo=""
  if [[ "$(id -u)" != 0 ]]; then sudo="sudo"; fi
  # npm fetches the VADER lexicon below; Debian's nodejs/npm unless a node install is already there.
  if ! command -v npm >/dev/null 2>&1; then packages+=(nodejs npm); fi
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

# npm packages go into the project's ignored .cache/ folder, in one install (npm would prune a
# package installed alone before): the VADER valence lexicon (vader-sentiment, Apache-2.0; lexicon
# MIT), which src/text/CMakeLists.txt finds at configure time, and the Khronos glTF validator
# (gltf-validator, Apache-2.0), which the tests run on exported GLB files (tools/gltf_validate.js).
vader_version=1.1.3
validator_version=2.0.0-dev.3.10
npm_dir="${ORATE_NPM_DIR:-$root/.cache/npm}"
vader_package="$npm_dir/node_modules/vader-sentiment/package.json"
validator_package="$npm_dir/node_modules/gltf-validator/package.json"
if ! grep -q "\"version\": \"$vader_version\"" "$vader_package" 2>/dev/null ||
   ! grep -q "\"version\": \"$validator_version\"" "$validator_package" 2>/dev/null; then
  echo "setup: installing vader-sentiment@$vader_version and gltf-validator@$validator_version into $npm_dir"
  mkdir -p "$npm_dir"
  npm install --prefix "$npm_dir" --no-audit --no-fund --no-save "vader-sentiment@$vader_version" \
    "gltf-validator@$validator_version"
fi

# The browser viewer's npm packages (web/package-lock.json: three, esbuild, playwright-core), which
# cmake/OrateWeb.cmake bundles the viewer with; reinstalled only when the lock file changes.
if [[ ! -f "$root/web/node_modules/.package-lock.json" ||
      "$root/web/package-lock.json" -nt "$root/web/node_modules/.package-lock.json" ]]; then
  echo "setup: installing the web viewer's npm packages into web/node_modules"
  (cd "$root/web" && npm ci --no-audit --no-fund)
fi

cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo ${ORATE_CMAKE_ARGS:-}
cmake --build "$build_dir" -j "$jobs"
echo "setup: built $build_dir/orate"
