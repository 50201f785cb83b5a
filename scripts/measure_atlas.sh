#!/usr/bin/env bash
# The atlas (free camera) mode at the demo size; figures in docs/atlas.md.
#
# Bakes the demo hall as a 512 x 512 atlas at 8 texels per metre (SAMPLES
# samples, default 64; 4 bounces) from FIRST to LAST every STEP minutes
# (default 9:00 to 15:00 every 30), imports it (denoised chart by chart, the
# basis stored as half floats: BASIS_STORAGE), renders a camera the bake
# never used (south-east in the hall, looking north-west past the table) at
# 11:15 (between the 11:00 and 11:30 frames) and compares it with Cycles from
# the same eye at 11:15 (REF_SAMPLES samples, default 2048, twice with
# independent noise) with bench_atlas_view: over the hall's surfaces and
# over the whole frame (the sky through the windows: the bake's
# sky_environment.exr, drawn x s(t)).
#
#   scripts/measure_atlas.sh [WORKDIR]        (default scratch/atlas/demo)
# SUNLAPSE and BENCH override the binaries (default build-bake/bin). The
# Cycles references (cycles0.exr, cycles1.exr) are kept when WORKDIR has
# them: they depend only on the scene, the eye and the minute, not the bake
# (REFS=DIR takes them from DIR instead). A bake folder from before
# sky_environment.exr gets it from blender_sky_environment.py (one second).
# X4=1 also renders the view 4x larger and filters it like Cycles.
#
# The step matters: the runtime blends the indirect light linearly between
# keyframes, and in the hall the sun's patches through the windows make it
# far from linear over an hour (docs/atlas.md: every 90 minutes the view was
# 6 % dark at 11:15 though each frame itself matched Cycles).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(realpath -m "${1:-$root/scratch/atlas/demo}")
# Absolute, so that relative overrides still name the tools once the script
# works inside WORKDIR.
sunlapse=$(realpath -m "${SUNLAPSE:-$root/build-bake/bin/sunlapse}")
bench=$(realpath -m "${BENCH:-$root/build-bake/bin/bench_atlas_view}")
threads=${THREADS:-2}
ref_samples=${REF_SAMPLES:-2048}
samples=${SAMPLES:-64}
first=${FIRST:-540}
last=${LAST:-900}
step=${STEP:-30}
size=${SIZE:-400x300}
# The closed loop judges the atlas texel by texel; a view magnifies a texel
# to a degree and more, where the quantised basis's steps showed (the demo
# view: 36.7 % failing pixels against 25.6 % with half floats, undenoised).
basis_storage=${BASIS_STORAGE:-half}
eye=2.8,1.7,4.5
target=-1.5,1.0,-2.5
yfov=60
refs=$(realpath -m "${REFS:-$work}")
mkdir -p "$work"
cd "$work"

spec() {  # NAME FIRST LAST STEP
    cat > "$1.json" <<JSON
{"scene": "$root/scenes/hall.glb", "camera": "ViewCamera",
 "location": {"latitude": 55.49, "longitude": 9.47, "utc_offset_hours": 2},
 "date": "2024-06-21",
 "minutes": {"first": $2, "last": $3, "step": $4},
 "image": {"width": 512, "height": 512},
 "render": {"renderer": "blender", "samples": $samples, "bounces": 4},
 "mode": "atlas", "atlas": {"texels_per_meter": 8}}
JSON
}
spec day "$first" "$last" "$step"
spec ref 675 675 5

start=$(date +%s.%N)
"$sunlapse" bake day.json -o day --threads "$threads" 2>&1 | grep -v '^bake: [0-9]' | tail -3
echo "bake wall seconds: $(echo "$(date +%s.%N) - $start" | bc)"
grep -h 'sunlapse: atlas charts' day/logs/*.log | tail -1
if [ ! -f day/sky_environment.exr ]; then
    blender -b --factory-startup -noaudio -P "$root/bake_scripts/blender_sky_environment.py" -- \
        --manifest day/manifest.json --out day --threads "$threads" | grep 'done sky environment'
fi
python3 - <<'PY'
import json
m = json.load(open("day/manifest.json"))
sunlit = [f["render_seconds"] for f in m["frames"] if max(f["sun_irradiance"]) > 0]
print("bake seconds per sunlit frame:", " ".join(f"{s:.1f}" for s in sunlit),
      f"(mean {sum(sunlit) / len(sunlit):.1f})")
PY
grep -h 'done sky' day/logs/*.log | tail -2

start=$(date +%s.%N)
"$sunlapse" import day -o day.pack.exr --basis-storage "$basis_storage" 2>&1 |
    grep -E '^wrote|keyframes:|closed loop: K|import: denoise: every' | tail -5
echo "import wall seconds: $(echo "$(date +%s.%N) - $start" | bc)"

"$sunlapse" plan ref.json -o ref > /dev/null
for seed in 0 1; do
    if [ -f "$refs/cycles$seed.exr" ]; then echo "$refs/cycles$seed.exr kept"; continue; fi
    blender -b --factory-startup -noaudio -P "$root/bake_scripts/blender_reference.py" -- \
        --manifest ref/manifest.json --frame 0 --out "$refs/cycles$seed.exr" --size "$size" \
        --eye="$eye" --target="$target" --yfov "$yfov" --samples "$ref_samples" --seed "$seed" \
        --threads "$threads" | grep 'done reference'
done
w=${size%x*}; h=${size#*x}
"$sunlapse" render day.pack.exr --minute 675 --eye "$eye" --target "$target" --yfov "$yfov" \
    --size "$size" -o runtime.exr | tail -1
x4=-
if [ "${X4:-0}" = 1 ]; then
    "$sunlapse" render day.pack.exr --minute 675 --eye "$eye" --target "$target" --yfov "$yfov" \
        --size "$((4 * w))x$((4 * h))" -o runtime_x4.exr | tail -1
    x4=runtime_x4.exr
fi
"$bench" "$root/scenes/hall.glb" "$eye" "$target" "$yfov" runtime.exr "$x4" \
    "$refs/cycles0.exr" "$refs/cycles1.exr"
