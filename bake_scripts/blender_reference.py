"""Renders a reference image of one manifest frame with Blender Cycles: the
sun of that frame PLUS the sky at the frame's sky_scale, full GI, as one
screen-mode camera render. For quality tests and figures (docs/runtime.md,
"Quality against Cycles"), never for bakes.

    blender -b --factory-startup -noaudio -P bake_scripts/blender_reference.py -- \
        --manifest M --frame I --out OUT.exr [--samples N] [--size WxH] \
        [--eye X,Y,Z --target X,Y,Z] [--yfov DEG] [--add OBJ.glb@X,Y,Z[,SCALE]]... \
        [--seed N] [--threads N]

- Scene, materials (every material a Lambert Diffuse BSDF), world (a uniform
  sky of radiance sky_irradiance / pi) and sun (the frame's direction and
  irradiance, a 0.53 deg disc) are set up by blender_render.py's own
  functions, so they are the bake's exactly.
- The sky's radiance is scaled by the frame's sky_scale s(t): the render is
  gi(t) + s(t) sky of the bake in one image (light is linear in the emitters).
- Camera: the manifest's camera node (its glTF yfov, vertical), unless --eye
  and --target (glTF world axes, metres; +Y up) place one; --yfov (degrees,
  vertical) overrides the field of view of either. Up is glTF +Y; looking
  straight up the image's up is +Z, straight down -Z (the cubemap faces'
  convention, docs/cubemap.md).
- Size: --size, else the manifest's width x height; for a cubemap manifest
  (height = 6 x width: the strip of six faces) one face, N x N.
- --add places a glTF object as `sunlapse render --add` does: its scene's
  nodes scaled by SCALE (default 1) about the object's origin, then
  translated to (X, Y, Z), glTF world axes, metres. Its materials are made
  Lambert like the scene's; lights and cameras that come with it are dropped.
- Samples: --samples, else the manifest's; bounces are the manifest's;
  --seed (default 0) picks Cycles' noise pattern.
- --object-mask MASK.exr (with --add): a second render, of where the added
  objects are seen: 1 on them, 0 elsewhere, fractions at their edges
  (coverage through Cycles' pixel filter; 64 samples). The scene stays in
  place, black, so it hides what it hides. For the error over an object's
  pixels (scripts/measure_add.sh).
- OUT.exr: float32 linear RGB (Cycles' Combined pass, Standard view, no
  dither), written under a temporary name beside it and renamed into place.

Prints `sunlapse: done reference frame I SECONDS`; on bad input one
`blender_reference: error: ...` line on stderr and exit status 1.
"""

import argparse
import json
import math
import os
import sys
import time

import bpy
from mathutils import Matrix, Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_render as bake  # noqa: E402  (needs the path above)

RenderError = bake.RenderError


def parse_vector(text, option):
    parts = text.split(",")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise RenderError(f"{option} '{text}': expected X,Y,Z (three numbers, metres)")
    return values


def parse_add(text):
    """OBJ.glb@X,Y,Z[,SCALE], the syntax of `sunlapse render --add`."""
    expected = "expected OBJ.glb@X,Y,Z or OBJ.glb@X,Y,Z,SCALE (metres)"
    at = text.rfind("@")
    if at <= 0:
        raise RenderError(f"--add '{text}': no object before '@'; {expected}")
    numbers = text[at + 1:].split(",")
    if len(numbers) not in (3, 4):
        raise RenderError(f"--add '{text}': {len(numbers)} numbers after '@'; {expected}")
    values = []
    for number in numbers:
        try:
            value = float(number)
        except ValueError:
            value = math.nan
        if not math.isfinite(value):
            raise RenderError(f"--add '{text}': '{number}' is not a number; {expected}")
        values.append(value)
    scale = values[3] if len(values) == 4 else 1.0
    if not scale > 0:
        raise RenderError(f"--add '{text}': the scale must be positive")
    path = text[:at]
    if not os.path.isfile(path):
        raise RenderError(f"--add '{text}': no such file '{path}'")
    return {"path": os.path.abspath(path), "position_m": values[:3], "scale": scale}


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="blender_reference.py")
    parser.add_argument("--manifest", required=True)
    parser.add_argument("--frame", required=True, type=int, help="the manifest frame's index")
    parser.add_argument("--out", required=True, help="output .exr")
    parser.add_argument("--samples", type=int, default=0, help="default: the manifest's")
    parser.add_argument("--size", default="", help="WxH; default: the manifest's")
    parser.add_argument("--eye", default="")
    parser.add_argument("--target", default="")
    parser.add_argument("--yfov", type=float, default=0.0, help="vertical field of view, degrees")
    parser.add_argument("--add", action="append", default=[])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=0, help="render threads (0: all)")
    parser.add_argument("--object-mask", default="", help="also MASK.exr: the --add objects' coverage")
    args = parser.parse_args(argv)
    if not args.out.lower().endswith(".exr"):
        raise RenderError(f"--out '{args.out}': the reference is written as .exr")
    if args.samples < 0:
        raise RenderError(f"--samples: must be positive, got {args.samples}")
    if args.threads < 0:
        raise RenderError(f"--threads: must be >= 0, got {args.threads}")
    if args.size:
        parts = args.size.lower().split("x")
        try:
            args.size = [int(p) for p in parts] if len(parts) == 2 else []
        except ValueError:
            args.size = []
        if len(args.size) != 2 or min(args.size) <= 0:
            raise RenderError(f"--size '{'x'.join(parts)}': expected WxH, two positive integers")
    if bool(args.eye) != bool(args.target):
        raise RenderError("--eye and --target go together: give both or neither")
    if args.eye:
        args.eye = parse_vector(args.eye, "--eye")
        args.target = parse_vector(args.target, "--target")
        if args.eye == args.target:
            raise RenderError("--eye and --target are the same point: no view direction")
    if args.yfov and not 0 < args.yfov < 180:
        raise RenderError(f"--yfov: must be between 0 and 180 degrees, got {args.yfov}")
    args.add = [parse_add(a) for a in args.add]
    if args.object_mask and not args.add:
        raise RenderError("--object-mask needs --add: there is no added object to mask")
    if args.object_mask and not args.object_mask.lower().endswith(".exr"):
        raise RenderError(f"--object-mask '{args.object_mask}': the mask is written as .exr")
    return args


