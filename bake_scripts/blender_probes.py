"""Bakes sunlapse's irradiance probes inside Blender (called by blender_render.py).

When the manifest has a top-level "probes" grid (docs/probes.md), every probe
becomes a small lat-long sphere, all of them one mesh "sunlapse_probes" with a
white Lambert material, and Cycles' DIFFUSE bake (lighting only, no COLOR)
gives per texel what a white Lambert surface with that normal reflects:
E(n) / pi for its irradiance E. Per frame, two bakes:

  DIR/probes/indirect/NNNN.exr  GI - direct: pass filter DIRECT+INDIRECT minus
                                pass filter DIRECT (the pass filter INDIRECT
                                alone bakes black in Blender 3.4.1, tried with
                                and without COLOR)
and with --sky, once, DIR/probes/sky.exr: DIRECT+INDIRECT under the sky at
scale 1 with the sun off (all the sky's light, as sky.exr holds).

Each file is a float32 RGB EXR of (8 x P) x 4 texels: probe p's tile in
columns [8p, 8p + 8), texel (x, y) (row 0 at the top) for the normal
d = (sin t cos f, cos t, sin t sin f) in glTF axes, t = pi (y + 0.5) / 4,
f = 2 pi (x + 0.5) / 8 (sunlapse/probes.h). The importer fits order-2
spherical harmonics to each tile.

The spheres must not change the scene: they are invisible to every ray type
but camera rays (Cycles bakes through camera-ray visibility: with it off the
bake is black), and hidden from renders except while their own bake runs, so
the screen images never see them.

Cost: the bake shades 32 texels per probe at the manifest's samples, the
images' own (docs/probes.md has the seconds per frame; 4x the samples cost
more than the frame's images). Prints `sunlapse: probes frame N SECONDS`.
"""

import json
import math
import os
import time

import blender_exr  # blender_render.py puts this folder on sys.path
import blender_sky
import bpy
import numpy
from mathutils import Vector

TILE_WIDTH = 8   # phi samples; sunlapse/probes.h kProbeTileWidth
TILE_HEIGHT = 4  # theta samples; kProbeTileHeight
SPHERE_RADIUS_M = 0.05
# The lat-long sphere's pole rows stop this short of the poles (radians): a
# row of coincident vertices makes degenerate triangles that the bake skips,
# leaving the top and bottom texels unbaked.
POLE_OFFSET_RAD = 0.02


class ProbeError(Exception):
    pass


def read_probe_grid(manifest_path):
    """The manifest's "probes" object, or None when it has none."""
    with open(manifest_path) as f:
        manifest = json.load(f)
    grid = manifest.get("probes")
    if grid is None:
        return None
    where = f"{manifest_path}: probes"
    try:
        origin = [float(v) for v in grid["origin"]]
        spacing = [float(v) for v in grid["spacing_m"]]
        counts = [int(v) for v in grid["counts"]]
        tile = [int(v) for v in grid["tile"]]
    except (KeyError, TypeError, ValueError) as error:
        raise ProbeError(f"{where}: needs origin, spacing_m, counts and tile ({error})")
    if len(origin) != 3 or len(spacing) != 3 or len(counts) != 3 or min(counts) < 1:
        raise ProbeError(f"{where}: origin, spacing_m and counts must have 3 values, counts >= 1")
    if tile != [TILE_WIDTH, TILE_HEIGHT]:
        raise ProbeError(f"{where}: tile {tile} is not this script's [{TILE_WIDTH}, {TILE_HEIGHT}]")
    positions = []
    for k in range(counts[2]):
        for j in range(counts[1]):
            for i in range(counts[0]):
                positions.append((origin[0] + i * spacing[0], origin[1] + j * spacing[1],
                                  origin[2] + k * spacing[2]))
    return positions


def write_strip(path, rgb):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    blender_exr.write_rgb(path, rgb)


def gltf_direction_to_blender(d):
    return Vector((d[0], -d[2], d[1]))


