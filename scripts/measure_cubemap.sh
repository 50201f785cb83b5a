#!/usr/bin/env bash
# The cubemap mode at the demo size (issue 7); figures in docs/cubemap.md.
#
# Bakes the demo hall as a cubemap (faces of FACE pixels, SAMPLES samples,
# SKY_SAMPLES for the sky, 4 bounces) over MINUTES, imports it as the demo
# does (adaptive keyframes, closed loop, denoised; IMPORT_ARGS), then for
# rotated views at minutes between
# the keyframes renders the runtime (`sunlapse render --yaw --pitch`) and
# Cycles (blender_reference.py, eye = the named camera's position, target =
# eye + d(yaw, pitch), the same vertical field of view) and compares them
# with bench_quality (PSNR and Yee's failing pixels, defined in
# tests/support/runtime_quality.h). Prints, and writes to WORKDIR/figures.txt:
#   bake_seconds_per_frame  manifest render_seconds (six faces, two half renders each)
#   import_seconds, pack_bytes, raw_bytes (frames x N x 6N x RGB float32 indirect)
#   view@HH:MM/yaw/pitch    psnr_db P failing_percent F ...
#   noise_ref@HH:MM/...     with two or more REF_SEEDS: Cycles seed 2 vs seed 1
#                           of the list at REF_SAMPLES each, the reference's own
#                           noise; the reference itself is the seeds' mean, whose
#                           noise is 6 dB below that line's (two seeds) in PSNR
#   budget_*@HH:MM/...      with BUDGET=1, the error budget: Cycles' reference
#                           with ONE term replaced by the runtime's (below)
#
#   scripts/measure_cubemap.sh [WORKDIR]     (default scratch/cubemap/best)
#
# The defaults are the configuration that meets issue 7's goal (docs/cubemap.md,
# "Figures at the demo size"); the environment changes them:
#   SUNLAPSE, BENCH_QUALITY  the binaries (default build-farm/bin)
#   FACE (256), SAMPLES (128), SKY_SAMPLES (512; empty: the spec's default,
#   docs/spec.md), THREADS (2), MINUTES ("FIRST LAST STEP", "630 690 30")
#   BAKE=DIR                 use this finished cubemap bake instead of baking one
#   IMPORT_ARGS              added to `sunlapse import` ("--denoise on")
#   VIEWS                    "MINUTE YAW PITCH;..." (default the two below)
#   VIEW_SIZE (160x120), VIEW_YFOV (60), SUPERSAMPLING (unset: render's default)
#   REF_SAMPLES (2048), REF_SEEDS ("2 3"), REFS=DIR (where references are kept,
#                            default WORKDIR: several configurations share them)
#   BUDGET=1, BUDGET_SAMPLES (256): Cycles' own direct, gi and sky at each view
#                            from a one-frame screen bake through a copy of the
#                            scene with a camera at the view; then
#     budget_direct      runtime direct vs Cycles direct (exposure of the full frame)
#     budget_swap_direct reference - Cycles direct + runtime direct, vs reference
#     budget_swap_sky    reference - s(t) Cycles sky + runtime sky, vs reference
#     budget_swap_light  Cycles direct + runtime indirect + sky, vs reference
#     budget_cycles      Cycles gi + s(t) sky at BUDGET_SAMPLES vs reference: what
#                        the budget bake's own noise alone costs in the swaps
set -euo pipefail
# All in one function: bash parses it whole before running, so editing this
# file while a measurement runs does not change that run.
main() {
root=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$root/scratch/cubemap/best}
sunlapse=${SUNLAPSE:-$root/build-farm/bin/sunlapse}
bench=${BENCH_QUALITY:-$root/build-farm/bin/bench_quality}
views_py=$root/scripts/cubemap_views.py
face=${FACE:-256}
samples=${SAMPLES:-128}
sky_samples=${SKY_SAMPLES-512}
ref_samples=${REF_SAMPLES:-2048}
read -r -a ref_seeds <<<"${REF_SEEDS:-2 3}"
threads=${THREADS:-2}
view_size=${VIEW_SIZE:-160x120}
view_yfov=${VIEW_YFOV:-60}
budget_samples=${BUDGET_SAMPLES:-256}
read -r first last step <<<"${MINUTES:-630 690 30}"
# 10:47 and 11:17, between the bake's frames: south-east and down across the
# +X/+Z face edge onto the sunlit floor and the window wall; the east wall
# head-on, at the middle of face +X, where the faces' texels are largest.
views=${VIEWS:-647 135 -20;677 90 -10}
read -r -a import_args <<<"${IMPORT_ARGS---denoise on}"
render_args=()
[ -n "${SUPERSAMPLING:-}" ] && render_args=(--supersampling "$SUPERSAMPLING")
mkdir -p "$work"
work=$(cd "$work" && pwd)
refs=${REFS:-$work}
mkdir -p "$refs"
refs=$(cd "$refs" && pwd)
bake=""
[ -n "${BAKE:-}" ] && bake=$(cd "$BAKE" && pwd)
cd "$work"