def read_reference_frame(manifest_path, index):
    """The bake's settings and frame `index` (sun and sky_scale)."""
    settings, frames = bake.read_manifest(manifest_path, [index], want_sky=True)
    with open(manifest_path) as f:
        manifest = json.load(f)
    where = f"{manifest_path}: frame {index}"
    entry = next(fr for fr in manifest["frames"] if fr.get("index") == index)
    frame = frames[0]
    frame["sky_scale"] = bake.require(entry, "sky_scale", float, where)
    if frame["sky_scale"] < 0:
        raise RenderError(f"{where}: key 'sky_scale' must be >= 0, got {frame['sky_scale']}")
    settings["mode"] = manifest.get("mode", "screen")
    return settings, frame


def add_object(spec):
    """Imports one --add object and places it: translate(position) * scale."""
    before = set(bpy.data.objects)
    result = bpy.ops.import_scene.gltf(filepath=spec["path"])
    if "FINISHED" not in result:
        raise RenderError(f"--add: {spec['path']}: the glTF importer failed")
    new = [o for o in bpy.data.objects if o not in before]
    for obj in list(new):
        if obj.type in ("LIGHT", "CAMERA"):
            new.remove(obj)
            bpy.data.objects.remove(obj)
    anchor = bpy.data.objects.new("sunlapse_added", None)
    bpy.context.scene.collection.objects.link(anchor)
    anchor.location = bake.gltf_to_blender(spec["position_m"])
    anchor.scale = (spec["scale"],) * 3
    for obj in new:
        if obj.parent is None:
            obj.parent = anchor
            obj.matrix_parent_inverse = Matrix.Identity(4)
    return new


def set_object_materials(objects, material):
    for obj in objects:
        if obj.type != "MESH":
            continue
        if not obj.material_slots:
            obj.data.materials.append(material)
        for slot in obj.material_slots:
            slot.link = "OBJECT"
            slot.material = material


def render_object_mask(scene, added, out):
    """Coverage of the added objects: they emit 1, the scene is black and
    nothing else shines, one bounce-free render."""
    black = bpy.data.materials.new("sunlapse_mask_black")
    black.use_nodes = True
    bake.make_lambert(black)
    next(n for n in black.node_tree.nodes if n.type == "BSDF_DIFFUSE").inputs["Color"].default_value = (0, 0, 0, 1)
    white = bpy.data.materials.new("sunlapse_mask_white")
    white.use_nodes = True
    tree = white.node_tree
    tree.nodes.clear()
    emission = tree.nodes.new("ShaderNodeEmission")
    emission.inputs["Color"].default_value = (1, 1, 1, 1)
    emission.inputs["Strength"].default_value = 1.0
    output = tree.nodes.new("ShaderNodeOutputMaterial")
    tree.links.new(emission.outputs["Emission"], output.inputs["Surface"])
    added = set(added)
    set_object_materials([o for o in bpy.data.objects if o not in added], black)
    set_object_materials(added, white)
    for obj in bpy.data.objects:
        if obj.type == "LIGHT":
            obj.hide_render = True
    scene.world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    scene.cycles.samples = 64
    scene.cycles.max_bounces = 0
    write_render(scene, out)


