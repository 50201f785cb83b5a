#!/usr/bin/env bash
# The README's test command: install, build, run every test tier with CTest.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
build=${SUNLAPSE_BUILD_DIR:-$root/build}
cd "$build"
ctest --output-on-failure -j "${SUNLAPSE_JOBS:-$(nproc)}" "$@"
