#!/usr/bin/env bash
# The cubemap mode at the demo size (issue 7); figures in docs/cubemap.md.
#
# Bakes the demo hall as a cubemap (faces of FACE = 128 pixels, 32 samples,
# 4 bounces) from 10:00 to 14:00 every 30 minutes, imports it as the demo
# does (adaptive keyframes, closed loop), then for rotated views at minutes
# between the keyframes renders the runtime (`sunlapse render --yaw --pitch`)
# and Cycles (blender_reference.py, eye = the named camera's position, target
# = eye + d(yaw, pitch), the same vertical field of view) and compares them
# with bench_quality (PSNR and Yee's failing pixels, defined in
# tests/support/runtime_quality.h). Prints, and writes to WORKDIR/figures.txt:
#   bake_seconds_per_frame  manifest render_seconds (six faces, two half renders each)
#   import_seconds, pack_bytes, raw_bytes (frames x N x 6N x RGB float32 indirect)
#   view@HH:MM/yaw/pitch    psnr_db P failing_percent F ...
#   noise_ref@HH:MM/...     with REF_NOISE=1: Cycles with seed 1 vs seed 0 at
#                           REF_SAMPLES, the reference's own noise
#
#   scripts/measure_cubemap.sh [WORKDIR]     (default scratch/cubemap/demo)
# SUNLAPSE and BENCH_QUALITY override the binaries (default build-farm/bin);
# FACE, SAMPLES, REF_SAMPLES (default 256), THREADS (default 2), MINUTES
# ("FIRST LAST STEP", default "600 840 30") and VIEWS ("MINUTE YAW PITCH;..."
# default the four below) the settings.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$root/scratch/cubemap/demo}
sunlapse=${SUNLAPSE:-$root/build-farm/bin/sunlapse}
bench=${BENCH_QUALITY:-$root/build-farm/bin/bench_quality}
face=${FACE:-128}
samples=${SAMPLES:-32}
ref_samples=${REF_SAMPLES:-256}
threads=${THREADS:-2}
view_size=${VIEW_SIZE:-160x120}
view_yfov=${VIEW_YFOV:-60}
read -r first last step <<<"${MINUTES:-600 840 30}"
views=${VIEWS:-647 135 -20;647 200 -35;767 250 10;767 90 -10}
mkdir -p "$work"
cd "$work"

spec() {  # NAME MODE FIRST LAST STEP WIDTH HEIGHT SAMPLES
    cat > "$1.json" <<JSON
{"scene": "$root/scenes/hall.glb", "camera": "ViewCamera",
 "location": {"latitude": 55.49, "longitude": 9.47, "utc_offset_hours": 2},
 "date": "2024-06-21",
 "minutes": {"first": $3, "last": $4, "step": $5},
 "image": {"width": $6, "height": $7},
 "render": {"renderer": "blender", "samples": $8, "bounces": 4},
 "mode": "$2"}
JSON
}

spec day cubemap "$first" "$last" "$step" "$face" "$face" "$samples"
start=$(date +%s.%N)
"$sunlapse" bake day.json -o day --jobs 1 --threads "$threads" > bake.log 2>&1
bake_wall=$(echo "$(date +%s.%N) - $start" | bc)
start=$(date +%s.%N)
"$sunlapse" import day -o day.pack.exr --report report > import.log 2>&1 ||
    "$sunlapse" import day -o day.pack.exr > import.log 2>&1
import_seconds=$(echo "$(date +%s.%N) - $start" | bc)

{
    python3 - day/manifest.json <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
seconds = [f["render_seconds"] for f in m["frames"] if f.get("render_seconds", 0) > 0]
print(f"frames {len(m['frames'])} strip {m['width']}x{m['height']}")
print(f"bake_seconds_per_frame mean {sum(seconds) / len(seconds):.2f} min {min(seconds):.2f} max {max(seconds):.2f}")
print(f"raw_bytes {len(m['frames']) * m['width'] * m['height'] * 3 * 4}")
PY
    echo "bake_wall_seconds $bake_wall"
    echo "import_seconds $import_seconds"
    echo "pack_bytes $(stat -c %s day.pack.exr)"
    grep -E "keyframes|components" import.log | tail -3 || true
} | tee figures.txt

# Rotated views at minutes off the 30-minute grid (never a bake frame).
eye=$(python3 - "$root/scenes/hall.glb" <<'PY'
import json, struct, sys
data = open(sys.argv[1], "rb").read()
gltf = json.loads(data[20:20 + struct.unpack("<I", data[12:16])[0]])
node = next(n for n in gltf["nodes"] if n.get("name") == "ViewCamera")
print(",".join(f"{v:.6f}" for v in node["translation"]))
PY
)
IFS=';' read -r -a view_list <<<"$views"
for view in "${view_list[@]}"; do
    read -r minute yaw pitch <<<"$view"
    hhmm=$(printf "%02d:%02d" $((minute / 60)) $((minute % 60)))
    name="view_${minute}_${yaw}_${pitch}"
    spec "ref_$minute" screen "$minute" "$minute" 1 "${view_size%x*}" "${view_size#*x}" "$ref_samples"
    [ -f "ref_$minute/manifest.json" ] || "$sunlapse" plan "ref_$minute.json" -o "ref_$minute" > /dev/null
    target=$(python3 -c "
import math, sys
e = [float(v) for v in sys.argv[1].split(',')]
y, p = math.radians(float(sys.argv[2])), math.radians(float(sys.argv[3]))
d = (math.sin(y) * math.cos(p), math.sin(p), -math.cos(y) * math.cos(p))
print(','.join(f'{a + b:.6f}' for a, b in zip(e, d)))" "$eye" "$yaw" "$pitch")
    [ -f "$name.ref.exr" ] ||
        blender -b --factory-startup -noaudio -P "$root/bake_scripts/blender_reference.py" -- \
            --manifest "ref_$minute/manifest.json" --frame 0 --out "$name.ref.exr" \
            --eye="$eye" --target="$target" --yfov "$view_yfov" --size "$view_size" \
            --samples "$ref_samples" --threads "$threads" > "$name.ref.log" 2>&1
    "$sunlapse" render day.pack.exr --minute "$minute" --yaw "$yaw" --pitch "$pitch" \
        --yfov "$view_yfov" --size "$view_size" -o "$name.exr" > "$name.log" 2>&1
    "$sunlapse" render day.pack.exr --minute "$minute" --yaw "$yaw" --pitch "$pitch" \
        --yfov "$view_yfov" --size "$view_size" -o "$name.png" > /dev/null 2>&1 || true
    "$bench" "view@$hhmm/yaw$yaw/pitch$pitch" "$name.exr" "$name.ref.exr" | tee -a figures.txt
    if [ "${REF_NOISE:-0}" = 1 ]; then
        [ -f "$name.ref_seed1.exr" ] ||
            blender -b --factory-startup -noaudio -P "$root/bake_scripts/blender_reference.py" -- \
                --manifest "ref_$minute/manifest.json" --frame 0 --out "$name.ref_seed1.exr" \
                --eye="$eye" --target="$target" --yfov "$view_yfov" --size "$view_size" \
                --samples "$ref_samples" --threads "$threads" --seed 1 > "$name.ref_seed1.log" 2>&1
        "$bench" "noise_ref@$hhmm/yaw$yaw/pitch$pitch" "$name.ref_seed1.exr" "$name.ref.exr" |
            tee -a figures.txt
    fi
done
