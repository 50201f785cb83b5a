#!/usr/bin/env bash
# Configures and builds sunlapse into build/ (Release with debug info).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${SUNLAPSE_BUILD_DIR:-$root/build}
jobs=${SUNLAPSE_JOBS:-$(nproc)}
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j "$jobs"
