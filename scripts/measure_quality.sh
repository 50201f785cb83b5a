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
# The headline figures are against a CLEAN reference: one Cycles render of
# sun + sky at s(T) (bake_scripts/blender_reference.py) with HQ_SAMPLES
# (default 2048; HQ_SAMPLES_H for hour H, e.g. HQ_SAMPLES_13=4096) samples,
# seed 0, at each of 9:02, 13:02, 17:02; its own noise is measured against a
# second render with seed 1 and HQ_NOISE_SAMPLES (default 2048) samples at
# the hours HQ_NOISE_HOURS (default 13: 13:02, the noisiest; "9 13 17" for
# all three; empty: none). Labels *@T:hq are against it.
# Bakes made before 2026-12-13 rendered their sky with seed 0, the clean
# references' seed, and share part of its noise pattern: against them the
# composite scores better than it is (docs/runtime.md "The sky's seed");
# bakes made since give the sky its own seed (blender_render.py sky_seed()).
# The error budget (only_*, sky512, ideal512) needs the reference split into
# direct, gi and sky, so it stays against the bake-made reference ("ref",
# REF_SAMPLES, default 512; seed 1 in ref_seed1).
# The runtime renders as `sunlapse render` does by default: the direct light
# supersampled (3 x 3 samples in 4 jittered passes) and resolved with
# Cycles' pixel filter;
# "_ss1": with one sample per pixel (no anti-aliasing), for comparison. PSNR
# (dB) and Yee failing pixels (%), defined in tests/support/runtime_quality.h.
#
#   scripts/measure_quality.sh [WORKDIR]     (default scratch/quality/demo)
# SUNLAPSE and BENCH_QUALITY override the binaries (default build-quality/bin).
# HOURS (default "9 13 17") picks the hours; BAKE_SAMPLES (default 32, the
# demo's) the bake's samples and SKY_SAMPLES its sky image's (spec key
# render.sky_samples; default: not in the spec, the key's default): other
# values bake into day_H_sN[_skyM], to measure what a less noisy bake gives.
# DENOISE (auto|on|off; default: the importer's default) is passed to
# `sunlapse import --denoise`; packs imported with it are named
# day_H..._dnMODE.pack.exr. REUSE_BAKES=1 uses bake folders that exist as
# they are (`sunlapse bake` would otherwise redo frames that a newer bake
# format considers incomplete). DAY_BAKE=DIR cuts each hour's two hours out
# of a bake of the whole day (e.g. the demo's, which has noise images) into
# day_H_cut instead of baking them. BAKE_NOISE=0 skips the seed-1 render of each
# bake's frame at the hour (noise_bake*).
# FEATURES=1 makes sure each hour's bake has screen features (manifest
# "features": a bake from before them gets them from `blender_render.py
# --features-only`, ~2 s, frames untouched) and names its packs ..._feat: the
# importer's denoiser is then guided by them (docs/import.md "Denoising").
# Bakes made now have them anyway; FEATURES=0 (default) leaves a bake as it is.
# BASIS_STORAGE (quantized|half; default: the importer's) is passed to
# `sunlapse import --basis-storage`; packs imported with it get _BASIS_STORAGE.
# BASIS_SPARSITY (tiles|none; default: the importer's, tiles since 2026-12-12
# 22:00, and packs named as before, so an older pack of that name is reused:
# delete it to measure the importer's default of now, which changed again on
# 2026-12-13 to judge frames, tile 8)
# is passed to `sunlapse import --basis-sparsity`, SPARSITY_JUDGE
# (frames|float-pack) to --sparsity-judge and BASIS_TILE (pixels) to
# --basis-tile, SPARSITY_TRIM to --sparsity-trim, SPARSITY_MARGIN to
# --sparsity-margin, SPARSITY_START to --sparsity-start; packs imported with
# them get _spBASIS_SPARSITY[_jSPARSITY_JUDGE][_tBASIS_TILE][_trimSPARSITY_TRIM]
# [_mSPARSITY_MARGIN][_sSPARSITY_START]. SKY_STORAGE, BOOST_FAILING and
# BOOST_AFTER go to --sky-storage, --boost-failing and --boost-after (any
# sparsity), the names then ending [_skySKY_STORAGE][_boostN][_afterM].
#
# The best configuration measured (docs/runtime.md "Guided denoising"), one
# command (bakes what is missing; with the bakes in scratch/quality, ~1 minute):
#   HOURS="9 13 17" HQ_SAMPLES_13=4096 BAKE_SAMPLES=128 SKY_SAMPLES=512 DENOISE=on FEATURES=1 \
#       BASIS_STORAGE=half REUSE_BAKES=1 BAKE_NOISE=0 HQ_NOISE_HOURS= scripts/measure_quality.sh
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$root/scratch/quality/demo}
sunlapse=${SUNLAPSE:-$root/build-quality/bin/sunlapse}
bench=${BENCH_QUALITY:-$root/build-quality/bin/bench_quality}
threads=${THREADS:-2}
ref_samples=${REF_SAMPLES:-512}
hq_samples=${HQ_SAMPLES:-2048}
hq_noise_samples=${HQ_NOISE_SAMPLES:-2048}
hq_noise_hours=${HQ_NOISE_HOURS-13}
hours=${HOURS:-9 13 17}
bake_samples=${BAKE_SAMPLES:-32}
sky_samples=${SKY_SAMPLES:-}
denoise=${DENOISE:-}
mkdir -p "$work"
cd "$work"

