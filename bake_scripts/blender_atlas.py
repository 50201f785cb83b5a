"""The atlas (free camera) mode's Blender side: lightmap UVs and Cycles' texture bake.

blender_render.py hands a manifest whose `mode` is "atlas" to main() here, with
the same command line as a screen bake (so `sunlapse bake`, resume and the
farm work unchanged):

    blender -b --factory-startup -noaudio -P bake_scripts/blender_render.py -- \
        --manifest DIR/manifest.json --out DIR [--frames 0,1,2] [--sky] [--threads N] \
        [--prepare-atlas]

1. The atlas scene, DIR/<atlas_scene> (the manifest's `atlas_scene`, normally
   scene_atlas.glb), made once per bake folder before any frame (by
   `--prepare-atlas`, which `sunlapse bake` runs first; every frame process
   also makes it when it is missing, under an flock on DIR/.atlas-prepare.lock,
   so parallel jobs and farm nodes make it once and all bake the same UVs):
   - when every mesh of the scene already has TEXCOORD_1 and the scene is a
     .glb, the file itself, byte for byte (its lightmap UVs are the user's);
   - otherwise Blender generates the lightmap UVs (charts, density, padding:
     generate_lightmap_uvs) and writes the scene with both UV sets, materials
     and cameras kept, through Blender's glTF exporter.
   It is written through a temporary and a rename, and never rewritten while
   it exists: a resumed bake bakes the UVs its finished frames were baked with.
2. Per frame, Cycles' object bake of every mesh into ONE atlas image per pass:
   type DIFFUSE without COLOR, i.e. radiance per unit albedo (E / pi for the
   irradiance E), pass DIRECT into DIR/direct/NNNN.exr and DIRECT+INDIRECT
   into DIR/gi/NNNN.exr (each the mean of two half-sample bakes, whose
   half difference is DIR/noise/NNNN.exr, as for camera renders); once, with --sky, the sky alone (sun off, the
   uniform sky at scale 1, DIRECT+INDIRECT) into DIR/sky.exr, and after the
   process's frames the sky-only background as a cubemap,
   DIR/sky_environment.exr (blender_sky_environment.py). Texel (x, y)
   holds TEXCOORD_1 (u, v) = ((x + 0.5) / W, (y + 0.5) / H), row 0 at the
   top. Each chart is dilated CHART_PADDING_TEXELS beyond its edges (bake
   margin, EXTEND). Night frames are black without a bake. The sky bakes at
   the manifest's sky_samples (spec render.sky_samples; absent: samples).
3. When the manifest has a probes grid, the irradiance probes
   (blender_probes.py) exactly as camera bakes bake them: DIR/probes/sky.exr
   with the sky, DIR/probes/indirect/NNNN.exr before each frame's atlas.

Lights, the sun, the world and the Lambert materials are blender_render.py's
own functions (passed in as `render`), so an atlas texel and a screen pixel
see the same scene. docs/atlas.md has the contract and the measurements.
"""

import fcntl
import json
import math
import os
import shutil
import struct
import time

import bmesh
import bpy
import numpy
from bpy_extras import bmesh_utils

import blender_exr
import blender_sky
import blender_sky_environment
import temporaries

DEFAULT_ATLAS_SCENE = "scene_atlas.glb"
# Texels of dilated margin around every chart (so 2x this between two charts):
# bilinear filtering reads one texel beyond a chart's edge and mip level L
# averages 2^L texels, so 4 keeps levels 0-2 inside a chart's own light.
CHART_PADDING_TEXELS = 4
# Cycles' bake fills only texels whose centre lies on a triangle; a chart
# narrower than this (a 5 cm table leg at a few texels per metre) is
# stretched to it so it owns texels of its own light, not a neighbour's.
MIN_CHART_TEXELS = 3
# Faces whose normals differ by less than this share a chart (Blender's
# Smart UV Project); 66 degrees is Blender's default and keeps boxes' faces apart.
CHART_ANGLE_LIMIT_DEG = 66.0

render = None  # the blender_render module that called main()


def fail(message):
    raise render.RenderError(message)


# ---------------------------------------------------------------- manifest

