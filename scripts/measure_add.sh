#!/usr/bin/env bash
# The error of a dynamic object (`sunlapse render --add`, issue 6) against a
# Cycles render that includes it; figures in docs/runtime.md, "Dynamic
# objects against Cycles". The runtime lights the object directly (Lambert +
# shadow map) and gives it the screen-space sky and indirect light behind it
# (the paper's way); Cycles lights it with everything, and the object also
# changes the hall's light around it (its shadow's bounces, its colour bleed).
#
#   scripts/measure_add.sh [WORKDIR]     (default scratch/quality/demo)
#
# WORKDIR is scripts/measure_quality.sh's: it needs that script's 13:00 pack
# (day_13.pack.exr) and its reference manifest (ref/manifest.json, frame 1 =
# 13:02, between keyframes). It renders, at 13:02:
#   add_ref.exr        blender_reference.py --add ADD, REF_SAMPLES samples, seed 0
#   add_ref_seed1.exr  the same with seed 1 (the reference's own noise)
#   add_mask.exr       the object's coverage (blender_reference.py --object-mask)
#   add_782.exr        sunlapse render --add ADD
# and prints (bench_quality: PSNR dB and Yee failing pixels, one exposure,
# that of the reference):
#   add@782            the whole frame
#   add_object@782     the object's pixels only (mask > 0.5)
#   noise_add*@782     seed 1 against seed 0, whole frame / object pixels
#   without_add@782    the same minute without the object (runtime vs Cycles),
#                      the error the object's own adds to
# ADD (default the Utah teapot, twice its size, on the floor 3.6 m in front of
# the camera), REF_SAMPLES (512), THREADS (2), SUNLAPSE and BENCH_QUALITY
# (default build-quality/bin) can be set. Rerunning reuses the references.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$root/scratch/quality/demo}
sunlapse=${SUNLAPSE:-$root/build-quality/bin/sunlapse}
bench=${BENCH_QUALITY:-$root/build-quality/bin/bench_quality}
threads=${THREADS:-2}
ref_samples=${REF_SAMPLES:-512}
add=${ADD:-$root/scenes/teapot.glb@0,0,-2,2}
cd "$work"
if [ ! -f day_13.pack.exr ] || [ ! -f ref/manifest.json ]; then
    echo "measure_add.sh: $work has no day_13.pack.exr or ref/manifest.json: run scripts/measure_quality.sh first" >&2
    exit 1
fi
reference() {  # OUT SEED [extra args]
    local out=$1 seed=$2
    shift 2
    [ -f "$out" ] ||
        blender -b --factory-startup -noaudio -P "$root/bake_scripts/blender_reference.py" -- \
            --manifest ref/manifest.json --frame 1 --samples "$ref_samples" --seed "$seed" \
            --add "$add" --threads "$threads" --out "$out" "$@" > "${out%.exr}.log" 2>&1
}
reference add_ref.exr 0 --object-mask add_mask.exr
reference add_ref_seed1.exr 1
s=$(python3 -c "import json; print(json.load(open('ref/manifest.json'))['frames'][1]['sky_scale'])")
"$sunlapse" render day_13.pack.exr --minute 782 --add "$add" -o add_782.exr > /dev/null
"$sunlapse" render day_13.pack.exr --minute 782 -o without_add_782.exr > /dev/null
"$bench" "add@782" add_782.exr add_ref.exr
"$bench" --mask=add_mask.exr "add_object@782" add_782.exr add_ref.exr
"$bench" "noise_add@782" add_ref_seed1.exr add_ref.exr
"$bench" --mask=add_mask.exr "noise_add_object@782" add_ref_seed1.exr add_ref.exr
"$bench" "without_add@782" without_add_782.exr "ref/gi/0001.exr+$s*ref/sky.exr"
