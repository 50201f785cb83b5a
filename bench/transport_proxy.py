"""A one-bounce transport proxy of a bake's view, for every frame of its
manifest: what the indirect light would be if the sun's light bounced once,
computed by ray casting instead of rendering (docs/adaptive.md, "Stand-ins
that see the transport, tried").

    blender -b --factory-startup -noaudio -P bench/transport_proxy.py -- \
        BAKE/manifest.json OUT.npz [--width 40] [--height 30] [--samples 12000] [--compare BAKE]

The scene's surfaces are sampled at `samples` area-weighted points (seed 1).
For a coarse grid of camera rays (width x height) the form factors
F[x, p] = cos_x cos_p A_p / (pi max(r^2, R2_MIN)) from each view point x to
each sample p are found once, with a visibility ray per pair (the scene is
static). Per frame each sample's sunlit exitance B_p = albedo_p E_sun
max(0, n_p . L) (a shadow ray toward the sun) gives the view's one-bounce
radiance albedo_x sum_p F[x, p] B_p / pi; the view points' own direct light
albedo_x E_sun max(0, n_x . L) / pi comes with it. OUT.npz holds `indirect`
and `direct`, each frames x height x width x 3 (W/m^2/sr, linear RGB), and
`minute`. 20-25 s for the demo scene at the defaults. --compare BAKE then
prints how it correlates with that bake's indirect light.

With --bake DIR instead of ray casting, OUT.npz holds a bake's own frames
(indirect = gi - direct, direct, and `noise`), e.g. a preview bake: `sunlapse
bake` of the spec at a smaller image and fewer samples (docs/import.md has
the commands).

A research tool (bench/adaptive_rules.py reads it), not part of the bake:
neither proxy was measured to place spans better than the bisection does.
"""

import argparse
import math
import os
import sys
import time

import bpy
import numpy
from mathutils import Vector
from mathutils.bvhtree import BVHTree

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "bake_scripts"))
import blender_exr  # noqa: E402  (needs the path above)
import blender_render  # noqa: E402

R2_MIN = 0.5  # m^2: keeps a sample next to a view point from dominating it
EPSILON = 1e-3  # m: ray origins off their surface


def read_manifest(path, ray_cast):
    """The manifest, checked as blender_render.py checks it (the sun of every
    frame too when this ray casts), or a ManifestError naming the file and
    the key."""
    manifest = blender_render.load_manifest(path)
    blender_render.check_manifest(manifest, path, [], want_sky=False)  # its settings
    for frame in manifest["frames"]:
        where = f"{path}: frame {frame['index']}"
        blender_render.require(frame, "minute", int, where)
        if ray_cast:
            blender_render.require(frame, "sun_direction", "rgb", where)
            blender_render.require(frame, "sun_irradiance", "rgb", where)
    return manifest


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="transport_proxy.py")
    parser.add_argument("manifest")
    parser.add_argument("out", help="OUT.npz")
    parser.add_argument("--width", type=int, default=40)
    parser.add_argument("--height", type=int, default=30)
    parser.add_argument("--samples", type=int, default=12000, help="surface samples")
    parser.add_argument("--bake", help="read this bake's frames instead of ray casting")
    parser.add_argument("--compare", metavar="BAKE",
                        help="print how the proxy compares with this bake's indirect light")
    return parser.parse_args(argv)


def scene_triangles(scene):
    """World-space vertices, triangles and per-triangle albedo (the glTF base colour)."""
    verts, tris, albedo = [], [], []
    depsgraph = bpy.context.evaluated_depsgraph_get()
    for obj in scene.objects:
        if obj.type != "MESH":
            continue
        evaluated = obj.evaluated_get(depsgraph)
        mesh = evaluated.to_mesh()
        mesh.calc_loop_triangles()
        base = len(verts)
        verts += [tuple(obj.matrix_world @ v.co) for v in mesh.vertices]
        for triangle in mesh.loop_triangles:
            tris.append(tuple(base + i for i in triangle.vertices))
            material = obj.material_slots[triangle.material_index].material if obj.material_slots else None
            colour = (1.0, 1.0, 1.0)
            if material and material.use_nodes:
                bsdf = next((n for n in material.node_tree.nodes if n.type == "BSDF_PRINCIPLED"), None)
                if bsdf:
                    colour = tuple(bsdf.inputs["Base Color"].default_value[:3])
            albedo.append(colour)
        evaluated.to_mesh_clear()
    return verts, tris, numpy.array(albedo)


