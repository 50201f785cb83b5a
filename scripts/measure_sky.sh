#!/usr/bin/env bash
# What the sky image alone does to the composite against clean Cycles
# (docs/runtime.md "The sky's seed"): for each SKY.exr given, the runtime's
# direct and indirect light of the hour packs that scripts/measure_quality.sh
# leaves in WORKDIR (`sunlapse render --only direct,indirect`) plus s(T) x
# that sky, at 9:02, 13:02 and 17:02, against the clean references (hq/),
# with bench_quality (PSNR and Yee's failing pixels, tests/support/runtime_quality.h).
# A sky rendered with the reference's own seed shares its noise pattern and
# scores better than it is: compare skies whose seeds no reference has.
#
#   scripts/measure_sky.sh WORKDIR SKY.exr...
# PACK_SUFFIX (default s128_sky512_dnon_feat_half) picks the packs
# day_H_PACK_SUFFIX.pack.exr; SUNLAPSE and BENCH_QUALITY override the binaries
# (default build-quality/bin).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
[ $# -ge 2 ] || { echo "usage: scripts/measure_sky.sh WORKDIR SKY.exr..." >&2; exit 2; }
work=$1
shift
skies=()
for sky in "$@"; do skies+=("$(realpath "$sky")"); done
sunlapse=${SUNLAPSE:-$root/build-quality/bin/sunlapse}
bench=${BENCH_QUALITY:-$root/build-quality/bin/bench_quality}
suffix=${PACK_SUFFIX:-s128_sky512_dnon_feat_half}
cd "$work"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

echo "| sky | 9:02 | 13:02 | 17:02 |"
for hour in 9 13 17; do
    i=$(((hour - 9) / 4))
    t=$((hour * 60 + 2))
    pack=day_${hour}_$suffix.pack.exr
    [ -f "$pack" ] || { echo "measure_sky: $work/$pack is missing (run scripts/measure_quality.sh)" >&2; exit 1; }
    "$sunlapse" render "$pack" --minute $t --only direct,indirect -o "$out/lit_$hour.exr" > /dev/null
done
for sky in "${skies[@]}"; do
    line="| $sky |"
    for hour in 9 13 17; do
        i=$(((hour - 9) / 4))
        s=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['frames'][int(sys.argv[2])]['sky_scale'])" ref/manifest.json $i)
        hq=hq/ref$([ "$hour" = 13 ] && echo 4096 || echo 2048)_f${i}_s0.exr
        r=$("$bench" sky "$out/lit_$hour.exr+$s*$sky" "$hq" | awk '{print $3" dB, "$5" %"}')
        line="$line $r |"
    done
    echo "$line"
done
