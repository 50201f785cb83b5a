#!/bin/bash
# Times blender_render.py three ways on one manifest (docs/bake-blender.md):
#   night: only a night frame (no render): Blender start-up + scene import
#   one:   the sunlit frames, direct and GI from one render's light passes
#   two:   the same frames, direct and GI from two renders (--two-renders)
# and prints wall and CPU seconds of each process, plus the script's own
# start-up/import/per-frame lines.
#   usage: time_blender_passes.sh MANIFEST SUNLIT_FRAMES NIGHT_FRAME [ROUNDS] [THREADS]
set -euo pipefail
manifest=$1 frames=$2 night=$3 rounds=${4:-2} threads=${5:-2}
script="$(cd "$(dirname "$0")" && pwd)/blender_render.py"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
TIMEFORMAT="%R real %U user %S sys"
for round in $(seq "$rounds"); do
  for mode in night one two; do
    case $mode in
      night) args="--frames $night" ;;
      one) args="--frames $frames" ;;
      two) args="--frames $frames --two-renders" ;;
    esac
    { time blender -b --factory-startup -noaudio -P "$script" -- --manifest "$manifest" \
        --out "$work/$mode" --threads "$threads" $args > "$work/log" 2>&1 ; } 2> "$work/time"
    echo "$mode round $round: $(cat "$work/time") | $(grep -h 'sunlapse:' "$work/log" | tr '\n' ' ')"
    rm -rf "${work:?}/$mode"
  done
done