def surface_samples(verts, tris, albedo, count):
    V, T = numpy.array(verts), numpy.array(tris)
    e1, e2 = V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]]
    cross = numpy.cross(e1, e2)
    area = 0.5 * numpy.linalg.norm(cross, axis=1)
    normal = cross / numpy.maximum(2 * area, 1e-12)[:, None]
    rng = numpy.random.default_rng(1)
    pick = rng.choice(len(T), size=count, p=area / area.sum())
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    points = V[T[pick, 0]] + u[:, None] * e1[pick] + v[:, None] * e2[pick]
    return points, normal[pick], albedo[pick], area.sum() / count


def view_points(scene, bvh, albedo, width, height):
    """First hits of a width x height grid of camera rays: points, normals
    (facing the camera), albedo, and which rays hit."""
    camera = scene.camera
    top_right, bottom_right, bottom_left, top_left = [camera.matrix_world @ c for c in
                                                      camera.data.view_frame(scene=scene)]
    origin = camera.matrix_world.translation
    n = width * height
    X, N, A, hit = numpy.zeros((n, 3)), numpy.zeros((n, 3)), numpy.zeros((n, 3)), numpy.zeros(n, bool)
    for j in range(height):
        for i in range(width):
            fx, fy = (i + 0.5) / width, (j + 0.5) / height
            target = top_left.lerp(top_right, fx).lerp(bottom_left.lerp(bottom_right, fx), fy)
            direction = (target - origin).normalized()
            location, normal, index, _ = bvh.ray_cast(origin, direction)
            if location is not None:
                k = j * width + i
                hit[k], X[k], A[k] = True, location, albedo[index]
                N[k] = normal if normal.dot(direction) < 0 else -normal
    return X, N, A, hit


def form_factors(bvh, X, N, hit, points, normals, sample_area):
    F = numpy.zeros((len(X), len(points)), numpy.float32)
    for k in numpy.nonzero(hit)[0]:
        d = points - X[k]
        r2 = (d * d).sum(1)
        r = numpy.sqrt(r2)
        d /= r[:, None]
        cos_x, cos_p = d @ N[k], -(d * normals).sum(1)
        origin = Vector(X[k] + N[k] * EPSILON)
        for s in numpy.nonzero((cos_x > 0) & (cos_p > 0))[0]:
            if bvh.ray_cast(origin, Vector(d[s]), r[s] - 2 * EPSILON)[0] is None:
                F[k, s] = cos_x[s] * cos_p[s] * sample_area / (math.pi * max(r2[s], R2_MIN))
    return F


def sunlit_cosines(bvh, points, normals, toward_sun):
    lit = numpy.zeros(len(points))
    cosines = normals @ toward_sun
    direction = Vector(toward_sun)
    for s in numpy.nonzero(cosines > 0)[0]:
        if bvh.ray_cast(Vector(points[s] + normals[s] * EPSILON), direction)[0] is None:
            lit[s] = cosines[s]
    return lit


def save(path, indirect, direct, frames, **more):
    minute = numpy.array([frame["minute"] for frame in frames])
    temporary = path + ".tmp.npz"
    numpy.savez(temporary, indirect=indirect, direct=direct, minute=minute, **more)
    os.replace(temporary, path)


def read_bake(bake_dir, manifest):
    """A bake's frames as frames x height x width x 3 arrays: indirect
    (gi - direct), direct and noise; frames it has not rendered stay 0."""
    frames = manifest["frames"]
    shape = (len(frames), manifest["height"], manifest["width"], 3)
    indirect, direct, noise = (numpy.zeros(shape, numpy.float32) for _ in range(3))
    for f, frame in enumerate(frames):
        if frame.get("gi") and frame.get("direct"):
            direct[f] = blender_exr.read_rgb(os.path.join(bake_dir, frame["direct"]))
            indirect[f] = blender_exr.read_rgb(os.path.join(bake_dir, frame["gi"])) - direct[f]
        if frame.get("noise"):
            noise[f] = blender_exr.read_rgb(os.path.join(bake_dir, frame["noise"]))
    return indirect, direct, noise