def read_atlas_settings(manifest_path):
    """The manifest's atlas keys: atlas_scene (relative to the bake folder)
    and atlas_texels_per_meter (None when the spec gave none)."""
    with open(manifest_path) as f:
        manifest = json.load(f)
    atlas_scene = manifest.get("atlas_scene") or DEFAULT_ATLAS_SCENE
    if not isinstance(atlas_scene, str) or os.path.isabs(atlas_scene) or ".." in atlas_scene:
        fail(f"{manifest_path}: key 'atlas_scene' must be a file name inside the bake folder, "
             f"got {atlas_scene!r}")
    texels = manifest.get("atlas_texels_per_meter")
    if texels is not None and (isinstance(texels, bool) or not isinstance(texels, (int, float))
                               or not texels > 0):
        fail(f"{manifest_path}: key 'atlas_texels_per_meter' must be a positive number, got {texels!r}")
    return {"atlas_scene": atlas_scene, "texels_per_meter": texels}


def gltf_json(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] == b"glTF":
        length, kind = struct.unpack("<II", data[12:20])
        if kind != 0x4E4F534A:  # 'JSON'
            fail(f"{path}: not a glTF file: first chunk is not JSON")
        return json.loads(data[20:20 + length])
    return json.loads(data)


def meshes_without_uv1(gltf):
    """Names of the glTF meshes with a primitive that has no TEXCOORD_1."""
    missing = []
    for i, mesh in enumerate(gltf.get("meshes", [])):
        if any("TEXCOORD_1" not in p.get("attributes", {}) for p in mesh.get("primitives", [])):
            missing.append(mesh.get("name", f"mesh {i}"))
    return missing


# ---------------------------------------------------------------- lightmap UVs

def mesh_objects():
    return sorted((o for o in bpy.data.objects if o.type == "MESH"), key=lambda o: o.name)


def shelf_pack(sizes, width, height):
    """Places rectangles (w, h in whole texels) on shelves, tallest first:
    returns their bottom-left corners, or None when they do not fit in
    width x height. Deterministic: ties keep the input order."""
    order = sorted(range(len(sizes)), key=lambda i: (-sizes[i][1], -sizes[i][0], i))
    corners = [None] * len(sizes)
    x = y = shelf_height = 0
    for i in order:
        w, h = sizes[i]
        if w > width:
            return None
        if x + w > width:
            y += shelf_height
            x = shelf_height = 0
        if y + h > height:
            return None
        corners[i] = (x, y)
        x += w
        shelf_height = max(shelf_height, h)
    return corners


class Chart:
    """One UV island: its faces and loops, its world area (m^2), and its UVs
    in metres of the surface (uniform density 1 texel per metre)."""

    def __init__(self, obj, bm, faces, uv_layer):
        self.obj, self.bm, self.faces = obj, bm, faces
        world = obj.matrix_world
        area_m2 = 0.0
        for face in faces:
            corners = [world @ v.co for v in face.verts]
            for k in range(1, len(corners) - 1):
                area_m2 += (corners[k] - corners[0]).cross(corners[k + 1] - corners[0]).length / 2
        self.loops = [loop for face in faces for loop in face.loops]
        uvs = numpy.array([loop[uv_layer].uv[:] for loop in self.loops], dtype=numpy.float64)
        uv_area = 0.0
        for face in faces:
            p = [loop[uv_layer].uv for loop in face.loops]
            for k in range(1, len(p) - 1):
                uv_area += abs((p[k] - p[0]).cross(p[k + 1] - p[0])) / 2
        self.area_m2 = area_m2
        # Smart UV Project is an orthographic projection per chart: one scale
        # takes its UVs to metres.
        scale = math.sqrt(area_m2 / uv_area) if uv_area > 0 and area_m2 > 0 else 0.0
        self.uv_m = (uvs - uvs.min(axis=0)) * scale
        extent = self.uv_m.max(axis=0)
        # Long side along u packs shelves tighter.
        if extent[1] > extent[0]:
            self.uv_m = self.uv_m[:, ::-1].copy()
            self.uv_m[:, 0] = extent[1] - self.uv_m[:, 0]
        self.extent_m = self.uv_m.max(axis=0)

    def texel_size(self, texels_per_meter):
        """Width and height in texels at a density: the chart itself, at least
        MIN_CHART_TEXELS wide each way."""
        return [max(MIN_CHART_TEXELS, e * texels_per_meter) for e in self.extent_m]

    def rect(self, texels_per_meter):
        return tuple(math.ceil(s) + 2 * CHART_PADDING_TEXELS for s in self.texel_size(texels_per_meter))


