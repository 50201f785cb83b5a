#!/usr/bin/env bash
# The runtime against Cycles at the demo size (issue 6, "Quality"); figures in
# docs/runtime.md, "Quality against Cycles".
#
# For each of 9:00, 13:00 and 17:00 it bakes the demo hall as
# scenes/hall.day.json does (200x150, 32 samples, 4 bounces, every 5 minutes)
# for the two hours around it, imports that as the demo does (adaptive
# keyframes, closed loop, denoised reference), and compares:
#   direct@M      runtime --only direct at M, the pack's first keyframe,
#                 vs the bake's direct image there (32 samples)
#   direct@T      runtime --only direct at T = 2 minutes past the hour (never
#                 a keyframe: off the 5-minute grid) vs Cycles at T
#   composite@T   runtime at T vs Cycles gi(T) + s(T) sky (= sun + sky at s(T),
#                 light being linear)
#   noise_bake32@H  the bake's own noise: its frame at the hour (32 samples)
#                 rendered again with seed 1, composites compared
#   only_X@T      the error budget of composite@T: the Cycles reference with
#                 ONE term (direct, sky, indirect) replaced by the runtime's
#   sky512@T      composite@T with the 512-sample sky (seed 1) instead of the
#                 bake's 32-sample one: what a better sky image alone gives
#   ideal512@T    the runtime's direct light + seed 1's 512-sample indirect
#                 light and sky: a 512-sample bake that PCA keeps exactly
#   noise_*@T     the Cycles reference at T with seed 1 vs seed 0: the
#                 reference's own noise; a noise-free image would score 3 dB
#                 above it
# The reference at T is rendered with REF_SAMPLES (default 512) samples, so its
# noise is far below the bake's. The runtime renders as `sunlapse render`
# does by default: the direct light supersampled and resolved with Cycles'
# pixel filter (--supersampling 6); "_ss1": with one sample per pixel (no
# anti-aliasing), for comparison. PSNR (dB) and Yee failing pixels (%),
# defined in tests/support/runtime_quality.h.
#
#   scripts/measure_quality.sh [WORKDIR]     (default scratch/quality/demo)
# SUNLAPSE and BENCH_QUALITY override the binaries (default build-quality/bin).
# HOURS (default "9 13 17") picks the hours; BAKE_SAMPLES (default 32, the
# demo's) the bake's samples: other values bake into day_H_sN, to measure
# what a less noisy bake would give. REUSE_BAKES=1 uses bake folders that
# exist as they are (`sunlapse bake` would otherwise redo frames that a newer
# bake format considers incomplete).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$root/scratch/quality/demo}
sunlapse=${SUNLAPSE:-$root/build-quality/bin/sunlapse}
bench=${BENCH_QUALITY:-$root/build-quality/bin/bench_quality}
threads=${THREADS:-2}
ref_samples=${REF_SAMPLES:-512}
hours=${HOURS:-9 13 17}
bake_samples=${BAKE_SAMPLES:-32}
mkdir -p "$work"
cd "$work"

spec() {  # NAME FIRST LAST STEP SAMPLES
    cat > "$1.json" <<JSON
{"scene": "$root/scenes/hall.glb", "camera": "ViewCamera",
 "location": {"latitude": 55.49, "longitude": 9.47, "utc_offset_hours": 2},
 "date": "2024-06-21",
 "minutes": {"first": $2, "last": $3, "step": $4},
 "image": {"width": 200, "height": 150},
 "render": {"renderer": "blender", "samples": $5, "bounces": 4},
 "mode": "screen"}
JSON
}
sky_scale() {  # MANIFEST INDEX
    python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['frames'][int(sys.argv[2])]['sky_scale'])" "$1" "$2"
}

# References at 9:02, 13:02, 17:02 (seed 0 by the bake, seed 1 by hand).
spec ref 542 1022 240 "$ref_samples"
bake() {  # SPEC OUT
    [ "${REUSE_BAKES:-0}" = 1 ] && [ -f "$2/manifest.json" ] && return 0
    "$sunlapse" bake "$1" -o "$2" --threads "$threads" >> "$2.log" 2>&1
}
bake ref.json ref
mkdir -p ref_seed1
[ -f ref_seed1/sky.exr ] ||
    blender -b --factory-startup -noaudio -P "$root/bake_scripts/blender_render.py" -- \
        --manifest ref/manifest.json --out ref_seed1 --frames 0,1,2 --sky --seed 1 \
        --threads "$threads" > ref_seed1.log 2>&1

