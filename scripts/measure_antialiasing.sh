#!/usr/bin/env bash
# The runtime's anti-aliasing against Cycles (docs/runtime.md "Anti-aliasing"):
# for each "S P" in CONFIGS, `sunlapse render --supersampling S
# --jitter-passes P` of the demo hall at 9:02, 13:02 and 17:02, from the
# hour packs that scripts/measure_quality.sh leaves in WORKDIR, compared with
# bench_quality (PSNR and Yee's failing pixels, tests/support/runtime_quality.h):
#   direct      --only direct vs Cycles' direct at 512 samples (ref/direct),
#               shown with the exposure of the full reference frame
#   composite   the full frame vs the clean Cycles reference (hq/)
#   seconds     wall time of the direct render, start-up included
#
#   scripts/measure_antialiasing.sh [WORKDIR]     (default scratch/quality/demo)
# CONFIGS (default "6 1;3 4") lists "S P" pairs; PACK_SUFFIX (default
# s128_sky512_dnon_feat_half) picks the packs day_H_PACK_SUFFIX.pack.exr;
# SUNLAPSE and BENCH_QUALITY override the binaries (default build-quality/bin).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$root/scratch/quality/demo}
sunlapse=${SUNLAPSE:-$root/build-quality/bin/sunlapse}
bench=${BENCH_QUALITY:-$root/build-quality/bin/bench_quality}
configs=${CONFIGS:-6 1;3 4}
suffix=${PACK_SUFFIX:-s128_sky512_dnon_feat_half}
cd "$work"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

sky_scale() {  # MANIFEST INDEX
    python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['frames'][int(sys.argv[2])]['sky_scale'])" "$1" "$2"
}
hq_of() {  # HOUR -> the clean reference's samples, as measure_quality.sh renders them
    [ "$1" = 13 ] && echo 4096 || echo 2048
}

echo "| S | P | 9:02 direct / composite | 13:02 | 17:02 |"
IFS=';' read -ra pairs <<< "$configs"
for pair in "${pairs[@]}"; do
    read -r s p <<< "$pair"
    line="| $s | $p |"
    for hour in 9 13 17; do
        i=$(((hour - 9) / 4))
        t=$((hour * 60 + 2))
        n=$(printf %04d $i)
        pack=day_${hour}_$suffix.pack.exr
        [ -f "$pack" ] || { echo "measure_antialiasing: $work/$pack is missing (run scripts/measure_quality.sh)" >&2; exit 1; }
        full="ref/gi/$n.exr+$(sky_scale ref/manifest.json $i)*ref/sky.exr"
        start=$(date +%s.%N)
        "$sunlapse" render "$pack" --minute $t --only direct --supersampling "$s" --jitter-passes "$p" -o "$out/direct.exr" > /dev/null
        seconds=$(echo "$(date +%s.%N) - $start" | bc)
        "$sunlapse" render "$pack" --minute $t --supersampling "$s" --jitter-passes "$p" -o "$out/composite.exr" > /dev/null
        d=$("$bench" direct "$out/direct.exr" "ref/direct/$n.exr" 1 "$full" | awk '{print $3" dB, "$5" %"}')
        c=$("$bench" composite "$out/composite.exr" "hq/ref$(hq_of $hour)_f${i}_s0.exr" | awk '{print $3" dB, "$5" %"}')
        line="$line $d / $c ($(printf %.1f "$seconds") s) |"
    done
    echo "$line"
done
