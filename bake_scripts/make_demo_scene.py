"""Generates sunlapse's demo scenes and exports them as binary glTF (+Y up).

    blender -b --factory-startup -P bake_scripts/make_demo_scene.py -- --out scenes/

scenes/hall.glb: a closed hall in the spirit of the paper's castle hall
(Koldinghus): 8 m east-west x 12 m north-south x 5 m high, walls, floor and
ceiling 0.4 m thick, tall windows cut through the east, south and west walls
(so the sun comes in through a different wall in the morning, at noon and in
the evening), four pillars and a table with benches that cast shadows, a deep
red west wall for colour bleeding, and a camera node `ViewCamera` at the
north end looking south into the hall (vertical field of view 60 degrees).

scenes/teapot.glb: the Utah teapot (Blender's extra-objects add-on), 0.3 m
tall, resting on y = 0, red: the dynamic object for the runtime.

Axes: Blender's X east, Y north, Z up become glTF's +X east, -Z north, +Y up
through the exporter's +Y-up conversion. Materials are plain Principled BSDFs
with a base colour, roughness 1, metallic 0, specular 0 (the bake turns them
into Lambert; see docs/materials.md).
"""

import argparse
import math
import os
import sys

import addon_utils
import bmesh
import bpy
import numpy
from mathutils import Vector

# Debian's Blender 3.4 glTF add-on still calls numpy.bool, which numpy 1.24 removed.
if "bool" not in numpy.__dict__:  # (hasattr would print numpy's FutureWarning)
    numpy.bool = bool

HALL_WIDTH_X_M = 8.0    # east-west
HALL_LENGTH_Y_M = 12.0  # north-south
HALL_HEIGHT_M = 5.0
WALL_THICKNESS_M = 0.4
WINDOW_WIDTH_M = 1.4
WINDOW_SILL_M = 0.8
WINDOW_TOP_M = 4.2
TEAPOT_HEIGHT_M = 0.3

# Linear base colours (glTF baseColorFactor).
COLOURS = {
    "Plaster": (0.75, 0.72, 0.66),
    "RedWall": (0.45, 0.03, 0.02),
    "Floor": (0.35, 0.30, 0.25),
    "Ceiling": (0.80, 0.80, 0.78),
    "Stone": (0.60, 0.58, 0.52),
    "Wood": (0.25, 0.13, 0.06),
    "Teapot": (0.60, 0.08, 0.05),
}


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="make_demo_scene.py")
    parser.add_argument("--out", required=True, help="folder for hall.glb and teapot.glb")
    return parser.parse_args(argv)


def empty_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    # The exporter derives the camera's aspect ratio from the render size; the
    # bake replaces it with the spec's size, keeping the vertical fov.
    scene = bpy.context.scene
    scene.render.resolution_x = 200
    scene.render.resolution_y = 150
    return scene


def lambert_material(name):
    material = bpy.data.materials.get(name)
    if material:
        return material
    material = bpy.data.materials.new(name)
    material.use_nodes = True
    bsdf = material.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*COLOURS[name], 1.0)
    bsdf.inputs["Roughness"].default_value = 1.0
    bsdf.inputs["Metallic"].default_value = 0.0
    bsdf.inputs["Specular"].default_value = 0.0
    material.diffuse_color = (*COLOURS[name], 1.0)
    return material


def box(name, minimum, maximum, material=None):
    """An axis-aligned box mesh object from corner to corner (metres)."""
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=1.0)
    lo, hi = Vector(minimum), Vector(maximum)
    for v in bm.verts:
        v.co = Vector(((lo.x + hi.x) / 2 + v.co.x * (hi.x - lo.x),
                       (lo.y + hi.y) / 2 + v.co.y * (hi.y - lo.y),
                       (lo.z + hi.z) / 2 + v.co.z * (hi.z - lo.z)))
    bm.to_mesh(mesh)
    bm.free()
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    if material:
        mesh.materials.append(material)
    return obj


def subtract(target, cutter):
    modifier = target.modifiers.new("cut", "BOOLEAN")
    modifier.operation = "DIFFERENCE"
    modifier.solver = "EXACT"
    modifier.object = cutter
    bpy.context.view_layer.objects.active = target
    bpy.ops.object.modifier_apply(modifier=modifier.name)
    bpy.data.objects.remove(cutter)


def window_cutters():
    """Boxes that cut the window openings, reaching past both wall faces."""
    hx, hy = HALL_WIDTH_X_M / 2, HALL_LENGTH_Y_M / 2
    reach = WALL_THICKNESS_M + 0.2
    half = WINDOW_WIDTH_M / 2
    z0, z1 = WINDOW_SILL_M, WINDOW_TOP_M
    cutters = []
    for x in (-2.5, 0.0, 2.5):  # south wall: the noon sun
        cutters.append(((x - half, -hy - reach, z0), (x + half, -hy + 0.1, z1)))
    for y in (-4.0, -1.0, 2.0):  # east (morning) and west (evening) walls
        cutters.append(((hx - 0.1, y - half, z0), (hx + reach, y + half, z1)))
        cutters.append(((-hx - reach, y - half, z0), (-hx + 0.1, y + half, z1)))
    return cutters


