#!/usr/bin/env bash
# The figures of docs/probes.md: a demo-size (200x150, 32 samples) bake of
# the hall with irradiance probes every ~1.5 m at six minutes of the day, its
# import, and the teapot's error against Cycles renders that include it, lit
# by the probes and by the screen-space light (the paper's way), at three of
# those minutes. Also each frame's probe bake seconds against its image
# render's, from the bake's logs.
#
#   bash scripts/measure_probes.sh [OUT_DIR]     (default scratch/probes-figures)
#
# Needs a build with the CLI and bench_probes_gl (SUNLAPSE_BUILD_DIR, default build/).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/scratch/probes-figures}
bin=${SUNLAPSE_BUILD_DIR:-$root/build}/bin
teapot="$root/scenes/teapot.glb@1.2,0,2.2,3"
mkdir -p "$out"
cat > "$out/spec.json" <<JSON
{"scene": "$root/scenes/hall.glb", "camera": "ViewCamera",
 "location": {"latitude": 55.49, "longitude": 9.47, "utc_offset_hours": 2},
 "date": "2024-06-21", "minutes": {"first": 480, "last": 1080, "step": 120},
 "image": {"width": 200, "height": 150},
 "render": {"renderer": "blender", "samples": 32, "bounces": 4},
 "mode": "screen", "probes": {"spacing_m": 1.5}}
JSON
"$bin/sunlapse" bake "$out/spec.json" -o "$out/bake" --jobs 2
echo "== seconds per frame: probes (two DIFFUSE bakes) and the frame's images"
grep -h "sunlapse: probes frame\|sunlapse: done frame" "$out"/bake/logs/*.log | sort -k4,4n -s
"$bin/sunlapse" import "$out/bake" -o "$out/hall.pack.exr" --keyframes all --quality none \
  --components 6
"$bin/sunlapse" info "$out/hall.pack.exr" | grep -i probe || true
echo "== the teapot against Cycles (256 samples), with and without probes"
for frame in 1 3 5; do
  minute=$(python3 -c "import json;print(json.load(open('$out/bake/manifest.json'))['frames'][$frame]['minute'])")
  ref="$out/reference_$frame.exr"
  [[ -f $ref ]] || blender -b --factory-startup -noaudio -P "$root/bake_scripts/blender_reference.py" -- \
    --manifest "$out/bake/manifest.json" --frame "$frame" --out "$ref" --samples 256 \
    --add "$teapot" > "$out/reference_$frame.log" 2>&1
  "$bin/bench_probes_gl" "minute_$minute" "$out/hall.pack.exr" "$minute" "$teapot" "$ref" "$out"
done