def compare(indirect, bake_dir, manifest):
    """The proxy against a bake of the same manifest: its indirect light point-
    sampled at the proxy's grid, correlated over the view at a few frames and,
    as the view's mean, over the day; and the ratio of the means."""
    width, height, frames = manifest["width"], manifest["height"], manifest["frames"]
    rows = ((numpy.arange(indirect.shape[1]) + 0.5) * height / indirect.shape[1]).astype(int)
    cols = ((numpy.arange(indirect.shape[2]) + 0.5) * width / indirect.shape[2]).astype(int)
    luminance = numpy.array([0.2126, 0.7152, 0.0722])
    real_indirect = read_bake(bake_dir, manifest)[0]
    proxy_means, real_means = [], []
    sunlit = [f for f, frame in enumerate(frames) if frame.get("gi") and max(frame["sun_irradiance"]) > 0]
    for f in sunlit:
        real = (real_indirect[f] @ luminance)[rows][:, cols]
        proxy = indirect[f] @ luminance
        proxy_means.append(proxy.mean())
        real_means.append(real.mean())
        if sunlit.index(f) % 30 == 15:
            print(f"transport_proxy: frame {f}: correlation over the view "
                  f"{numpy.corrcoef(proxy.ravel(), real.ravel())[0, 1]:.2f}, "
                  f"real / proxy {real.mean() / max(proxy.mean(), 1e-12):.2f}")
    proxy_means, real_means = numpy.array(proxy_means), numpy.array(real_means)
    print(f"transport_proxy: {len(sunlit)} sunlit frames: the view's mean correlates "
          f"{numpy.corrcoef(proxy_means, real_means)[0, 1]:.2f} over the day; real / proxy "
          f"{real_means.sum() / proxy_means.sum():.2f}")


def main():
    args = parse_args()
    manifest = read_manifest(args.manifest, ray_cast=not args.bake)
    if args.bake:
        indirect, direct, noise = read_bake(args.bake, manifest)
        save(args.out, indirect, direct, manifest["frames"], noise=noise)
        print(f"transport_proxy: {len(manifest['frames'])} frames of {args.bake} -> {args.out}")
        return
    scene_path = manifest["scene"]
    if not os.path.isabs(scene_path):
        scene_path = os.path.join(os.path.dirname(args.manifest), scene_path)
    blender_render.import_scene(scene_path)
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = manifest["width"], manifest["height"]
    blender_render.setup_camera(scene, manifest["camera"],
                                blender_render.gltf_camera_yfov(scene_path, manifest["camera"]))
    start = time.time()
    verts, tris, albedo = scene_triangles(scene)
    bvh = BVHTree.FromPolygons(verts, tris)
    points, normals, sample_albedo, sample_area = surface_samples(verts, tris, albedo, args.samples)
    X, N, A, hit = view_points(scene, bvh, albedo, args.width, args.height)
    F = form_factors(bvh, X, N, hit, points, normals, sample_area)
    print(f"transport_proxy: {len(tris)} triangles, {args.samples} samples, "
          f"{int(hit.sum())} view points, form factors in {time.time() - start:.0f} s", flush=True)
    frames = manifest["frames"]
    shape = (len(frames), args.height, args.width, 3)
    indirect, direct = numpy.zeros(shape, numpy.float32), numpy.zeros(shape, numpy.float32)
    for f, frame in enumerate(frames):
        irradiance = numpy.array(frame["sun_irradiance"], float)
        if irradiance.max() <= 0:
            continue
        toward_sun = numpy.array(blender_render.gltf_to_blender(frame["sun_direction"]).normalized())
        exitance = sample_albedo * sunlit_cosines(bvh, points, normals, toward_sun)[:, None] * irradiance
        indirect[f] = (A * (F @ exitance) / math.pi).reshape(shape[1:])
        view_lit = sunlit_cosines(bvh, X, N, toward_sun) * hit
        direct[f] = (A * view_lit[:, None] * irradiance / math.pi).reshape(shape[1:])
    save(args.out, indirect, direct, frames)
    print(f"transport_proxy: {len(frames)} frames in {time.time() - start:.0f} s -> {args.out}")
    if args.compare:
        compare(indirect, args.compare, manifest)


if __name__ == "__main__":
    blender_render.run_script(main, "transport_proxy")