blender_py() {  # SCRIPT ARGS...: a script inside Blender, quietly
    blender -b --factory-startup -noaudio --python-exit-code 1 -P "$@" > /dev/null 2>&1
}

spec() {  # NAME MODE FIRST LAST STEP WIDTH HEIGHT SAMPLES [SCENE CAMERA]
    local sky=""
    [ -n "$sky_samples" ] && sky=", \"sky_samples\": $sky_samples"
    cat > "$1.json" <<JSON
{"scene": "${9:-$root/scenes/hall.glb}", "camera": "${10:-ViewCamera}",
 "location": {"latitude": 55.49, "longitude": 9.47, "utc_offset_hours": 2},
 "date": "2024-06-21",
 "minutes": {"first": $3, "last": $4, "step": $5},
 "image": {"width": $6, "height": $7},
 "render": {"renderer": "blender", "samples": $8, "bounces": 4$sky},
 "mode": "$2"}
JSON
}

if [ -n "$bake" ]; then
    day=$bake
    bake_wall=0
else
    day=$work/day
    spec day cubemap "$first" "$last" "$step" "$face" "$face" "$samples"
    start=$(date +%s.%N)
    "$sunlapse" bake day.json -o day --jobs 1 --threads "$threads" > bake.log 2>&1
    bake_wall=$(echo "$(date +%s.%N) - $start" | bc)
fi
start=$(date +%s.%N)
"$sunlapse" import "$day" -o day.pack.exr --report report "${import_args[@]}" > import.log 2>&1 ||
    "$sunlapse" import "$day" -o day.pack.exr "${import_args[@]}" > import.log 2>&1
import_seconds=$(echo "$(date +%s.%N) - $start" | bc)

{
    echo "configuration bake ${bake:-$face-pixel faces, $samples samples} import_args '${import_args[*]}'"
    python3 - "$day/manifest.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
seconds = [f["render_seconds"] for f in m["frames"] if f.get("render_seconds", 0) > 0]
print(f"frames {len(m['frames'])} strip {m['width']}x{m['height']} samples {m['samples']} "
      f"sky_samples {m.get('sky_samples', m['samples'])}")
print(f"bake_seconds_per_frame mean {sum(seconds) / len(seconds):.2f} min {min(seconds):.2f} max {max(seconds):.2f}")
print(f"raw_bytes {len(m['frames']) * m['width'] * m['height'] * 3 * 4}")
PY
    echo "bake_wall_seconds $bake_wall"
    echo "import_seconds $import_seconds"
    echo "pack_bytes $(stat -c %s day.pack.exr)"
    grep -E "keyframes|components|denois" import.log | tail -4 || true
} | tee figures.txt

