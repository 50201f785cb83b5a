#!/usr/bin/env bash
# The runtime's benchmark on an NVIDIA GPU machine, in one short run: builds
# only what the benchmark needs (Release), then times our PCA path (K = 16)
# against the paper's two-frame path at 1920x1080 with a 2048^2 shadow map,
# GPU times from GL timer queries. Headless: EGL picks the NVIDIA driver's
# EGL device when Mesa's surfaceless platform is absent (or not 4.5).
#
#   bash scripts/gpu_bench.sh [BUILD_DIR]        (default: build-gpu-bench)
#
# Goals (issue 6): under 1 ms per frame; the indirect pass within 2x of the
# memory-bandwidth bound (the last lines print the bytes it must read and
# the GB/s it achieved: compare with the GPU's peak, e.g. H100 SXM 3350 GB/s).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build-gpu-bench}
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSUNLAPSE_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j"$(nproc)" --target bench_runtime_gl
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader
# __GLX_VENDOR... is not needed headless; make EGL prefer NVIDIA's vendor library if both exist.
if [[ -f /usr/share/glvnd/egl_vendor.d/10_nvidia.json ]]; then
  export __EGL_VENDOR_LIBRARY_FILENAMES=/usr/share/glvnd/egl_vendor.d/10_nvidia.json
fi
"$build/bin/bench_runtime_gl" --size=1920x1080 --components=16 --keyframes=96 --shadow-map=2048 \
  --benchmark_min_time=2 --benchmark_color=false
