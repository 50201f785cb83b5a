"""Renders bake frames of a sunlapse manifest with Blender Cycles.

    blender -b --factory-startup -noaudio -P bake_scripts/blender_render.py -- \
        --manifest DIR/manifest.json --out DIR --frames 0,1,2 [--sky] [--threads N]

For every listed frame it writes, as float32 linear RGB EXR at the manifest's
image size through the manifest's camera:
  DIR/direct/NNNN.exr  sun only, no bounces, sky off
  DIR/gi/NNNN.exr      sun with up to `bounces` bounces, sky off
  DIR/noise/NNNN.exr   the frame's Monte Carlo noise: (I_a - I_b) / 2
and with --sky, once, DIR/sky.exr: the sky at scale 1 (uniform radiance
sky_irradiance / pi), all bounces, sun off, at the manifest's sky_samples
(absent: samples). NNNN is the frame index, 4 digits.

With --features (screen mode; `sunlapse bake` asks for it with the sky),
once, the screen features the importer's denoiser is guided by (docs/import.md
"Denoising"), the camera being static:
  DIR/features_normal.exr  Cycles' Normal pass: the world-space unit normal of
                           the first surface hit, Blender axes, pixel-filtered
                           (a pixel over an edge holds the mean of both sides'),
                           0 where the camera sees no surface
  DIR/features_albedo.exr  Cycles' DiffCol pass: the Lambert albedo there
at FEATURE_SAMPLES samples (anti-aliasing only: both are first-hit values).
--features-only renders just these two for a bake that exists and adds them
to its manifest (key "features", docs/manifest.md), without touching the
frames: `blender -b --factory-startup -noaudio -P bake_scripts/blender_render.py
-- --manifest DIR/manifest.json --out DIR --features-only`.

Direct and GI of a render come from ONE Cycles render (docs/bake-blender.md
has the measurement against two renders): direct = DiffDir x DiffCol, GI =
Combined. Every material is a pure Lambert Diffuse BSDF, so those two passes
hold all the light there is and GI - direct is exactly the indirect light of
the same samples (the importer's subtraction is then noise-free).

Each sunlit frame is rendered twice, a and b, at half the samples with two
seeds of its own (frame_seeds): direct and gi are the means of the two (the
statistics of one full-sample render at about its cost), and noise is
(I_a - I_b) / 2 with I = gi - direct, which has the standard deviation of the
mean's own noise and lets the importer tell noise from signal per pixel
(docs/import.md, "Noise").

Each file is written under a temporary name in its own folder and renamed into
place, so a killed render never leaves a partial NNNN.exr. A frame whose sun is
below the horizon (zero irradiance) gets black images (noise too) without a
render. Prints `sunlapse: done frame N direct+gi SECONDS` per finished frame and
`sunlapse: done sky SECONDS`; on failure one `blender_render: error: ...` line
on stderr and exit status 1.

The scene is imported once per process and the frames loop over it (Cycles'
persistent data keeps its BVH between renders), so Blender's start-up is paid
once per process, not per frame.
"""

import argparse
import glob
import json
import math
import os
import re
import struct
import sys
import time

import bpy
import numpy
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_exr  # noqa: E402  (needs the path above)
import blender_sky  # noqa: E402
import temporaries  # noqa: E402
# The manifest's checks are povray_render.py's too; require and
# load_manifest are used from here by the scripts that import this one.
from bake_manifest import ManifestError, load_manifest, render_settings, require  # noqa: E402,F401

# Debian's Blender 3.4 glTF add-on still calls numpy.bool, which numpy 1.24 removed.
if "bool" not in numpy.__dict__:  # (hasattr would print numpy's FutureWarning)
    numpy.bool = bool

SUN_ANGULAR_DIAMETER_DEG = 0.53  # the real sun's, for its soft shadow edges