def pack_charts(charts, texels_per_meter, width, height):
    return shelf_pack([c.rect(texels_per_meter) for c in charts], width, height)


def densest_fit(charts, width, height, upper):
    """The largest density (texels per metre, to 1%) at which the charts fit."""
    lo, hi = 0.0, upper
    for _ in range(40):
        mid = (lo + hi) / 2
        if pack_charts(charts, mid, width, height) is not None:
            lo = mid
        else:
            hi = mid
        if hi - lo < 0.01 * max(lo, 1e-6):
            break
    return lo


def generate_lightmap_uvs(texels_per_meter, width, height, scene_name):
    """Gives every mesh a second UV map (TEXCOORD_1 on export): charts from
    Smart UV Project, each scaled to texels_per_meter (at least
    MIN_CHART_TEXELS across), CHART_PADDING_TEXELS of margin around each,
    shelf-packed at whole-texel offsets into one width x height atlas. A mesh
    without a first UV map gets a copy of the lightmap as its TEXCOORD_0 (it
    has no texture to need one), so the lightmap is the second set."""
    objects = mesh_objects()
    if not objects:
        fail(f"{scene_name}: no meshes to bake into an atlas")
    for obj in objects:
        # glTF instancing shares one mesh between nodes; each instance needs
        # its own place in the atlas.
        if obj.data.users > 1:
            obj.data = obj.data.copy()
        mesh = obj.data
        mesh["sunlapse_had_uv0"] = len(mesh.uv_layers) > 0
        while len(mesh.uv_layers) < 2:
            mesh.uv_layers.new(name="UVMap" if len(mesh.uv_layers) == 0 else "Lightmap")
        mesh.uv_layers.active_index = 1
    bpy.ops.object.select_all(action="DESELECT")
    for obj in objects:
        obj.select_set(True)
    bpy.context.view_layer.objects.active = objects[0]
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    bpy.ops.uv.smart_project(angle_limit=math.radians(CHART_ANGLE_LIMIT_DEG), island_margin=0.0,
                             area_weight=0.0, correct_aspect=True, scale_to_bounds=False)
    bpy.ops.object.mode_set(mode="OBJECT")

    charts, meshes = [], []
    for obj in objects:
        bm = bmesh.new()
        bm.from_mesh(obj.data)
        layer = bm.loops.layers.uv[1]
        meshes.append((obj, bm, layer))
        for faces in bmesh_utils.bmesh_linked_uv_islands(bm, layer):
            charts.append(Chart(obj, bm, faces, layer))
    area_m2 = sum(c.area_m2 for c in charts)
    corners = pack_charts(charts, texels_per_meter, width, height)
    if corners is None:
        fits = densest_fit(charts, width, height, texels_per_meter)
        if pack_charts(charts, 0.0, width, height) is None:
            # Even at no density each chart keeps its least size and padding.
            fail(f"atlas: the {len(charts)} charts of {scene_name} do not fit a {width}x{height} "
                 f"atlas at any density: each takes at least {MIN_CHART_TEXELS} texels across and "
                 f"{CHART_PADDING_TEXELS} of padding; give the atlas more texels (image.width, "
                 f"image.height)")
        side = math.ceil(math.sqrt(sum(w * h for w, h in (c.rect(texels_per_meter) for c in charts))))
        fail(f"atlas.texels_per_meter: the {len(charts)} charts of {scene_name} ({area_m2:.1f} m^2) "
             f"do not fit a {width}x{height} atlas at {texels_per_meter:g} texels per metre with "
             f"{CHART_PADDING_TEXELS} texels of padding; at most {fits:.3g} texels per metre fit "
             f"(with their padding the charts cover about {side}x{side} texels at {texels_per_meter:g})")
    used = 0
    for chart, (x, y) in zip(charts, corners):
        size = chart.texel_size(texels_per_meter)
        stretch = [size[k] / (chart.extent_m[k] * texels_per_meter) if chart.extent_m[k] > 0 else 0.0
                   for k in range(2)]
        layer = chart.bm.loops.layers.uv[1]
        for loop, uv in zip(chart.loops, chart.uv_m):
            texel_u = x + CHART_PADDING_TEXELS + uv[0] * texels_per_meter * stretch[0]
            texel_v = y + CHART_PADDING_TEXELS + uv[1] * texels_per_meter * stretch[1]
            loop[layer].uv = (texel_u / width, texel_v / height)
        w, h = chart.rect(texels_per_meter)
        used += w * h
    for obj, bm, layer in meshes:
        if not obj.data["sunlapse_had_uv0"]:
            first = bm.loops.layers.uv[0]
            for face in bm.faces:
                for loop in face.loops:
                    loop[first].uv = loop[layer].uv
        bm.to_mesh(obj.data)
        bm.free()
        del obj.data["sunlapse_had_uv0"]
    print(f"sunlapse: atlas charts {len(charts)}, {area_m2:.1f} m^2 at {texels_per_meter:g} texels/m, "
          f"{100.0 * used / (width * height):.0f}% of {width}x{height} "
          f"(at most {densest_fit(charts, width, height, 4 * texels_per_meter + 64):.3g} texels/m fit)",
          flush=True)