# "VARIABLE suffix --option" ...: each VARIABLE that is set adds _suffixVALUE
# to the pack's name (in the order given) and `--option VALUE` to the import.
add_knobs() {
    local knob variable suffix option
    for knob in "$@"; do
        read -r variable suffix option <<< "$knob"
        [ -n "${!variable:-}" ] || continue
        name=${name}_$suffix${!variable}
        import_args+=("$option" "${!variable}")
    done
}

spec() {  # NAME FIRST LAST STEP SAMPLES [SKY_SAMPLES]
    local sky=""
    [ -z "${6:-}" ] || sky=", \"sky_samples\": $6"
    cat > "$1.json" <<JSON
{"scene": "$root/scenes/hall.glb", "camera": "ViewCamera",
 "location": {"latitude": 55.49, "longitude": 9.47, "utc_offset_hours": 2},
 "date": "2024-06-21",
 "minutes": {"first": $2, "last": $3, "step": $4},
 "image": {"width": 200, "height": 150},
 "render": {"renderer": "blender", "samples": $5, "bounces": 4$sky},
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
    nice -n 5 "$sunlapse" bake "$1" -o "$2" --threads "$threads" >> "$2.log" 2>&1
}
bake ref.json ref
mkdir -p ref_seed1
[ -f ref_seed1/sky.exr ] ||
    blender -b --factory-startup -noaudio -P "$root/bake_scripts/blender_render.py" -- \
        --manifest ref/manifest.json --out ref_seed1 --frames 0,1,2 --sky --seed 1 \
        --threads "$threads" > ref_seed1.log 2>&1

slice_day() {  # DAY_BAKE OUT FIRST LAST
    python3 - "$@" <<'PY'
import json, os, shutil, sys
day, out, first, last = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
m = json.load(open(os.path.join(day, "manifest.json")))
frames = [f for f in m["frames"] if first <= f["minute"] <= last]
tmp = out + ".partial"
shutil.rmtree(tmp, ignore_errors=True)
for sub in ("direct", "gi", "noise"):
    os.makedirs(os.path.join(tmp, sub))
for i, f in enumerate(frames):
    f["index"] = i
    for kind in ("direct", "gi", "noise"):
        if f.get(kind):
            name = f"{kind}/{i:04d}.exr"
            shutil.copyfile(os.path.join(day, f[kind]), os.path.join(tmp, name))
            f[kind] = name
shutil.copyfile(os.path.join(day, m["sky"]), os.path.join(tmp, "sky.exr"))
m["sky"], m["frames"] = "sky.exr", frames
with open(os.path.join(tmp, "manifest.json"), "w") as f:
    json.dump(m, f, indent=2)
os.rename(tmp, out)
PY
}

# The clean references: one render of sun + sky at s(T) each (frames 0, 1, 2
# of ref/manifest.json are 9:02, 13:02, 17:02).
mkdir -p hq
hq_render() {  # FRAME SEED SAMPLES
    local out=hq/ref$3_f$1_s$2.exr
    [ -f "$out" ] ||
        nice -n 5 blender -b --factory-startup -noaudio -P "$root/bake_scripts/blender_reference.py" -- \
            --manifest ref/manifest.json --frame "$1" --out "$out" --samples "$3" --seed "$2" \
            --threads "$threads" > "${out%.exr}.log" 2>&1
}
hq_of() {  # HOUR -> the samples of that hour's clean reference
    local v=HQ_SAMPLES_$1
    echo "${!v:-$hq_samples}"
}
for hour in $hours; do
    hq_render $(((hour - 9) / 4)) 0 "$(hq_of "$hour")"
done
for hour in $hq_noise_hours; do
    i=$(((hour - 9) / 4))
    hq_render "$i" 1 "$hq_noise_samples"
    "$bench" "hq_noise@$((hour * 60 + 2)):hq" "hq/ref${hq_noise_samples}_f${i}_s1.exr" \
        "hq/ref$(hq_of "$hour")_f${i}_s0.exr"
done

for hour in $hours; do
    i=$(((hour - 9) / 4))   # the reference frame: 9:02, 13:02, 17:02
    t=$((hour * 60 + 2))
    bake_name=day_$hour
    [ "$bake_samples" = 32 ] || bake_name=${bake_name}_s$bake_samples
    [ -z "$sky_samples" ] || bake_name=${bake_name}_sky$sky_samples
    first=$((hour * 60 - 60))
    if [ -n "${DAY_BAKE:-}" ]; then
        # The two hours cut from a bake of the whole day (the demo's: 32
        # samples, every 5 minutes, with noise images), copied, frames renumbered.
        bake_name=day_${hour}_cut
        [ -f "$bake_name/manifest.json" ] || slice_day "$DAY_BAKE" "$bake_name" "$first" $((hour * 60 + 60))
    else
        spec "$bake_name" "$first" $((hour * 60 + 60)) 5 "$bake_samples" "$sky_samples"
        bake "$bake_name.json" "$bake_name"
    fi
    name=$bake_name
    if [ "${FEATURES:-0}" = 1 ]; then
        grep -q '"features"' "$bake_name/manifest.json" ||
            nice -n 5 blender -b --factory-startup -noaudio -P "$root/bake_scripts/blender_render.py" -- \
                --manifest "$bake_name/manifest.json" --out "$bake_name" --features-only \
                --threads "$threads" > "$bake_name.features.log" 2>&1
        name=${name}_feat
    fi
    import_args=()
    if [ -n "$denoise" ]; then
        name=${bake_name}_dn$denoise${name#"$bake_name"}
        import_args=(--denoise "$denoise")
    fi
    if [ -n "${BASIS_STORAGE:-}" ]; then
        name=${name}_$BASIS_STORAGE
        import_args+=(--basis-storage "$BASIS_STORAGE")
    fi
    if [ -n "${BASIS_SPARSITY:-}" ]; then
        name=${name}_sp$BASIS_SPARSITY
        import_args+=(--basis-sparsity "$BASIS_SPARSITY")
        add_knobs "SPARSITY_JUDGE j --sparsity-judge" "BASIS_TILE t --basis-tile" \
            "SPARSITY_TRIM trim --sparsity-trim" "SPARSITY_MARGIN m --sparsity-margin" \
            "SPARSITY_START s --sparsity-start"
    fi
    add_knobs "SKY_STORAGE sky --sky-storage" "BOOST_FAILING boost --boost-failing" \
        "BOOST_AFTER after --boost-after"
    [ -f "$name.pack.exr" ] ||
        nice -n 5 "$sunlapse" import "$bake_name" -o "$name.pack.exr" "${import_args[@]}" >> "$name.log" 2>&1
    "$sunlapse" info "$name.pack.exr" | grep -i -E "keyframe|component" | tr '\n' ' '; echo
    for m in "$first" "$t"; do
        "$sunlapse" render "$name.pack.exr" --minute "$m" --only direct -o "${name}_direct_$m.exr" > /dev/null
        "$sunlapse" render "$name.pack.exr" --minute "$m" --only direct --supersampling 1 --jitter-passes 1 -o "${name}_direct_${m}_ss1.exr" > /dev/null
    done
    "$sunlapse" render "$name.pack.exr" --minute "$t" -o "${name}_composite_$t.exr" > /dev/null
    "$sunlapse" render "$name.pack.exr" --minute "$t" --supersampling 1 --jitter-passes 1 -o "${name}_composite_${t}_ss1.exr" > /dev/null
    "$sunlapse" render "$name.pack.exr" --minute "$t" --only indirect -o "${name}_indirect_$t.exr" > /dev/null
    "$sunlapse" render "$name.pack.exr" --minute "$t" --only sky -o "${name}_sky_$t.exr" > /dev/null
    s=$(sky_scale ref/manifest.json $i)
    ks=$(sky_scale "$bake_name/manifest.json" 0)
    n=$(printf %04d $i)
    full="ref/gi/$n.exr+$s*ref/sky.exr"
    full1="ref_seed1/gi/$n.exr+$s*ref_seed1/sky.exr"
    key_full="$bake_name/gi/0000.exr+$ks*$bake_name/sky.exr"   # direct is shown with the full frame's exposure
    "$bench" "direct@$first" "${name}_direct_$first.exr" "$bake_name/direct/0000.exr" 1 "$key_full"
    "$bench" "direct_ss1@$first" "${name}_direct_${first}_ss1.exr" "$bake_name/direct/0000.exr" 1 "$key_full"
    "$bench" "direct@$t" "${name}_direct_$t.exr" "ref/direct/$n.exr" 1 "$full"
    "$bench" "direct_ss1@$t" "${name}_direct_${t}_ss1.exr" "ref/direct/$n.exr" 1 "$full"
    "$bench" "noise_direct@$t" "ref_seed1/direct/$n.exr" "ref/direct/$n.exr" 1 "$full"
    hq="hq/ref$(hq_of "$hour")_f${i}_s0.exr"
    "$bench" "composite@$t:hq" "${name}_composite_$t.exr" "$hq"
    "$bench" "composite_ss1@$t:hq" "${name}_composite_${t}_ss1.exr" "$hq"
    "$bench" "sky512@$t:hq" "${name}_direct_$t.exr+${name}_indirect_$t.exr+$s*ref_seed1/sky.exr" "$hq"
    "$bench" "ref${ref_samples}@$t:hq" "$full" "$hq"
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
    [ "${BAKE_NOISE:-1}" = 1 ] || continue
    mkdir -p "${bake_name}_seed1"
    [ -f "${bake_name}_seed1/sky.exr" ] ||
        nice -n 5 blender -b --factory-startup -noaudio -P "$root/bake_scripts/blender_render.py" -- \
            --manifest "$bake_name/manifest.json" --out "${bake_name}_seed1" --frames 12 --sky --seed 1 \
            --threads "$threads" > "${bake_name}_seed1.log" 2>&1
    hs=$(sky_scale "$bake_name/manifest.json" 12)
    "$bench" "noise_bake${bake_samples}@$((hour * 60))" "${bake_name}_seed1/gi/0012.exr+$hs*${bake_name}_seed1/sky.exr" \
        "$bake_name/gi/0012.exr+$hs*$bake_name/sky.exr"
done
