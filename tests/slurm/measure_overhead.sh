#!/usr/bin/env bash
# Measures what going through Slurm costs per frame, against the local
# runner, on this machine (docs/farm.md quotes its output). Usage:
#   tests/slurm/measure_overhead.sh [FRAMES] [BUILD_DIR]
# Bakes the demo hall (64x48, 16 samples, FRAMES frames with the sun up, and
# the sky) three ways, each one process at a time on one thread:
#   local  sunlapse bake --jobs 1: one Blender for every frame
#   jobs   the --emit-jobs commands run one after another: one Blender per frame
#   slurm  sunlapse bake --farm slurm --max-parallel 1 on a private Slurm
# slurm - jobs is Slurm's own overhead per task; jobs - local is what one
# renderer start per frame costs.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
frames=${1:-6}
build=${2:-$root/build}
sunlapse=$build/bin/sunlapse
[[ -x $sunlapse ]] || { echo "measure_overhead: no $sunlapse (build first)" >&2; exit 2; }

work=$(mktemp -d /tmp/sunlapse-farm-overhead-XXXXXX)
chmod 0755 "$work"  # munged wants every folder above its socket searchable
slurm=$work/slurm
trap 'bash "$root/tests/slurm/stop_slurm.sh" "$slurm"; rm -rf "$work"' EXIT
bash "$root/tests/slurm/start_slurm.sh" "$slurm" >/dev/null
export SLURM_CONF=$slurm/slurm.conf

step=$(( (1080 - 360) / (frames > 1 ? frames - 1 : 1) ))
last=$(( 360 + step * (frames - 1) ))
cat >"$work/spec.json" <<SPEC
{"scene": "$root/scenes/hall.glb", "camera": "ViewCamera",
 "location": {"latitude": 55.49, "longitude": 9.47, "utc_offset_hours": 2},
 "date": "2026-06-21", "minutes": {"first": 360, "last": $last, "step": $step},
 "image": {"width": 64, "height": 48},
 "render": {"renderer": "blender", "samples": 16, "bounces": 3}, "mode": "screen"}
SPEC

seconds() {  # command...: runs it quietly, prints its wall-clock seconds
  local start=$EPOCHREALTIME
  "$@" >"$work/last.log" 2>&1 || { echo "measure_overhead: failed: $*" >&2; tail -n 5 "$work/last.log" >&2; exit 1; }
  python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.2f}')" "$start" "$EPOCHREALTIME"
}

local_s=$(seconds "$sunlapse" bake "$work/spec.json" -o "$work/local" --jobs 1 --threads 1)
"$sunlapse" bake "$work/spec.json" -o "$work/jobs" --threads 1 --emit-jobs "$work/jobs.txt" 2>/dev/null
jobs_s=$(seconds bash -e "$work/jobs.txt")
"$sunlapse" bake "$work/spec.json" -o "$work/jobs" >/dev/null 2>&1  # verify: must be complete
slurm_s=$(seconds "$sunlapse" bake "$work/spec.json" -o "$work/slurm-bake" --farm slurm --max-parallel 1 --threads 1)
"$sunlapse" bake "$work/spec.json" -o "$work/slurm-bake" --farm slurm --status >/dev/null

python3 - "$frames" "$local_s" "$jobs_s" "$slurm_s" "$(nproc)" <<'PY'
import sys
frames, local, jobs, slurm, cores = int(sys.argv[1]), *map(float, sys.argv[2:5]), sys.argv[5]
tasks = frames + 1
print(f"frames {frames} (+ sky = {tasks} renderer runs), {cores} cores")
print(f"local runner (one Blender):       {local:6.1f} s")
print(f"emitted jobs (one Blender each):  {jobs:6.1f} s")
print(f"Slurm array, --max-parallel 1:    {slurm:6.1f} s")
print(f"Slurm overhead per task:          {(slurm - jobs) / tasks:6.2f} s  (slurm - jobs) / tasks")
print(f"renderer start per frame:         {(jobs - local) / tasks:6.2f} s  (jobs - local) / tasks")
print(f"farm vs local runner, per frame:  {(slurm - local) / tasks:6.2f} s  (slurm - local) / tasks")
PY