def export_scene(path):
    # The exporter names the file itself when the extension is not .glb.
    result = bpy.ops.export_scene.gltf(
        filepath=path, check_existing=False, export_format="GLB", use_selection=False,
        export_texcoords=True, export_normals=True, export_materials="EXPORT",
        export_cameras=True, export_lights=False, export_yup=True, export_apply=False,
        export_animations=False, export_extras=False)
    if "FINISHED" not in result or not os.path.isfile(path):
        fail(f"{path}: Blender's glTF exporter did not write the atlas scene")


def keep_cameras(written_path, original_path):
    """Puts the original cameras' projection back into the written GLB: the
    exporter recomputes yfov from Blender's sensor and the render size, and the
    runtime should see the camera the user made."""
    original = {}
    source = gltf_json(original_path)
    for node in source.get("nodes", []):
        if "camera" in node and "name" in node:
            original[node["name"]] = source["cameras"][node["camera"]]
    with open(written_path, "rb") as f:
        data = f.read()
    length = struct.unpack("<I", data[12:16])[0]
    gltf = json.loads(data[20:20 + length])
    changed = False
    for node in gltf.get("nodes", []):
        if "camera" in node and node.get("name") in original:
            gltf["cameras"][node["camera"]] = original[node["name"]]
            changed = True
    if not changed:
        return
    text = json.dumps(gltf, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)  # GLB chunks are 4-byte aligned; JSON pads with spaces
    rest = data[20 + length:]
    total = 12 + 8 + len(text) + len(rest)
    with open(written_path, "wb") as f:
        f.write(data[:8] + struct.pack("<I", total) + struct.pack("<II", len(text), 0x4E4F534A) + text + rest)


def prepare_atlas_scene(scene_path, out_dir, atlas, settings):
    """Makes DIR/<atlas_scene> unless it exists (see the module's notes).
    Returns 'kept', 'copied' or 'generated'."""
    target = os.path.join(out_dir, atlas["atlas_scene"])
    if os.path.isfile(target):
        return "kept"
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, ".atlas-prepare.lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes, or the process dies
        if os.path.isfile(target):
            return "kept"  # another process made it while we waited
        temporary = os.path.join(out_dir, f".tmp-{temporaries.owner()}-{atlas['atlas_scene']}")
        if not temporary.endswith(".glb"):
            temporary += ".glb"

        def write(temporary):
            missing = meshes_without_uv1(gltf_json(scene_path))
            if not missing and scene_path.lower().endswith(".glb"):
                shutil.copyfile(scene_path, temporary)
                return "copied"
            render.import_scene(scene_path)
            if missing:
                texels = atlas["texels_per_meter"]
                if texels is None:
                    fail(f"{scene_path}: mesh '{missing[0]}' has no TEXCOORD_1 and the spec "
                         "gives no atlas.texels_per_meter to generate lightmap UVs at")
                generate_lightmap_uvs(texels, settings["width"], settings["height"], scene_path)
            export_scene(temporary)
            keep_cameras(temporary, scene_path)
            return "generated" if missing else "converted"

        return blender_exr.write_through(temporary, target, write)


# ---------------------------------------------------------------- bake