def assign_shell_materials(shell):
    """Gives each face of the booleaned shell its material by where it is: the
    inner floor, ceiling and west wall faces; everything else is plaster."""
    names = ["Plaster", "Floor", "Ceiling", "RedWall"]
    shell.data.materials.clear()
    for name in names:
        shell.data.materials.append(lambert_material(name))
    hx = HALL_WIDTH_X_M / 2
    eps = 1e-3
    for poly in shell.data.polygons:
        c, n = poly.center, poly.normal
        index = 0
        if n.z > 0.99 and abs(c.z) < eps:
            index = 1
        elif n.z < -0.99 and abs(c.z - HALL_HEIGHT_M) < eps:
            index = 2
        elif n.x > 0.99 and abs(c.x + hx) < eps:
            index = 3
        poly.material_index = index


def make_hall(out_dir):
    scene = empty_scene()
    hx, hy, t = HALL_WIDTH_X_M / 2, HALL_LENGTH_Y_M / 2, WALL_THICKNESS_M
    # One solid shell (outer box minus the hall's volume minus the windows):
    # a closed mesh with no seams at the corners, so no light leaks in.
    shell = box("Hall", (-hx - t, -hy - t, -t), (hx + t, hy + t, HALL_HEIGHT_M + t))
    subtract(shell, box("HallVolume", (-hx, -hy, 0.0), (hx, hy, HALL_HEIGHT_M)))
    for i, (lo, hi) in enumerate(window_cutters()):
        subtract(shell, box(f"Window{i}", lo, hi))
    assign_shell_materials(shell)

    # Pillars reach 5 cm into floor and ceiling so that no sliver of light
    # passes at the joints.
    stone = lambert_material("Stone")
    for i, (x, y) in enumerate([(-2.3, -4.6), (2.3, -4.6), (-2.3, -1.4), (2.3, -1.4)]):
        box(f"Pillar{i}", (x - 0.25, y - 0.25, -0.05), (x + 0.25, y + 0.25, HALL_HEIGHT_M + 0.05), stone)

    wood = lambert_material("Wood")
    table_y0, table_y1 = -0.5, 2.5
    box("TableTop", (-0.5, table_y0, 0.72), (0.5, table_y1, 0.80), wood)
    for i, (x, y) in enumerate([(-0.42, table_y0 + 0.1), (0.42, table_y0 + 0.1),
                                (-0.42, table_y1 - 0.1), (0.42, table_y1 - 0.1)]):
        box(f"TableLeg{i}", (x - 0.04, y - 0.04, -0.02), (x + 0.04, y + 0.04, 0.72), wood)
    for side, x in (("East", 0.85), ("West", -0.85)):
        box(f"Bench{side}", (x - 0.18, table_y0, 0.42), (x + 0.18, table_y1, 0.47), wood)
        for j, y in enumerate((table_y0 + 0.15, table_y1 - 0.15)):
            box(f"Bench{side}Leg{j}", (x - 0.14, y - 0.03, -0.02), (x + 0.14, y + 0.03, 0.42), wood)

    camera_data = bpy.data.cameras.new("ViewCamera")
    camera_data.sensor_fit = "VERTICAL"
    camera_data.angle_y = math.radians(60.0)
    camera_data.clip_start = 0.05
    camera_data.clip_end = 100.0
    camera = bpy.data.objects.new("ViewCamera", camera_data)
    scene.collection.objects.link(camera)
    # At the north end, 3 m up, looking south and 20 degrees down: the south
    # windows ahead, the east wall on the left, the red west wall on the right.
    camera.location = (0.0, hy - 0.4, 3.0)
    camera.rotation_euler = (math.radians(70.0), 0.0, math.radians(180.0))
    scene.camera = camera

    export(os.path.join(out_dir, "hall.glb"))


def make_teapot(out_dir):
    empty_scene()
    addon_utils.enable("add_mesh_extra_objects", default_set=True)
    bpy.ops.mesh.primitive_teapot_add(resolution=6)
    teapot = bpy.context.active_object
    teapot.name = "Teapot"
    teapot.data.name = "Teapot"
    bpy.ops.object.transform_apply(location=True, rotation=True, scale=True)
    # Scale to the wanted height, centre over the origin, stand on the ground.
    coords = [v.co.copy() for v in teapot.data.vertices]
    lo = Vector((min(c.x for c in coords), min(c.y for c in coords), min(c.z for c in coords)))
    hi = Vector((max(c.x for c in coords), max(c.y for c in coords), max(c.z for c in coords)))
    scale = TEAPOT_HEIGHT_M / (hi.z - lo.z)
    centre = Vector(((lo.x + hi.x) / 2, (lo.y + hi.y) / 2, lo.z))
    for v in teapot.data.vertices:
        v.co = (v.co - centre) * scale
    teapot.data.materials.append(lambert_material("Teapot"))
    for poly in teapot.data.polygons:
        poly.use_smooth = True
    export(os.path.join(out_dir, "teapot.glb"))


def export(path):
    bpy.ops.export_scene.gltf(
        filepath=path, export_format="GLB", export_yup=True, export_apply=True,
        export_normals=True, export_cameras=True, export_lights=False,
        export_materials="EXPORT", export_colors=False, export_animations=False)
    print(f"make_demo_scene: wrote {path}")


def main():
    args = parse_args()
    os.makedirs(args.out, exist_ok=True)
    make_hall(args.out)
    make_teapot(args.out)


try:
    main()
except Exception as error:  # one clear line and a non-zero exit, not Blender's default 0
    print(f"make_demo_scene: error: {error}", file=sys.stderr)
    sys.exit(1)
