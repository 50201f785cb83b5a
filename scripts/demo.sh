#!/usr/bin/env bash
# The README's demo command: install, build, then the whole pipeline on the
# demo hall — plan the day's sun, bake it with Blender Cycles, import it into a
# pack, render a time-lapse of the day, and open the viewer where a display
# exists. Small by default (200x150); --full bakes at 800x600.
#
#   bash scripts/demo.sh [--full] [--out DIR]
#
# Results land in demo/ (--full: demo-full/, so that the two bakes, of
# different image sizes, never share a folder), or in DIR.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=
default_out=$root/demo
spec=$root/scenes/hall.day.json
while (($#)); do
  case "$1" in
    --full) spec=$root/scenes/hall.day.full.json; default_out=$root/demo-full ;;
    --out)
      if (($# < 2)) || [[ -z $2 ]]; then echo "demo.sh: --out needs a folder" >&2; exit 2; fi
      out=$2; shift ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "demo.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
  esac
  shift
done
out=${out:-$default_out}

"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
sunlapse=${SUNLAPSE_BUILD_DIR:-$root/build}/bin/sunlapse

mkdir -p "$out"
echo "== plan: the sun over Kolding on the summer solstice"
"$sunlapse" plan "$spec" -o "$out/bake" --plot "$out/sun.svg"

echo "== bake: Blender Cycles renders the day (resumable: rerun to continue)"
"$sunlapse" bake "$spec" -o "$out/bake" --jobs 2

echo "== import: indirect light, keyframes, PCA -> one pack"
# The frames denoised from their two half renders, adaptive keyframes and the
# closed loop, so every frame of the day is judged invisible from the pack as
# stored; with the storage that makes this day's pack 3 times smaller than the
# importer's defaults and no further from clean Cycles: the basis and the sky
# quantised, a keyframe that keeps failing weighed more before K grows, the
# basis sparse in 4-pixel tiles, each judged against the float pack too (K 49,
# 91 keyframes, 0.891 % of raw as pack format 2 (923 417 bytes on a fresh
# clone, 2026-12-14), 1.39 % against the defaults' 4.30 % as format 1; ~2 min
# here; measured at the default 200x150; docs/import.md, "The demo day's pack
# against the truth" and "The pack's size").
"$sunlapse" import "$out/bake" -o "$out/hall.pack.exr" --report "$out/report" \
    --basis-storage quantized --sky-storage quantized --boost-failing 2 --basis-tile 4 \
    --sparsity-judge float-pack
"$sunlapse" info "$out/hall.pack.exr"

echo "== render: a time-lapse of the day"
"$sunlapse" render "$out/hall.pack.exr" --timelapse 240:1320:10 -o "$out/timelapse/frame.png"

if [[ -n "${DISPLAY:-}" ]]; then
  echo "== view: scrub the day (close the window to finish)"
  "$sunlapse" view "$out/hall.pack.exr"
fi
echo "== done: results in $out"