class AtlasBaker:
    """One float image that every mesh's material bakes into (its active
    Image Texture node, unconnected, so shading is unchanged), baked through
    each mesh's UV map 1 = TEXCOORD_1."""

    def __init__(self, scene, settings, atlas_path):
        self.scene = scene
        self.width, self.height = settings["width"], settings["height"]
        self.objects = mesh_objects()
        if not self.objects:
            fail(f"{atlas_path}: no meshes to bake")
        for obj in self.objects:
            if len(obj.data.uv_layers) < 2:
                fail(f"{atlas_path}: mesh '{obj.name}' has no TEXCOORD_1 (lightmap UVs)")
        # Blender bakes selected objects one at a time, each paying Cycles'
        # set-up (~0.1 s); one joined object is one bake. Joining moves no
        # vertex and keeps every material and both UV maps (matched by name:
        # the glTF importer names them alike on every mesh).
        bpy.ops.object.select_all(action="DESELECT")
        for obj in self.objects:
            obj.select_set(True)
        bpy.context.view_layer.objects.active = self.objects[0]
        if len(self.objects) > 1:
            bpy.ops.object.join()
        self.objects = mesh_objects()
        for obj in self.objects:
            if len(obj.data.uv_layers) != 2:
                fail(f"{atlas_path}: the meshes' UV maps do not match by name "
                     f"({[layer.name for layer in obj.data.uv_layers]}); cannot bake one atlas")
            obj.data.uv_layers.active_index = 1  # the bake writes through the active UV map
        self.image = bpy.data.images.new("sunlapse_atlas", self.width, self.height, alpha=False,
                                         float_buffer=True)
        self.image.colorspace_settings.is_data = True  # values, not colours
        for material in {m for o in self.objects for m in o.data.materials if m is not None}:
            node = material.node_tree.nodes.new("ShaderNodeTexImage")
            node.image = self.image
            node.interpolation = "Closest"
            material.node_tree.nodes.active = node
        self.select()
        bake = scene.render.bake
        bake.margin = CHART_PADDING_TEXELS
        bake.margin_type = "EXTEND"
        bake.use_clear = False

    def select(self):
        """Selects exactly the baked meshes: Blender bakes the selection, and
        the probes' bake (blender_probes.py) selects its own spheres."""
        bpy.ops.object.select_all(action="DESELECT")
        for obj in self.objects:
            obj.select_set(True)
        bpy.context.view_layer.objects.active = self.objects[0]

    def bake(self, passes):
        """Bakes DIFFUSE light (no colour) of the given passes; the atlas as
        float32 H x W x 3, row 0 at the top."""
        self.select()
        zero = numpy.zeros(self.width * self.height * 4, dtype=numpy.float32)
        zero[3::4] = 1.0
        self.image.pixels.foreach_set(zero)  # texels no chart covers stay black
        result = bpy.ops.object.bake(type="DIFFUSE", pass_filter=set(passes), target="IMAGE_TEXTURES",
                                     margin=CHART_PADDING_TEXELS, margin_type="EXTEND", use_clear=False,
                                     use_selected_to_active=False, save_mode="INTERNAL")
        if "FINISHED" not in result:
            fail(f"Cycles' bake failed ({sorted(passes)})")
        pixels = numpy.empty(self.width * self.height * 4, dtype=numpy.float32)
        self.image.pixels.foreach_get(pixels)
        # Blender's buffer starts at the bottom row; the atlas's row 0 is the top.
        return numpy.ascontiguousarray(pixels.reshape(self.height, self.width, 4)[::-1, :, :3])


def bake_frames(baker, sun, world_background, frames, out_dir, bake_seed):
    """As blender_render.render_frames does for camera renders: each sunlit
    frame baked twice, a and b, at half the samples with the frame's own two
    seeds; direct and gi are their means and noise/NNNN.exr is
    (I_a - I_b) / 2 with I = gi - direct. Within one seed the DIRECT and
    DIRECT+INDIRECT bakes share their samples, so each I is the indirect
    light of the same paths."""
    scene = baker.scene
    world_background.inputs["Strength"].default_value = 0.0  # sky off
    scene.world.cycles.sampling_method = "NONE"
    sun.hide_render = False
    full_samples = scene.cycles.samples
    scene.cycles.samples = render.half_samples(full_samples)
    for frame in frames:
        name = f"{frame['index']:04d}.exr"
        start = time.monotonic()
        if max(frame["sun_irradiance"]) <= 0.0:
            # Night: no sun, and no indirect light from it either.
            black = numpy.zeros((baker.height, baker.width, 3), dtype=numpy.float32)
            images = {"direct": black, "gi": black, "noise": black}
        else:
            render.aim_sun(sun, frame["sun_direction"], frame["sun_irradiance"])
            bakes = []
            for seed in render.frame_seeds(frame["index"], bake_seed):
                scene.cycles.seed = seed
                bakes.append((baker.bake({"DIRECT"}), baker.bake({"DIRECT", "INDIRECT"})))
            (direct_a, gi_a), (direct_b, gi_b) = bakes
            images = {"direct": 0.5 * (direct_a + direct_b),
                      "gi": 0.5 * (gi_a + gi_b),
                      "noise": 0.5 * ((gi_a - direct_a) - (gi_b - direct_b))}
        for sub in ("direct", "gi", "noise"):
            blender_exr.write_rgb(os.path.join(out_dir, sub, name), images[sub])
        seconds = time.monotonic() - start
        print(f"sunlapse: done frame {frame['index']} direct+gi {seconds:.2f}", flush=True)
    scene.cycles.samples = full_samples
    scene.cycles.seed = bake_seed


