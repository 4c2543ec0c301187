#!/usr/bin/env bash
# Sets up (tools/setup.sh) and runs the whole test suite. ORATE_DATA_DIR points at the shared test
# data (default: ../shared/data beside the project).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/tools/setup.sh"
build_dir="${ORATE_BUILD_DIR:-$root/build}"
export OPENBLAS_NUM_THREADS=1
ctest --test-dir "$build_dir" -j "${ORATE_JOBS:-2}" --output-on-failure --timeout 900