# Rotated views at minutes off the bake's grid.
eye=$(python3 "$views_py" eye "$root/scenes/hall.glb" ViewCamera)
IFS=';' read -r -a view_list <<<"$views"
for view in "${view_list[@]}"; do
    read -r minute yaw pitch <<<"$view"
    hhmm=$(printf "%02d:%02d" $((minute / 60)) $((minute % 60)))
    name="view_${minute}_${yaw}_${pitch}"
    label="$hhmm/yaw$yaw/pitch$pitch"
    target=$(python3 "$views_py" target "$eye" "$yaw" "$pitch")

    # Cycles at REF_SAMPLES per seed, kept in REFS; the reference is their mean.
    (
        cd "$refs"
        spec "ref_$minute" screen "$minute" "$minute" 1 "${view_size%x*}" "${view_size#*x}" "$ref_samples"
        [ -f "ref_$minute/manifest.json" ] || "$sunlapse" plan "ref_$minute.json" -o "ref_$minute" > /dev/null
        for seed in "${ref_seeds[@]}"; do
            out="$name.ref${ref_samples}_seed$seed.exr"
            [ -f "$out" ] ||
                blender -b --factory-startup -noaudio -P "$root/bake_scripts/blender_reference.py" -- \
                    --manifest "ref_$minute/manifest.json" --frame 0 --out "$out" \
                    --eye="$eye" --target="$target" --yfov "$view_yfov" --size "$view_size" \
                    --samples "$ref_samples" --threads "$threads" --seed "$seed" > "$out.log" 2>&1
        done
    )
    mix=()
    for seed in "${ref_seeds[@]}"; do
        mix+=("$(echo "1 / ${#ref_seeds[@]}" | bc -l)" "$refs/$name.ref${ref_samples}_seed$seed.exr")
    done
    blender_py "$views_py" -- mix "$work/$name.ref.exr" "${mix[@]}"

    "$sunlapse" render day.pack.exr --minute "$minute" --yaw "$yaw" --pitch "$pitch" \
        --yfov "$view_yfov" --size "$view_size" "${render_args[@]}" -o "$name.exr" > "$name.log" 2>&1
    "$sunlapse" render day.pack.exr --minute "$minute" --yaw "$yaw" --pitch "$pitch" \
        --yfov "$view_yfov" --size "$view_size" "${render_args[@]}" -o "$name.png" > /dev/null 2>&1 || true
    line=$("$bench" "view@$label" "$name.exr" "$name.ref.exr")
    echo "$line" | tee -a figures.txt
    # Yee's failing pixels in red over the reference, as bench_quality judged
    # them (its exposure; the viewer's field of view 45 deg x width / 800).
    "$sunlapse" diff "$name.ref.exr" "$name.exr" --fov "$(echo "45 * ${view_size%x*} / 800" | bc -l)" \
        --exposure "${line##* }" -o "$name.failing.png" > /dev/null 2>&1 || true
    if [ "${#ref_seeds[@]}" -ge 2 ]; then
        "$bench" "noise_ref${ref_samples}@$label" "$refs/$name.ref${ref_samples}_seed${ref_seeds[1]}.exr" \
            "$refs/$name.ref${ref_samples}_seed${ref_seeds[0]}.exr" 1 "$name.ref.exr" | tee -a figures.txt
    fi

    if [ "${BUDGET:-0}" = 1 ]; then
        cycles="$refs/cycles_${minute}_${yaw}_${pitch}_s$budget_samples"
        if [ ! -f "$cycles/sky.exr" ]; then
            python3 "$views_py" camera "$root/scenes/hall.glb" "$cycles.glb" "$eye" "$yaw" "$pitch" \
                "$view_yfov" SunlapseRotatedView
            spec "$cycles" screen "$minute" "$minute" 1 "${view_size%x*}" "${view_size#*x}" \
                "$budget_samples" "$cycles.glb" SunlapseRotatedView
            "$sunlapse" bake "$cycles.json" -o "$cycles" --jobs 1 --threads "$threads" > "$cycles.log" 2>&1
        fi
        s=$(python3 -c "import json, sys; print(json.load(open(sys.argv[1]))['frames'][0]['sky_scale'])" \
            "$cycles/manifest.json")
        for only in direct sky indirect,sky; do
            "$sunlapse" render day.pack.exr --minute "$minute" --yaw "$yaw" --pitch "$pitch" \
                --yfov "$view_yfov" --size "$view_size" "${render_args[@]}" --only "$only" \
                -o "$name.only_$only.exr" > /dev/null 2>&1
        done
        ref="$name.ref.exr"
        {
            "$bench" "budget_direct@$label" "$name.only_direct.exr" "$cycles/direct/0000.exr" 1 "$ref"
            "$bench" "budget_swap_direct@$label" \
                "$name.only_direct.exr+$ref+-1*$cycles/direct/0000.exr" "$ref"
            "$bench" "budget_swap_sky@$label" "$name.only_sky.exr+$ref+-$s*$cycles/sky.exr" "$ref"
            "$bench" "budget_swap_light@$label" "$name.only_indirect,sky.exr+$cycles/direct/0000.exr" "$ref"
            "$bench" "budget_cycles${budget_samples}@$label" "$cycles/gi/0000.exr+$s*$cycles/sky.exr" "$ref"
        } | tee -a figures.txt
    fi
done
}
main "$@"; exit  # on the same line: bash reads no further, whatever the file is now