def bake_sky(baker, sun, world_background, sky_irradiance, sky_samples, out_dir):
    # The bake's sky (blender_sky.py), at the manifest's sky_samples (the one
    # sky image of a bake).
    with blender_sky.sky_only(baker.scene, sun, world_background, sky_irradiance, sky_samples):
        start = time.monotonic()
        blender_exr.write_rgb(os.path.join(out_dir, "sky.exr"), baker.bake({"DIRECT", "INDIRECT"}))
        print(f"sunlapse: done sky {time.monotonic() - start:.2f}", flush=True)


def main(render_module, args, startup_seconds):
    """The atlas bake for blender_render.py's parsed arguments."""
    global render
    render = render_module
    out_dir = os.path.abspath(args.out)
    settings, frames = render.read_manifest(args.manifest, args.frames, args.sky)
    atlas = read_atlas_settings(args.manifest)
    scene_path = settings["scene"]
    if not os.path.isabs(scene_path):
        scene_path = os.path.join(os.path.dirname(os.path.abspath(args.manifest)), scene_path)
    if not os.path.isfile(scene_path):
        fail(f"{scene_path}: cannot read scene: no such file")
    if startup_seconds is not None:
        print(f"sunlapse: blender start-up {startup_seconds:.2f}", flush=True)
    start = time.monotonic()
    how = prepare_atlas_scene(scene_path, out_dir, atlas, settings)
    print(f"sunlapse: atlas scene {how} {time.monotonic() - start:.2f}", flush=True)
    if not frames and not args.sky:
        return
    for sub in ("direct", "gi", "noise"):
        os.makedirs(os.path.join(out_dir, sub), exist_ok=True)
    render.remove_temporaries(out_dir)

    import_start = time.monotonic()
    atlas_path = os.path.join(out_dir, atlas["atlas_scene"])
    render.import_scene(atlas_path)
    scene = bpy.context.scene
    render.make_materials_lambert()
    render.setup_render(scene, settings, args.threads)
    scene.cycles.seed = args.seed
    world_background = render.setup_world(scene)
    sun = render.setup_sun(scene)
    baker = AtlasBaker(scene, settings, atlas_path)
    # Irradiance probes when the manifest has a grid (docs/probes.md), as for
    # camera bakes: made after the atlas's join (the spheres are a mesh of
    # their own, hidden from every bake but theirs), baked before a frame's
    # atlas so a frame reported done has its probe strips too.
    import blender_probes
    probes = blender_probes.ProbeBaker.from_manifest(args.manifest, out_dir, scene, settings["samples"])
    print(f"sunlapse: scene import {time.monotonic() - import_start:.2f}", flush=True)
    if args.sky:
        # Manifests from before render.sky_samples bake the sky at the frames' samples.
        bake_sky(baker, sun, world_background, settings["sky_irradiance"],
                 settings.get("sky_samples", settings["samples"]), out_dir)
        if probes:
            probes.bake_sky(world_background, sun, settings["sky_irradiance"])
    if probes:
        probes.bake_frames(frames, sun, world_background, render.aim_sun)
    bake_frames(baker, sun, world_background, frames, out_dir, args.seed)
    if args.sky:
        # The sky-only background (blender_sky_environment.py: what a free
        # camera sees where no surface is), last: a bake right after that
        # camera render, with the meshes hidden from it, baked nothing
        # (Blender 3.4, persistent data; measured: an all-black sky.exr).
        blender_sky_environment.render_environment(scene, sun, world_background,
                                                   settings["sky_irradiance"], out_dir)