class ProbeBaker:
    def __init__(self, scene, positions, out_dir, samples):
        self.scene = scene
        self.out_dir = out_dir
        self.samples = samples
        self.count = len(positions)
        width = TILE_WIDTH * self.count
        self.image = bpy.data.images.new("sunlapse_probes", width, TILE_HEIGHT, alpha=False,
                                         float_buffer=True)
        self.image.colorspace_settings.name = "Non-Color"
        self.object = self._make_mesh(positions)
        self.object.data.materials.append(self._make_material())
        # Seen by camera rays only (the bake needs them); never shadowing,
        # reflecting or occluding anything, and out of the screen renders.
        for ray in ("visible_diffuse", "visible_glossy", "visible_transmission", "visible_shadow",
                    "visible_volume_scatter"):
            setattr(self.object, ray, False)
        self.object.visible_camera = True
        self.object.hide_render = True

    @classmethod
    def from_manifest(cls, manifest_path, out_dir, scene, samples):
        positions = read_probe_grid(manifest_path)
        if positions is None:
            return None
        return cls(scene, positions, out_dir, samples)

    def _make_mesh(self, positions):
        vertices, normals, faces, uvs = [], [], [], []
        columns = TILE_WIDTH * self.count
        for p, centre in enumerate(positions):
            c = gltf_direction_to_blender(centre)
            base = len(vertices)
            for j in range(TILE_HEIGHT + 1):
                theta = min(max(math.pi * j / TILE_HEIGHT, POLE_OFFSET_RAD), math.pi - POLE_OFFSET_RAD)
                for i in range(TILE_WIDTH + 1):
                    phi = 2 * math.pi * i / TILE_WIDTH
                    d = gltf_direction_to_blender((math.sin(theta) * math.cos(phi), math.cos(theta),
                                                   math.sin(theta) * math.sin(phi)))
                    vertices.append(c + SPHERE_RADIUS_M * d)
                    normals.append(d)
                    uvs.append(((p * TILE_WIDTH + i) / columns, 1.0 - j / TILE_HEIGHT))
            row = TILE_WIDTH + 1
            for j in range(TILE_HEIGHT):
                for i in range(TILE_WIDTH):
                    a = base + j * row + i
                    faces.append((a, a + 1, a + row + 1, a + row))  # outward
        mesh = bpy.data.meshes.new("sunlapse_probes")
        mesh.from_pydata([tuple(v) for v in vertices], [], faces)
        mesh.update()
        uv_layer = mesh.uv_layers.new(name="probe_tiles")
        for poly in mesh.polygons:
            poly.use_smooth = True
            for loop in poly.loop_indices:
                uv_layer.data[loop].uv = uvs[mesh.loops[loop].vertex_index]
        # The exact sphere normal at every vertex, also across the tile's
        # phi = 0 seam, where averaged face normals would lean to one side.
        mesh.use_auto_smooth = True
        mesh.normals_split_custom_set_from_vertices([tuple(n) for n in normals])
        obj = bpy.data.objects.new("sunlapse_probes", mesh)
        self.scene.collection.objects.link(obj)
        return obj

    def _make_material(self):
        material = bpy.data.materials.new("sunlapse_probe_white")
        material.use_nodes = True
        tree = material.node_tree
        tree.nodes.clear()
        output = tree.nodes.new("ShaderNodeOutputMaterial")
        diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
        diffuse.inputs["Color"].default_value = (1, 1, 1, 1)
        diffuse.inputs["Roughness"].default_value = 0.0  # Lambert
        tree.links.new(diffuse.outputs["BSDF"], output.inputs["Surface"])
        texture = tree.nodes.new("ShaderNodeTexImage")  # the bake's target
        texture.image = self.image
        tree.nodes.active = texture
        return material

    def _bake(self, pass_filter):
        """One DIFFUSE bake of every probe; returns the strip, row 0 at the top."""
        scene = self.scene
        saved_samples = scene.cycles.samples
        saved_persistent = scene.render.use_persistent_data
        scene.cycles.samples = self.samples
        # A bake reusing the renders' persistent data missed the sun and world
        # changes made since (the sky's strip baked after the sky render came
        # out black), so each bake syncs the scene afresh.
        scene.render.use_persistent_data = False
        self.object.hide_render = False
        try:
            for obj in bpy.context.view_layer.objects:
                obj.select_set(False)
            self.object.select_set(True)
            bpy.context.view_layer.objects.active = self.object
            bpy.ops.object.bake(type="DIFFUSE", pass_filter=pass_filter, margin=0, use_clear=True,
                                use_selected_to_active=False, target="IMAGE_TEXTURES")
        finally:
            self.object.hide_render = True
            scene.cycles.samples = saved_samples
            scene.render.use_persistent_data = saved_persistent
        pixels = numpy.array(self.image.pixels[:], dtype=numpy.float32)
        pixels = pixels.reshape(TILE_HEIGHT, TILE_WIDTH * self.count, 4)[::-1, :, :3]
        return numpy.ascontiguousarray(pixels)

    def _black(self):
        return numpy.zeros((TILE_HEIGHT, TILE_WIDTH * self.count, 3), dtype=numpy.float32)

    def bake_frames(self, frames, sun, world_background, aim_sun):
        """The indirect strip of every frame, lit as its images are: the sky
        off and aim_sun(sun, direction, irradiance) (blender_render.py's).
        Night frames are black."""
        world_background.inputs["Strength"].default_value = 0.0
        self.scene.world.cycles.sampling_method = "NONE"
        sun.hide_render = False
        for frame in frames:
            start = time.monotonic()
            name = f"{frame['index']:04d}.exr"
            path = os.path.join(self.out_dir, "probes", "indirect", name)
            if max(frame["sun_irradiance"]) <= 0.0:
                write_strip(path, self._black())
            else:
                aim_sun(sun, frame["sun_direction"], frame["sun_irradiance"])
                direct = self._bake({"DIRECT"})
                write_strip(path, self._bake({"DIRECT", "INDIRECT"}) - direct)
            print(f"sunlapse: probes frame {frame['index']} {time.monotonic() - start:.2f}", flush=True)

    def bake_sky(self, world_background, sun, sky_irradiance):
        """The sky's strip at scale 1: the same uniform sky as sky.exr, sun off
        (blender_sky.py), at the frames' samples."""
        start = time.monotonic()
        with blender_sky.sky_only(self.scene, sun, world_background, sky_irradiance):
            write_strip(os.path.join(self.out_dir, "probes", "sky.exr"),
                        self._bake({"DIRECT", "INDIRECT"}))
        print(f"sunlapse: probes sky {time.monotonic() - start:.2f}", flush=True)