for hour in $hours; do
    i=$(((hour - 9) / 4))   # the reference frame: 9:02, 13:02, 17:02
    t=$((hour * 60 + 2))
    name=day_$hour
    [ "$bake_samples" = 32 ] || name=${name}_s$bake_samples
    first=$((hour * 60 - 60))
    spec "$name" "$first" $((hour * 60 + 60)) 5 "$bake_samples"
    bake "$name.json" "$name"
    [ -f "$name.pack.exr" ] || "$sunlapse" import "$name" -o "$name.pack.exr" >> "$name.log" 2>&1
    "$sunlapse" info "$name.pack.exr" | grep -i -E "keyframe|component" | tr '\n' ' '; echo
    for m in "$first" "$t"; do
        "$sunlapse" render "$name.pack.exr" --minute "$m" --only direct -o "${name}_direct_$m.exr" > /dev/null
        "$sunlapse" render "$name.pack.exr" --minute "$m" --only direct --supersampling 1 -o "${name}_direct_${m}_ss1.exr" > /dev/null
    done
    "$sunlapse" render "$name.pack.exr" --minute "$t" -o "${name}_composite_$t.exr" > /dev/null
    "$sunlapse" render "$name.pack.exr" --minute "$t" --supersampling 1 -o "${name}_composite_${t}_ss1.exr" > /dev/null
    "$sunlapse" render "$name.pack.exr" --minute "$t" --only indirect -o "${name}_indirect_$t.exr" > /dev/null
    "$sunlapse" render "$name.pack.exr" --minute "$t" --only sky -o "${name}_sky_$t.exr" > /dev/null
    s=$(sky_scale ref/manifest.json $i)
    ks=$(sky_scale "$name/manifest.json" 0)
    n=$(printf %04d $i)
    full="ref/gi/$n.exr+$s*ref/sky.exr"
    full1="ref_seed1/gi/$n.exr+$s*ref_seed1/sky.exr"
    key_full="$name/gi/0000.exr+$ks*$name/sky.exr"   # direct is shown with the full frame's exposure
    "$bench" "direct@$first" "${name}_direct_$first.exr" "$name/direct/0000.exr" 1 "$key_full"
    "$bench" "direct_ss1@$first" "${name}_direct_${first}_ss1.exr" "$name/direct/0000.exr" 1 "$key_full"
    "$bench" "direct@$t" "${name}_direct_$t.exr" "ref/direct/$n.exr" 1 "$full"
    "$bench" "direct_ss1@$t" "${name}_direct_${t}_ss1.exr" "ref/direct/$n.exr" 1 "$full"
    "$bench" "noise_direct@$t" "ref_seed1/direct/$n.exr" "ref/direct/$n.exr" 1 "$full"
    "$bench" "composite@$t" "${name}_composite_$t.exr" "$full"
    "$bench" "composite_ss1@$t" "${name}_composite_${t}_ss1.exr" "$full"
    "$bench" "noise_composite@$t" "$full1" "$full"
    "$bench" "only_direct@$t" "${name}_direct_$t.exr+-1*ref/direct/$n.exr+$full" "$full"
    "$bench" "only_sky@$t" "${name}_sky_$t.exr+ref/gi/$n.exr" "$full"
    "$bench" "only_indirect@$t" "${name}_indirect_$t.exr+ref/direct/$n.exr+$s*ref/sky.exr" "$full"
    "$bench" "sky512@$t" "${name}_direct_$t.exr+${name}_indirect_$t.exr+$s*ref_seed1/sky.exr" "$full"
    "$bench" "ideal512@$t" \
        "${name}_direct_$t.exr+ref_seed1/gi/$n.exr+-1*ref_seed1/direct/$n.exr+$s*ref_seed1/sky.exr" "$full"
    # The bake's noise: its frame at the hour (index 12) and sky with seed 1.
    mkdir -p "${name}_seed1"
    [ -f "${name}_seed1/sky.exr" ] ||
        blender -b --factory-startup -noaudio -P "$root/bake_scripts/blender_render.py" -- \
            --manifest "$name/manifest.json" --out "${name}_seed1" --frames 12 --sky --seed 1 \
            --threads "$threads" > "${name}_seed1.log" 2>&1
    hs=$(sky_scale "$name/manifest.json" 12)
    "$bench" "noise_bake${bake_samples}@$((hour * 60))" "${name}_seed1/gi/0012.exr+$hs*${name}_seed1/sky.exr" \
        "$name/gi/0012.exr+$hs*$name/sky.exr"
done