def write_render(scene, out):
    """Renders the Combined pass into `out` through a temporary beside it."""
    os.makedirs(os.path.dirname(out), exist_ok=True)
    temporary = os.path.join(os.path.dirname(out), f".tmp-{bake.temporaries.owner()}-reference.exr")
    scene.render.filepath = temporary
    scene.render.use_file_extension = False
    try:
        bpy.ops.render.render(write_still=True)
        if not os.path.isfile(temporary):
            raise RenderError(f"Blender did not write {temporary}")
        os.replace(temporary, out)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)


def place_camera(scene, eye_gltf, target_gltf):
    """A camera at eye looking at target; up glTF +Y, or +Z / -Z looking
    straight up / down (the cubemap faces' up vectors)."""
    forward = (Vector(target_gltf) - Vector(eye_gltf)).normalized()
    up = Vector((0.0, 1.0, 0.0))
    if abs(forward.dot(up)) > 0.9999:
        up = Vector((0.0, 0.0, 1.0 if forward.y > 0 else -1.0))
    right = forward.cross(up).normalized()
    up = right.cross(forward)
    # Camera axes in glTF: +X right, +Y up, -Z forward; then glTF -> Blender.
    to_blender = Matrix(((1, 0, 0), (0, 0, -1), (0, 1, 0)))
    basis = Matrix((right, up, -forward)).transposed()
    rotation = (to_blender @ basis).to_4x4()
    data = bpy.data.cameras.new("sunlapse_reference_camera")
    camera = bpy.data.objects.new("sunlapse_reference_camera", data)
    scene.collection.objects.link(camera)
    camera.matrix_world = Matrix.Translation(bake.gltf_to_blender(eye_gltf)) @ rotation
    return camera


def main():
    args = parse_args()
    manifest_path = os.path.abspath(args.manifest)
    settings, frame = read_reference_frame(manifest_path, args.frame)
    scene_path = settings["scene"]
    if not os.path.isabs(scene_path):
        scene_path = os.path.join(os.path.dirname(manifest_path), scene_path)
    if args.samples:
        settings["samples"] = args.samples
    if args.size:
        settings["width"], settings["height"] = args.size
    elif settings["mode"] == "cubemap" and settings["height"] == 6 * settings["width"]:
        settings["height"] = settings["width"]  # one face of the strip

    start = time.monotonic()
    bake.import_scene(scene_path)
    added = []
    for spec in args.add:
        added += add_object(spec)
    scene = bpy.context.scene
    if args.eye:
        camera = place_camera(scene, args.eye, args.target)
        yfov = math.radians(args.yfov) if args.yfov else bake.gltf_camera_yfov(scene_path, settings["camera"])
        bake.setup_camera(scene, camera.name, yfov)
    else:
        yfov = math.radians(args.yfov) if args.yfov else bake.gltf_camera_yfov(scene_path, settings["camera"])
        bake.setup_camera(scene, settings["camera"], yfov)
    bake.make_materials_lambert()
    bake.setup_render(scene, settings, args.threads)
    scene.cycles.seed = args.seed
    scene.render.use_persistent_data = False  # one render: nothing to keep
    scene.use_nodes = False  # the Combined pass straight to the file
    background = bake.setup_world(scene)
    sky_radiance = [c / math.pi * frame["sky_scale"] for c in settings["sky_irradiance"]]
    background.inputs["Color"].default_value = (*sky_radiance, 1.0)
    background.inputs["Strength"].default_value = 1.0
    scene.world.cycles.sampling_method = "AUTOMATIC"
    sun = bake.setup_sun(scene)
    if max(frame["sun_irradiance"]) > 0.0:
        bake.aim_sun(sun, frame["sun_direction"], frame["sun_irradiance"])
    else:
        sun.hide_render = True  # night: the sky alone

    image = scene.render.image_settings
    image.file_format = "OPEN_EXR"
    image.color_depth = "32"
    image.color_mode = "RGB"
    image.exr_codec = "ZIP"
    write_render(scene, os.path.abspath(args.out))
    print(f"sunlapse: done reference frame {args.frame} {time.monotonic() - start:.2f}", flush=True)
    if args.object_mask:
        render_object_mask(scene, added, os.path.abspath(args.object_mask))
        print(f"sunlapse: done object mask {time.monotonic() - start:.2f}", flush=True)


if __name__ == "__main__":
    bake.run_script(main, "blender_reference")
