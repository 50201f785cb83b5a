"""The sky-only background of an atlas bake, as a cubemap: what a camera ray
that meets no surface sees (through the hall's windows, past the court's
edges), at sky scale 1. The runtime draws it x s(t) where a free camera sees
no geometry (docs/atlas.md "The sky in atlas views").

    DIR/sky_environment.exr: float RGB, a vertical strip of six FACE_SIZE x
    FACE_SIZE faces in core/include/sunlapse/cubemap.h's order and
    orientation (face i looks along F_i with up U_i, glTF world axes; pixel
    (x, y) of a face sees F_i + u R_i + v U_i, u = 2 (x + 0.5) / N - 1,
    v = 1 - 2 (y + 0.5) / N).

The world is blender_sky.sky_only's (the bake's own sky); every object but the
face camera is hidden from the render, so the faces hold the world alone and
their position does not matter (the sky is infinitely far). Cycles' sun lamp
is never seen by camera rays, so its disc is not in the faces, nor in Cycles'
own renders of the view.

blender_atlas.py renders it in the process that bakes the sky (--sky), after
that process's bakes (a bake right after this render baked nothing). For a
bake made before it existed, or one whose sky process stopped before it:

    blender -b --factory-startup -noaudio -P bake_scripts/blender_sky_environment.py -- \\
        --manifest DIR/manifest.json --out DIR [--threads N]
"""

import argparse
import math
import os
import sys
import time

import bpy
import numpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_cubemap  # noqa: E402  (the face contract's rotations)
import blender_exr  # noqa: E402
import blender_sky  # noqa: E402
import temporaries  # noqa: E402

FILE_NAME = "sky_environment.exr"
# Texels per face side: the bake's sky is uniform, and a sky with a gradient
# (a sun's halo) varies over tens of degrees; 64 texels are 1.4 degrees each.
FACE_SIZE = 64
# Camera rays see the world directly: the pixel filter's average over a
# smooth sky needs few samples (a uniform one is exact at one).
SAMPLES = 16


def render_environment(scene, sun, world_background, sky_irradiance, out_dir):
    """Renders the six faces of the world at sky scale 1 into
    out_dir/FILE_NAME; puts the scene's camera, size, visibility and output
    settings back after, also when a render fails."""
    start = time.monotonic()
    data = bpy.data.cameras.new("sunlapse_sky_environment")
    data.sensor_fit = "AUTO"  # square image: 90 degrees both ways
    data.angle = math.pi / 2
    camera = bpy.data.objects.new("sunlapse_sky_environment", data)
    scene.collection.objects.link(camera)
    render = scene.render
    saved = {"camera": scene.camera, "x": render.resolution_x, "y": render.resolution_y,
             "filepath": render.filepath, "extension": render.use_file_extension,
             "format": render.image_settings.file_format,
             "depth": render.image_settings.color_depth,
             "mode": render.image_settings.color_mode,
             "codec": render.image_settings.exr_codec}
    hidden = {o.name: o.hide_render for o in bpy.data.objects if o is not camera}
    temporary = os.path.join(out_dir, f".tmp-{temporaries.owner()}-sky-environment-face.exr")
    faces = []
    try:
        with blender_sky.sky_only(scene, sun, world_background, sky_irradiance, SAMPLES):
            for name in hidden:
                bpy.data.objects[name].hide_render = True
            scene.camera = camera
            render.resolution_x = render.resolution_y = FACE_SIZE
            render.filepath = temporary
            render.use_file_extension = False
            render.image_settings.file_format = "OPEN_EXR"
            render.image_settings.color_depth = "32"
            render.image_settings.color_mode = "RGB"
            render.image_settings.exr_codec = "ZIP"
            for face in range(len(blender_cubemap.FACES)):
                camera.matrix_world = blender_cubemap.face_rotation(face).to_4x4()
                bpy.ops.render.render(write_still=True)
                if not os.path.isfile(temporary):
                    raise RuntimeError(f"Blender did not write {temporary}")
                faces.append(blender_exr.read_rgb(temporary))
                os.remove(temporary)
    finally:
        for name, value in hidden.items():
            bpy.data.objects[name].hide_render = value
        scene.camera = saved["camera"]
        render.resolution_x, render.resolution_y = saved["x"], saved["y"]
        render.filepath, render.use_file_extension = saved["filepath"], saved["extension"]
        render.image_settings.file_format = saved["format"]
        render.image_settings.color_depth = saved["depth"]
        render.image_settings.color_mode = saved["mode"]
        render.image_settings.exr_codec = saved["codec"]
        bpy.data.objects.remove(camera)
        if os.path.exists(temporary):
            os.remove(temporary)
    blender_exr.write_rgb(os.path.join(out_dir, FILE_NAME), numpy.concatenate(faces, axis=0))
    print(f"sunlapse: done sky environment {time.monotonic() - start:.2f}", flush=True)


def main():
    import blender_render as bake

    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="blender_sky_environment.py")
    parser.add_argument("--manifest", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--threads", type=int, default=0)
    args = parser.parse_args(argv)
    settings, _ = bake.read_manifest(args.manifest, [], True)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    bake.setup_render(scene, settings, args.threads)
    world_background = bake.setup_world(scene)
    sun = bake.setup_sun(scene)
    render_environment(scene, sun, world_background, settings["sky_irradiance"],
                       os.path.abspath(args.out))


if __name__ == "__main__":
    try:
        main()
    except Exception as error:  # one clear line, as the other bake scripts
        print(f"blender_sky_environment: error: {error}", file=sys.stderr, flush=True)
        sys.exit(1)
