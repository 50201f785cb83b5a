"""Drives bake_scripts/sunlapse_addon.py in background Blender for AddonBakeTest.

    blender -b --factory-startup -noaudio -P tests/data/addon_driver.py -- \
        --scene hall.glb --spec DIR/day.json --bake-dir DIR/bake [--date D]
        [--binary PATH] [--bake] [--vertex-colours]

Imports the scene, enables the add-on the way Blender's preferences do, sets
the panel's properties, runs "Write spec" (and "Bake" with --bake) and prints
`addon_driver: <operator> <result>`, then `addon_driver: status ... progress ...`.
"""

import argparse
import os
import sys

import addon_utils
import bpy
import numpy

if "bool" not in numpy.__dict__:  # Debian's Blender 3.4 glTF add-on vs numpy 1.24
    numpy.bool = bool

argv = sys.argv[sys.argv.index("--") + 1:]
parser = argparse.ArgumentParser()
parser.add_argument("--scene", required=True)
parser.add_argument("--spec", required=True)
parser.add_argument("--bake-dir", required=True)
parser.add_argument("--date", default="2024-06-21")
parser.add_argument("--binary", default="")
parser.add_argument("--bake", action="store_true")
parser.add_argument("--adaptive", action="store_true", help="tick the panel's Adaptive")
parser.add_argument("--replace-changed", action="store_true",
                    help="tick the panel's Replace a changed bake")
parser.add_argument("--vertex-colours", action="store_true",
                    help="give every mesh a vertex colour layer before writing the spec")
args = parser.parse_args(argv)

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=args.scene)
camera = bpy.data.objects["ViewCamera"]
if args.vertex_colours:
    for mesh in bpy.data.meshes:
        layer = mesh.vertex_colors.new(name="Col")
        for colour in layer.data:
            colour.color = (0.25, 0.25, 0.25, 1.0)

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bake_scripts"))
addon_utils.enable("sunlapse_addon", default_set=True, handle_error=None)
if args.binary:
    bpy.context.preferences.addons["sunlapse_addon"].preferences.binary = args.binary

settings = bpy.context.scene.sunlapse
settings.camera = camera
settings.date = args.date
settings.latitude, settings.longitude, settings.utc_offset_hours = 55.49, 9.47, 2.0
settings.first_hour, settings.last_hour, settings.step_minutes = 12.0, 12.25, 15
settings.width, settings.height, settings.samples, settings.bounces = 32, 24, 4, 2
settings.spec_path = args.spec
settings.bake_dir = args.bake_dir
settings.adaptive = args.adaptive
settings.replace_changed = args.replace_changed


def run(name, operator):
    # An operator that reports an error raises RuntimeError when called from Python.
    try:
        result = sorted(operator())[0]
    except RuntimeError as error:
        result = f"CANCELLED: {error}"
    print(f"addon_driver: {name} {result}", flush=True)


run("write_spec", bpy.ops.sunlapse.write_spec)
if args.bake:
    run("bake", bpy.ops.sunlapse.bake)
print(f"addon_driver: status '{settings.status}' progress '{settings.progress}'", flush=True)
