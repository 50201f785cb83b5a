#!/usr/bin/env bash
# The README's test command: install, build, run every test tier with CTest.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
build=${SUNLAPSE_BUILD_DIR:-$root/build}
cd "$build"
# install-deps.sh installed Mesa's EGL, so headless OpenGL 4.5 is here: a GL
# test that finds no context fails (tests/support/test_support.h) instead of
# skipping. SUNLAPSE_REQUIRE_GL=0 runs on a machine known to lack it.
export SUNLAPSE_REQUIRE_GL=${SUNLAPSE_REQUIRE_GL:-1}
ctest --output-on-failure -j "${SUNLAPSE_JOBS:-$(nproc)}" "$@"