# Renderer.tag + slot (see Renderer.render_slots), blender_exr.write_rgb's, and
# `-black` from earlier versions of this script (a folder baked by one may
# resume), each after its owner, HOST-PID (temporaries.py).
TEMPORARY_NAME = re.compile(r"\.tmp-(.+-\d+)-(?:direct-\d+|gi-\d+|black|write)\.exr")
OUTPUT_FOLDERS = ("direct", "gi", "noise")


class RenderError(Exception):
    pass


def run_script(main, name, on_failure=None):
    """main() as a -P script: a RenderError or a ManifestError in one line
    `NAME: error: ...`, anything else with its traceback too, and exit
    status 1 either way (Blender would otherwise print the traceback and
    exit 0). on_failure() runs first (removing a failed run's temporaries)."""
    try:
        main()
    except Exception as error:
        one_line = isinstance(error, (RenderError, ManifestError))
        if not one_line:
            import traceback
            traceback.print_exc()
        if on_failure:
            on_failure()
        what = str(error) if one_line else f"{type(error).__name__}: {error}"
        print(f"{name}: error: {what}", file=sys.stderr, flush=True)
        sys.exit(1)


def process_age_seconds():
    """Seconds since this Blender process started (Linux), i.e. how long
    Blender's own start-up took when called first thing; None elsewhere."""
    try:
        with open("/proc/self/stat") as f:
            start_ticks = int(f.read().rsplit(")", 1)[1].split()[19])
        with open("/proc/uptime") as f:
            uptime = float(f.read().split()[0])
        return uptime - start_ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="blender_render.py")
    parser.add_argument("--manifest", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--frames", default="", help="comma-separated frame indices")
    parser.add_argument("--sky", action="store_true", help="also render sky.exr")
    parser.add_argument("--threads", type=int, default=0, help="render threads (0: all)")
    # For the measurement in docs/bake-blender.md only: direct and GI from two
    # separate renders (max bounces 0, then the full bounces).
    parser.add_argument("--two-renders", action="store_true", help=argparse.SUPPRESS)
    # Atlas mode only (bake_scripts/blender_atlas.py): make DIR/scene_atlas.glb
    # (the lightmap UVs) and render nothing; `sunlapse bake` runs it first.
    parser.add_argument("--prepare-atlas", action="store_true", help=argparse.SUPPRESS)
    # For quality measurements only (tests/RuntimeQualityBakeTest.cpp): another
    # Cycles seed gives an independent noise pattern, so two references at one
    # minute measure the render noise itself. Bakes keep seed 0.
    parser.add_argument("--seed", type=int, default=0, help=argparse.SUPPRESS)
    parser.add_argument("--features", action="store_true",
                        help="also render features_normal.exr and features_albedo.exr")
    parser.add_argument("--features-only", action="store_true",
                        help="render only the features and add them to the manifest")
    args = parser.parse_args(argv)
    if args.features_only:
        args.features = True
    try:
        args.frames = [int(f) for f in args.frames.split(",") if f.strip()]
    except ValueError:
        raise RenderError(f"--frames: expected comma-separated frame indices, got '{args.frames}'")
    if not args.frames and not args.sky and not args.prepare_atlas and not args.features:
        raise RenderError("nothing to render: give --frames and/or --sky")
    if args.features_only and (args.frames or args.sky):
        raise RenderError("--features-only renders the features alone: drop --frames and --sky")
    if args.threads < 0:
        raise RenderError(f"--threads: must be >= 0, got {args.threads}")
    return args


# ---------------------------------------------------------------- manifest

def read_manifest(path, want_frames, want_sky):
    """check_manifest() of the manifest at `path`."""
    return check_manifest(load_manifest(path), path, want_frames, want_sky)


def check_manifest(manifest, path, want_frames, want_sky):
    """The render settings of a loaded manifest and its frames `want_frames`,
    each checked, or a ManifestError naming `path` and the key."""
    settings = render_settings(manifest, path)
    # The sky image's own samples (spec render.sky_samples); manifests from
    # before the key rendered it with the frames' samples.
    settings["sky_samples"] = manifest.get("sky_samples", settings["samples"])
    if isinstance(settings["sky_samples"], bool) or not isinstance(settings["sky_samples"], int) \
            or settings["sky_samples"] <= 0:
        raise ManifestError(f"{path}: key 'sky_samples' must be a positive integer, "
                          f"got {settings['sky_samples']!r}")
    if want_sky:
        settings["sky_irradiance"] = require(manifest, "sky_irradiance", "rgb", path)
    frames = {}
    for i, frame in enumerate(require(manifest, "frames", list, path)):
        where = f"{path}: frames[{i}]"
        if not isinstance(frame, dict):
            raise ManifestError(f"{where}: expected an object")
        index = require(frame, "index", int, where)
        frames[index] = frame
    selected = []
    for index in want_frames:
        if index not in frames:
            raise ManifestError(f"{path}: no frame with index {index}")
        where = f"{path}: frame {index}"
        frame = frames[index]
        selected.append({
            "index": index,
            "sun_direction": require(frame, "sun_direction", "rgb", where),
            "sun_irradiance": require(frame, "sun_irradiance", "rgb", where),
        })
    return settings, selected


def gltf_camera_yfov(scene_path, camera_name):
    """The named camera node's vertical field of view, read from the glTF
    itself: Blender's importer turns it into a lens for its own sensor fit,
    and we want the number exactly."""
    try:
        with open(scene_path, "rb") as f:
            data = f.read()
    except OSError as error:
        raise RenderError(f"{scene_path}: cannot read scene: {error.strerror}")
    try:
        if data[:4] == b"glTF":
            length, kind = struct.unpack("<II", data[12:20])
            if kind != 0x4E4F534A:  # 'JSON'
                raise ValueError("first chunk is not JSON")
            gltf = json.loads(data[20:20 + length])
        else:
            gltf = json.loads(data)
    except (ValueError, struct.error) as error:
        raise RenderError(f"{scene_path}: not a glTF file: {error}")
    for node in gltf.get("nodes", []):
        if node.get("name") == camera_name and "camera" in node:
            camera = gltf["cameras"][node["camera"]]
            if camera.get("type") != "perspective":
                raise RenderError(f"{scene_path}: camera '{camera_name}' is not perspective")
            return float(camera["perspective"]["yfov"])
    raise RenderError(f"{scene_path}: no camera node named '{camera_name}'")


# ---------------------------------------------------------------- scene

def import_scene(scene_path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    try:
        result = bpy.ops.import_scene.gltf(filepath=scene_path)
    except RuntimeError as error:  # the importer's own words: "Error: Bad GLB: ..."
        raise RenderError(f"{scene_path}: the glTF importer failed: {error}".rstrip())
    if "FINISHED" not in result:
        raise RenderError(f"{scene_path}: the glTF importer failed")
    # The sun is the only light: lights that came with the scene would add
    # light the runtime does not know about.
    for obj in list(bpy.data.objects):
        if obj.type == "LIGHT":
            bpy.data.objects.remove(obj)


def make_lambert(material):
    """Rewires a material to a Lambert Diffuse BSDF (roughness 0, i.e. no
    Oren-Nayar) fed by whatever fed the glTF base colour: the factor, the
    texture, or the importer's texture x factor node. Principled at roughness 1
    is not Lambert (its Disney diffuse has a retro-reflection lobe)."""
    if not material.use_nodes:
        material.use_nodes = True
    tree = material.node_tree
    # glTF multiplies COLOR_0 into the base colour, and the importer wires a
    # Color Attribute node into that product; sunlapse's other renderers and
    # its runtime use the base colour alone (docs/materials.md), so the
    # vertex colour is replaced by white, the product's identity.
    for node in [n for n in tree.nodes if n.type == "VERTEX_COLOR"]:
        for link in list(node.outputs["Color"].links):
            link.to_socket.default_value = (1.0, 1.0, 1.0, 1.0)
            tree.links.remove(link)
    principled = next((n for n in tree.nodes if n.type == "BSDF_PRINCIPLED"), None)
    output = next((n for n in tree.nodes if n.type == "OUTPUT_MATERIAL" and n.is_active_output), None)
    if output is None:
        output = tree.nodes.new("ShaderNodeOutputMaterial")
    diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Roughness"].default_value = 0.0
    if principled is not None:
        base = principled.inputs["Base Color"]
        if base.is_linked:
            tree.links.new(base.links[0].from_socket, diffuse.inputs["Color"])
        else:
            diffuse.inputs["Color"].default_value = base.default_value
    else:
        diffuse.inputs["Color"].default_value = material.diffuse_color
    for socket in output.inputs:
        for link in list(socket.links):
            tree.links.remove(link)
    tree.links.new(diffuse.outputs["BSDF"], output.inputs["Surface"])


def make_materials_lambert():
    for material in bpy.data.materials:
        make_lambert(material)
    # glTF's default material (no material on a primitive) is white Lambert.
    white = None
    for obj in bpy.data.objects:
        if obj.type != "MESH":
            continue
        if not obj.data.materials or all(m is None for m in obj.data.materials):
            if white is None:
                white = bpy.data.materials.new("sunlapse_default_white")
                white.use_nodes = True
                white.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (1, 1, 1, 1)
                make_lambert(white)
            obj.data.materials.clear()
            obj.data.materials.append(white)


def setup_camera(scene, name, yfov_radians):
    camera = bpy.data.objects.get(name)
    if camera is None or camera.type != "CAMERA":
        cameras = [o.name for o in bpy.data.objects if o.type == "CAMERA"]
        raise RenderError(f"camera '{name}' not found after import (cameras: {cameras})")
    # Keep the vertical fov; the aspect comes from the image size.
    camera.data.sensor_fit = "VERTICAL"
    camera.data.angle_y = yfov_radians
    scene.camera = camera


def setup_render(scene, settings, threads):
    scene.render.engine = "CYCLES"
    scene.render.resolution_x = settings["width"]
    scene.render.resolution_y = settings["height"]
    scene.render.resolution_percentage = 100
    scene.render.pixel_aspect_x = scene.render.pixel_aspect_y = 1.0
    scene.render.film_transparent = False
    scene.render.use_persistent_data = True  # keep the BVH between frames
    scene.render.dither_intensity = 0.0
    if threads > 0:
        scene.render.threads_mode = "FIXED"
        scene.render.threads = threads
    cycles = scene.cycles
    cycles.device = "CPU"
    cycles.samples = settings["samples"]
    cycles.use_adaptive_sampling = False  # `samples` means samples, every pixel
    cycles.use_denoising = False          # Debian's build has no OpenImageDenoise
    # The bake's seed (main sets --seed's); render_frames gives each frame two
    # seeds of its own (a day sharing one seed was measured no better,
    # docs/import.md) and render_sky the sky one (sky_seed).
    cycles.seed = 0
    cycles.use_animated_seed = False
    bounces = settings["bounces"]
    cycles.max_bounces = bounces
    cycles.diffuse_bounces = bounces
    cycles.glossy_bounces = bounces
    cycles.transmission_bounces = bounces
    cycles.volume_bounces = 0
    # Cycles clamps indirect samples at 10 by default; a sunlit floor is far
    # brighter than that, and clamping would darken the indirect light.
    cycles.sample_clamp_direct = 0.0
    cycles.sample_clamp_indirect = 0.0
    view_layer = scene.view_layers[0]
    view_layer.use_pass_combined = True
    view_layer.use_pass_diffuse_direct = True
    view_layer.use_pass_diffuse_color = True
    view_layer.cycles.denoising_store_passes = False
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0


def setup_world(scene):
    world = bpy.data.worlds.new("sunlapse_sky")
    world.use_nodes = True
    background = world.node_tree.nodes["Background"]
    scene.world = world
    return background


def setup_sun(scene):
    light = bpy.data.lights.new("sunlapse_sun", "SUN")
    light.angle = math.radians(SUN_ANGULAR_DIAMETER_DEG)
    sun = bpy.data.objects.new("sunlapse_sun", light)
    scene.collection.objects.link(sun)
    return sun


def gltf_to_blender(v):
    # The glTF importer maps glTF (x, y, z) to Blender (x, -z, y).
    return Vector((v[0], -v[2], v[1]))


def aim_sun(sun, direction_gltf, irradiance_w_m2):
    toward_sun = gltf_to_blender(direction_gltf).normalized()
    # A Sun lamp shines down its local -Z: point local +Z at the sun.
    sun.rotation_mode = "QUATERNION"
    sun.rotation_quaternion = toward_sun.to_track_quat("Z", "Y")
    # Cycles' sun strength is irradiance in W/m^2 on a surface facing it.
    strength = max(irradiance_w_m2)
    sun.data.energy = strength
    sun.data.color = [c / strength for c in irradiance_w_m2]


def setup_compositor(scene, out_dir):
    """Render Layers -> (DiffDir x DiffCol -> slot 0, Combined -> slot 1) into
    float32 RGB EXRs; the slot paths are set per render."""
    scene.use_nodes = True
    tree = scene.node_tree
    tree.nodes.clear()
    layers = tree.nodes.new("CompositorNodeRLayers")
    multiply = tree.nodes.new("CompositorNodeMixRGB")
    multiply.blend_type = "MULTIPLY"
    multiply.use_clamp = False
    multiply.inputs[0].default_value = 1.0
    tree.links.new(layers.outputs["DiffDir"], multiply.inputs[1])
    tree.links.new(layers.outputs["DiffCol"], multiply.inputs[2])
    files = tree.nodes.new("CompositorNodeOutputFile")
    files.base_path = out_dir
    files.format.file_format = "OPEN_EXR"
    files.format.color_depth = "32"
    files.format.color_mode = "RGB"
    files.format.exr_codec = "ZIP"
    files.file_slots.clear()
    files.file_slots.new("direct")
    files.file_slots.new("gi")
    tree.links.new(multiply.outputs[0], files.inputs[0])
    tree.links.new(layers.outputs["Image"], files.inputs[1])
    composite = tree.nodes.new("CompositorNodeComposite")
    tree.links.new(layers.outputs["Image"], composite.inputs["Image"])
    return files


# ---------------------------------------------------------------- output

class Renderer:
    def __init__(self, scene, settings, out_dir, files_node):
        self.scene = scene
        self.settings = settings
        self.out_dir = out_dir
        self.files = files_node
        self.tag = f".tmp-{temporaries.owner()}"

    def render_slots(self):
        """Renders once; returns the temporary (direct, gi) files written by
        the compositor's file output."""
        direct_prefix = os.path.join("direct", f"{self.tag}-direct-")
        gi_prefix = os.path.join("gi", f"{self.tag}-gi-")
        self.files.file_slots[0].path = direct_prefix
        self.files.file_slots[1].path = gi_prefix
        bpy.ops.render.render(write_still=False)
        written = []
        for prefix in (direct_prefix, gi_prefix):
            matches = glob.glob(os.path.join(self.out_dir, glob.escape(prefix) + "*.exr"))
            if len(matches) != 1:
                raise RenderError(f"Blender's compositor did not write {prefix}*.exr in {self.out_dir}")
            written.append(matches[0])
        return written


# Per frame, two independent half-sample renders (docs/import.md,
# "Noise"): frames are decorrelated from each other, and the half
# difference of the two is an image of the frame's own noise.
SEEDS_PER_BAKE_SEED = 100000  # more than any day's frames (1440 at 1 min)


def frame_seeds(frame_index, bake_seed):
    """The two Cycles seeds of frame frame_index: distinct for every frame and
    for every --seed, so no two renders of a day share a noise pattern."""
    first = 2 * (bake_seed * SEEDS_PER_BAKE_SEED + frame_index) + 1
    return first, first + 1


def sky_seed(bake_seed):
    """The Cycles seed of a bake's sky image: the first seed of a frame index
    no day reaches (SEEDS_PER_BAKE_SEED - 1), so like no frame's, and never
    seed 0, blender_reference.py's default: a reference rendered with the
    sky's own noise pattern would share the bake's sky noise and flatter
    every comparison with it (docs/runtime.md, "The sky's seed")."""
    return frame_seeds(SEEDS_PER_BAKE_SEED - 1, bake_seed)[0]


def half_samples(samples):
    """Samples of each of a frame's two renders: their mean has 2 x this many,
    `samples` itself when it is even."""
    return max(1, (samples + 1) // 2)


def render_direct_gi(renderer, two_renders):
    """One render of the sun as aimed: (direct, gi) float arrays H x W x 3.
    With two_renders (the measurement in docs/bake-blender.md), direct comes
    from a render with no bounces and gi from a second, full one."""
    scene = renderer.scene
    if two_renders:
        scene.render.use_persistent_data = False
        scene.cycles.max_bounces = 0
        slots = renderer.render_slots()
        direct = blender_exr.read_rgb(slots[1])
        for path in slots:
            os.remove(path)
        scene.cycles.max_bounces = renderer.settings["bounces"]
    slots = renderer.render_slots()
    if not two_renders:
        direct = blender_exr.read_rgb(slots[0])
    gi = blender_exr.read_rgb(slots[1])
    for path in slots:
        os.remove(path)
    return direct, gi


def render_frames(renderer, sun, world_background, frames, two_renders, bake_seed):
    """direct/NNNN.exr and gi/NNNN.exr = the means of two half-sample renders
    a and b, noise/NNNN.exr = (I_a - I_b) / 2 with I = gi - direct: the same
    statistics as one render at full samples and an image whose standard
    deviation is the mean's own noise. Night frames get black images, noise
    included, without a render."""
    scene = renderer.scene
    world_background.inputs["Strength"].default_value = 0.0  # sky off
    scene.world.cycles.sampling_method = "NONE"
    sun.hide_render = False
    full_samples = scene.cycles.samples
    scene.cycles.samples = half_samples(renderer.settings["samples"])
    timings = []
    for frame in frames:
        name = f"{frame['index']:04d}.exr"
        paths = {sub: os.path.join(renderer.out_dir, sub, name) for sub in ("direct", "gi", "noise")}
        start = time.monotonic()
        if max(frame["sun_irradiance"]) <= 0.0:
            # Night: no sun, and no indirect light from it either.
            black = numpy.zeros((renderer.settings["height"], renderer.settings["width"], 3),
                                dtype=numpy.float32)
            images = {"direct": black, "gi": black, "noise": black}
        else:
            aim_sun(sun, frame["sun_direction"], frame["sun_irradiance"])
            renders = []
            for seed in frame_seeds(frame["index"], bake_seed):
                scene.cycles.seed = seed
                renders.append(render_direct_gi(renderer, two_renders))
            (direct_a, gi_a), (direct_b, gi_b) = renders
            images = {"direct": 0.5 * (direct_a + direct_b),
                      "gi": 0.5 * (gi_a + gi_b),
                      "noise": 0.5 * ((gi_a - direct_a) - (gi_b - direct_b))}
        for sub in ("direct", "gi", "noise"):
            blender_exr.write_rgb(paths[sub], images[sub])
        seconds = time.monotonic() - start
        timings.append(seconds)
        print(f"sunlapse: done frame {frame['index']} direct+gi {seconds:.2f}", flush=True)
    scene.cycles.samples = full_samples
    scene.cycles.seed = bake_seed
    return timings


def render_sky(renderer, sun, world_background, sky_irradiance):
    # The scene holds the bake's seed here (main, render_frames restore it).
    bake_seed = renderer.scene.cycles.seed
    renderer.scene.cycles.seed = sky_seed(bake_seed)
    try:
        with blender_sky.sky_only(renderer.scene, sun, world_background, sky_irradiance,
                                  renderer.settings["sky_samples"]):
            start = time.monotonic()
            direct_slot, gi_slot = renderer.render_slots()
            os.remove(direct_slot)
            os.replace(gi_slot, os.path.join(renderer.out_dir, "sky.exr"))
            seconds = time.monotonic() - start
            print(f"sunlapse: done sky {seconds:.2f}", flush=True)
    finally:
        renderer.scene.cycles.seed = bake_seed


# Samples of the feature images: Normal and DiffCol are first-hit passes
# without Monte Carlo noise of their own, so the samples only anti-alias them
# (16 is the tests' bake samples; the pixel filter is what matters at edges).
FEATURE_SAMPLES = 16
FEATURE_FILES = {"normal": "features_normal.exr", "albedo": "features_albedo.exr"}


def render_features(renderer):
    """DIR/features_normal.exr and DIR/features_albedo.exr (module docstring):
    one render with the compositor's two file slots fed Normal and DiffCol
    instead of the direct and GI light, then the frames' wiring is restored."""
    scene = renderer.scene
    view_layer = scene.view_layers[0]
    tree = scene.node_tree
    layers = next(n for n in tree.nodes if n.type == "R_LAYERS")
    saved = [(link.from_socket, link.to_socket) for link in tree.links
             if link.to_node == renderer.files]
    view_layer.use_pass_normal = True
    samples, bounces = scene.cycles.samples, scene.cycles.max_bounces
    scene.cycles.samples = FEATURE_SAMPLES
    scene.cycles.max_bounces = 0  # first hits only: no light transport needed
    for link in [l for l in tree.links if l.to_node == renderer.files]:
        tree.links.remove(link)
    tree.links.new(layers.outputs["Normal"], renderer.files.inputs[0])
    tree.links.new(layers.outputs["DiffCol"], renderer.files.inputs[1])
    try:
        start = time.monotonic()
        normal_slot, albedo_slot = renderer.render_slots()
        os.replace(normal_slot, os.path.join(renderer.out_dir, FEATURE_FILES["normal"]))
        os.replace(albedo_slot, os.path.join(renderer.out_dir, FEATURE_FILES["albedo"]))
        print(f"sunlapse: done features {time.monotonic() - start:.2f}", flush=True)
    finally:
        for link in [l for l in tree.links if l.to_node == renderer.files]:
            tree.links.remove(link)
        for from_socket, to_socket in saved:
            tree.links.new(from_socket, to_socket)
        scene.cycles.samples, scene.cycles.max_bounces = samples, bounces
        view_layer.use_pass_normal = False


def add_features_to_manifest(path):
    """--features-only: the manifest gains "features" (written to a temporary
    and renamed, as the C++ side writes it)."""
    with open(path) as f:
        manifest = json.load(f)
    manifest["features"] = dict(FEATURE_FILES)
    temporary = os.path.join(os.path.dirname(os.path.abspath(path)),
                             f".tmp-{temporaries.owner()}-manifest.json")
    with open(temporary, "w") as f:
        json.dump(manifest, f, indent=2)
    os.replace(temporary, path)


def remove_temporaries(out_dir, only_own=False):
    """Removes this script's temporaries (`.tmp-HOST-PID-direct-*`, `-gi-*`,
    `-write.exr` in direct/, gi/ and noise/) left by this process (only_own)
    or by processes of this machine that no longer run (a render killed
    mid-frame). A live process's files are its own business, and so are
    another machine's on a shared folder (temporaries.py)."""
    own = temporaries.owner()
    for sub in OUTPUT_FOLDERS:
        for path in glob.glob(os.path.join(out_dir, sub, ".tmp-*")):
            match = TEMPORARY_NAME.fullmatch(os.path.basename(path))
            if not match:
                continue
            writer = match.group(1)
            if writer == own if only_own else temporaries.is_stale(writer):
                try:
                    os.remove(path)
                except OSError:
                    pass


def manifest_is_atlas(path):
    """Whether the manifest's mode is "atlas"; False when it cannot be read
    (read_manifest then says what is wrong with it)."""
    try:
        with open(path) as f:
            return json.load(f).get("mode") == "atlas"
    except (OSError, ValueError, AttributeError):
        return False


def main():
    startup_seconds = process_age_seconds()
    args = parse_args()
    # Atlas mode bakes lightmap textures, not camera renders (docs/atlas.md).
    if manifest_is_atlas(args.manifest):
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        import blender_atlas
        blender_atlas.main(sys.modules[__name__], args, startup_seconds)
        return
    if args.prepare_atlas:
        raise RenderError(f"{args.manifest}: --prepare-atlas: the manifest's mode is not atlas")
    out_dir = os.path.abspath(args.out)
    settings, frames = read_manifest(args.manifest, args.frames, args.sky)
    scene_path = settings["scene"]
    if not os.path.isabs(scene_path):
        scene_path = os.path.join(os.path.dirname(os.path.abspath(args.manifest)), scene_path)
    yfov = gltf_camera_yfov(scene_path, settings["camera"])
    for sub in OUTPUT_FOLDERS:
        os.makedirs(os.path.join(out_dir, sub), exist_ok=True)
    remove_temporaries(out_dir)
    # Cubemap mode renders every view as six faces stitched into a strip
    # (bake_scripts/blender_cubemap.py, docs/cubemap.md).
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import blender_cubemap
    blender_cubemap.install_if_cubemap(sys.modules[__name__], args.manifest, out_dir)

    import_start = time.monotonic()
    import_scene(scene_path)
    scene = bpy.context.scene
    setup_camera(scene, settings["camera"], yfov)
    make_materials_lambert()
    setup_render(scene, settings, args.threads)
    scene.cycles.seed = args.seed
    world_background = setup_world(scene)
    sun = setup_sun(scene)
    files = setup_compositor(scene, out_dir)
    import_seconds = time.monotonic() - import_start
    if startup_seconds is not None:
        print(f"sunlapse: blender start-up {startup_seconds:.2f}", flush=True)
    print(f"sunlapse: scene import {import_seconds:.2f}", flush=True)

    renderer = Renderer(scene, settings, out_dir, files)
    # Irradiance probes, when the manifest has a grid (docs/probes.md); baked
    # before the images so a frame reported done has its probe strips too.
    import blender_probes
    probes = blender_probes.ProbeBaker.from_manifest(args.manifest, out_dir, scene, settings["samples"])
    if args.features:
        if blender_cubemap.manifest_is_cubemap(args.manifest):
            raise RenderError(f"{args.manifest}: --features: screen features are for screen "
                              "bakes, this one is a cubemap")
        render_features(renderer)
        if args.features_only:
            add_features_to_manifest(args.manifest)
            return
    if args.sky:
        render_sky(renderer, sun, world_background, settings["sky_irradiance"])
        if probes:
            probes.bake_sky(world_background, sun, settings["sky_irradiance"])
    if probes:
        probes.bake_frames(frames, sun, world_background, aim_sun)
    render_frames(renderer, sun, world_background, frames, args.two_renders, args.seed)


def cleanup_after_failure():
    args = [a for a in sys.argv[sys.argv.index("--") + 1:]] if "--" in sys.argv else []
    if "--out" in args and args.index("--out") + 1 < len(args):
        remove_temporaries(os.path.abspath(args[args.index("--out") + 1]), only_own=True)


# Blender runs a -P script as __main__; blender_reference.py imports this
# file as a module for its scene set-up and must not start a bake.
if __name__ == "__main__":
    run_script(main, "blender_render", on_failure=cleanup_after_failure)
