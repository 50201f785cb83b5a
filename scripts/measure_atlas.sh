#!/usr/bin/env bash
# The atlas (free camera) mode at the demo size; figures in docs/atlas.md.
#
# Bakes the demo hall as a 512 x 512 atlas at 8 texels per metre (SAMPLES
# samples, default 64; 4 bounces) for 9:00 to 15:00 every STEP minutes
# (default 30), imports it as the demo does, renders a camera the bake never
# used (south-east in the hall, looking north-west past the table) at 11:15
# (between the 11:00 and 11:30 frames), and compares it with Cycles from the
# same eye at 11:15 (REF_SAMPLES samples, twice with independent noise) over
# the hall's surfaces (bench_atlas_view: the runtime draws no sky past the
# windows).
#
#   scripts/measure_atlas.sh [WORKDIR]        (default scratch/atlas/demo)
# SUNLAPSE and BENCH override the binaries (default build-bake/bin). The
# Cycles references (cycles0.exr, cycles1.exr) are kept when WORKDIR has
# them: they depend only on the scene, the eye and the minute, not the bake.
#
# The step matters: the runtime blends the indirect light linearly between
# keyframes, and in the hall the sun's patches through the windows make it
# far from linear over an hour (docs/atlas.md: every 90 minutes the view was
# 6 % dark at 11:15 though each frame itself matched Cycles).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$root/scratch/atlas/demo}
sunlapse=${SUNLAPSE:-$root/build-bake/bin/sunlapse}
bench=${BENCH:-$root/build-bake/bin/bench_atlas_view}
threads=${THREADS:-2}
ref_samples=${REF_SAMPLES:-256}
samples=${SAMPLES:-64}
step=${STEP:-30}
size=${SIZE:-400x300}
eye=2.8,1.7,4.5
target=-1.5,1.0,-2.5
yfov=60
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
spec day 540 900 "$step"
spec ref 675 675 5

start=$(date +%s.%N)
"$sunlapse" bake day.json -o day --threads "$threads" 2>&1 | grep -v '^bake: [0-9]' | tail -3
echo "bake wall seconds: $(echo "$(date +%s.%N) - $start" | bc)"
grep 'sunlapse: atlas charts' day/logs/atlas-scene.log | tail -1
python3 - <<'PY'
import json
m = json.load(open("day/manifest.json"))
sunlit = [f["render_seconds"] for f in m["frames"] if max(f["sun_irradiance"]) > 0]
print("bake seconds per sunlit frame:", " ".join(f"{s:.1f}" for s in sunlit),
      f"(mean {sum(sunlit) / len(sunlit):.1f})")
PY
grep 'done sky' day/logs/*.log | tail -1

start=$(date +%s.%N)
"$sunlapse" import day -o day.pack.exr 2>&1 | grep -E '^wrote|keyframes:|closed loop: K' | tail -4
echo "import wall seconds: $(echo "$(date +%s.%N) - $start" | bc)"

"$sunlapse" plan ref.json -o ref > /dev/null
for seed in 0 1; do
    if [ -f "cycles$seed.exr" ]; then echo "cycles$seed.exr kept"; continue; fi
    blender -b --factory-startup -noaudio -P "$root/bake_scripts/blender_reference.py" -- \
        --manifest ref/manifest.json --frame 0 --out "cycles$seed.exr" --size "$size" \
        --eye="$eye" --target="$target" --yfov "$yfov" --samples "$ref_samples" --seed "$seed" \
        --threads "$threads" | grep 'done reference'
done
w=${size%x*}; h=${size#*x}
"$sunlapse" render day.pack.exr --minute 675 --eye "$eye" --target "$target" --yfov "$yfov" \
    --size "$size" -o runtime.exr | tail -1
"$sunlapse" render day.pack.exr --minute 675 --eye "$eye" --target "$target" --yfov "$yfov" \
    --size "$((4 * w))x$((4 * h))" -o runtime_x4.exr | tail -1
"$bench" "$root/scenes/hall.glb" "$eye" "$target" "$yfov" runtime.exr runtime_x4.exr cycles0.exr cycles1.exr
