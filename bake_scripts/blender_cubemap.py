"""Cubemap mode of blender_render.py: every image of the bake is the six
90-degree faces seen from the named camera's position, stitched into one
vertical strip (docs/cubemap.md):

    width N, height 6N; face i in rows [i N, (i+1) N), row 0 at the top.

Face i looks along F_i with up U_i (glTF world axes, +Y up, -Z north), right
R_i = cross(F_i, U_i); pixel (x, y) of a face sees F_i + u R_i + v U_i with
u = 2 (x + 0.5) / N - 1, v = 1 - 2 (y + 0.5) / N. A Blender camera with a
90-degree field of view on an N x N image, looking down its -Z with +Y up and
+X right, is exactly that pinhole when its local axes are (R_i, U_i, -F_i).

Nothing about how a view is rendered lives here: blender_render.py's own
render_frames (direct, gi and noise of a frame, night frames black) and
render_sky run once per face, into a work folder of this process, and this
module stitches what they wrote. So a cubemap frame's images come out of the
same path as a screen frame's, whatever that path does, and the command line,
`sunlapse bake`'s resume and the farms work unchanged: a frame is reported
done (one `sunlapse: done frame N direct+gi SECONDS` line, the six faces'
time together) only after its strips are in place. Each strip is written
through a temporary and a rename (blender_exr.write_rgb).

blender_render.main() calls install_if_cubemap(); the face renders' own
`done` lines are kept out of the log, where `sunlapse bake` would read them
as the frame's.
"""

import contextlib
import copy
import glob
import io
import json
import math
import os
import shutil
import time

import bpy
import numpy
from mathutils import Matrix, Vector

import temporaries  # blender_render.py puts this folder on sys.path

# Strip order, (forward, up) in glTF world axes: the contract of docs/cubemap.md
# and core/include/sunlapse/cubemap.h.
FACES = (
    ((1, 0, 0), (0, 1, 0)),
    ((-1, 0, 0), (0, 1, 0)),
    ((0, 1, 0), (0, 0, 1)),
    ((0, -1, 0), (0, 0, -1)),
    ((0, 0, 1), (0, 1, 0)),
    ((0, 0, -1), (0, 1, 0)),
)

# What render_frames / render_sky write, per face, below the work folder.
FRAME_IMAGES = ("direct", "gi", "noise")
WORK_FOLDER = ".cubemap-faces-"  # + HOST-PID (temporaries.py), in the bake folder


def manifest_is_cubemap(path):
    """Whether the manifest's mode is "cubemap"; False when it cannot be read
    (blender_render.read_manifest then says what is wrong with it)."""
    try:
        with open(path) as f:
            return json.load(f).get("mode") == "cubemap"
    except (OSError, ValueError, AttributeError):
        return False


def gltf_to_blender(v):
    # The glTF importer maps glTF (x, y, z) to Blender (x, -z, y), a rotation,
    # so cross products (R = F x U) carry over unchanged.
    return Vector((v[0], -v[2], v[1]))


def face_rotation(face):
    """The Blender world rotation of a camera that renders face `face`: its
    local +X, +Y, +Z are R, U and -F."""
    forward = gltf_to_blender(FACES[face][0])
    up = gltf_to_blender(FACES[face][1])
    right = forward.cross(up)
    return Matrix((right, up, -forward)).transposed()  # columns = local axes


def remove_dead_work_folders(out_dir):
    """Work folders of this machine's processes that no longer run (a render
    killed mid-frame); a live process's folder is its own business, and so is
    another machine's on a shared folder."""
    for path in glob.glob(os.path.join(out_dir, WORK_FOLDER + "*")):
        if temporaries.is_stale(os.path.basename(path)[len(WORK_FOLDER):]):
            shutil.rmtree(path, ignore_errors=True)


class CubeFaces:
    """Renders views as six faces through the screen-mode functions of the
    blender_render module `bake`, and stitches them."""

    def __init__(self, bake):
        import blender_exr  # the float EXR door of the Blender scripts

        self.exr = blender_exr
        self.bake = bake
        self.screen_render_frames = bake.render_frames
        self.screen_render_sky = bake.render_sky
        self.camera = None

    def face_renderer(self, renderer, work_dir):
        """A copy of the bake's Renderer that renders one N x N face into
        work_dir; the compositor's file output follows it there."""
        face = copy.copy(renderer)
        face.out_dir = work_dir
        face.settings = dict(renderer.settings, height=renderer.settings["width"])
        return face

    @contextlib.contextmanager
    def faces(self, renderer):
        """Yields (face renderer, aim(face)) with the scene set up for N x N
        faces from the named camera's position; puts everything back after
        and removes the work folder, also when a render fails."""
        scene = renderer.scene
        size = renderer.settings["width"]
        if renderer.settings["height"] != len(FACES) * size:
            raise self.bake.RenderError(
                f"cubemap: the manifest's image is {size}x{renderer.settings['height']}, "
                f"not a strip of {len(FACES)} square faces ({size}x{len(FACES) * size})")
        named = scene.camera
        if self.camera is None:
            data = bpy.data.cameras.new("sunlapse_cube_face")
            data.sensor_fit = "AUTO"  # square image: 90 degrees both ways
            data.angle = math.pi / 2
            data.clip_start = named.data.clip_start
            data.clip_end = named.data.clip_end
            self.camera = bpy.data.objects.new("sunlapse_cube_face", data)
            scene.collection.objects.link(self.camera)
        centre = named.matrix_world.translation.copy()
        work_dir = os.path.join(renderer.out_dir, f"{WORK_FOLDER}{temporaries.owner()}")
        for sub in FRAME_IMAGES:
            os.makedirs(os.path.join(work_dir, sub), exist_ok=True)
        base_path = renderer.files.base_path
        height = scene.render.resolution_y

        def aim(face):
            self.camera.matrix_world = Matrix.Translation(centre) @ face_rotation(face).to_4x4()

        try:
            scene.camera = self.camera
            scene.render.resolution_y = size
            renderer.files.base_path = work_dir
            yield self.face_renderer(renderer, work_dir), aim
        finally:
            scene.camera = named
            scene.render.resolution_y = height
            renderer.files.base_path = base_path
            shutil.rmtree(work_dir, ignore_errors=True)

    def render_frames(self, renderer, sun, world_background, frames, *rest, **options):
        """blender_render.render_frames, each frame as six faces stitched
        into strips; the same arguments and return value (seconds per frame)."""
        timings = []
        with self.faces(renderer) as (face, aim):
            for frame in frames:
                name = f"{frame['index']:04d}.exr"
                start = time.monotonic()
                strips = {sub: [] for sub in FRAME_IMAGES}
                for i in range(len(FACES)):
                    aim(i)
                    with contextlib.redirect_stdout(io.StringIO()):
                        self.screen_render_frames(face, sun, world_background, [frame], *rest,
                                                  **options)
                    for sub in FRAME_IMAGES:
                        path = os.path.join(face.out_dir, sub, name)
                        if os.path.exists(path):
                            strips[sub].append(self.exr.read_rgb(path))
                            os.remove(path)
                for sub in FRAME_IMAGES:
                    if not strips[sub]:
                        continue  # a renderer that does not write it (noise is optional)
                    if len(strips[sub]) != len(FACES):
                        raise self.bake.RenderError(
                            f"cubemap: frame {frame['index']}: {sub} was written for "
                            f"{len(strips[sub])} of {len(FACES)} faces")
                # gi last: a frame whose direct and gi are valid counts as done.
                for sub in ("noise", "direct", "gi"):
                    if strips[sub]:
                        self.exr.write_rgb(os.path.join(renderer.out_dir, sub, name),
                                              numpy.concatenate(strips[sub], axis=0))
                seconds = time.monotonic() - start
                timings.append(seconds)
                print(f"sunlapse: done frame {frame['index']} direct+gi {seconds:.2f}", flush=True)
        return timings

    def render_sky(self, renderer, sun, world_background, *rest, **options):
        """blender_render.render_sky as six faces stitched into sky.exr. Each
        face takes the manifest's sky_samples (spec render.sky_samples) as a
        screen sky does: render_sky reads them from the face renderer's
        settings, a copy of the bake's (CubemapBakeTest checks the six)."""
        start = time.monotonic()
        faces = []
        with self.faces(renderer) as (face, aim):
            for i in range(len(FACES)):
                aim(i)
                with contextlib.redirect_stdout(io.StringIO()):
                    self.screen_render_sky(face, sun, world_background, *rest, **options)
                path = os.path.join(face.out_dir, "sky.exr")
                faces.append(self.exr.read_rgb(path))
                os.remove(path)
        self.exr.write_rgb(os.path.join(renderer.out_dir, "sky.exr"),
                              numpy.concatenate(faces, axis=0))
        print(f"sunlapse: done sky {time.monotonic() - start:.2f}", flush=True)


def install_if_cubemap(bake, manifest_path, out_dir):
    """For a cubemap manifest, makes the blender_render module `bake` render
    every view as six stitched faces: its render_frames and render_sky become
    CubeFaces' (which call the originals per face). Nothing changes otherwise."""
    if not manifest_is_cubemap(manifest_path):
        return
    remove_dead_work_folders(out_dir)
    faces = CubeFaces(bake)
    bake.render_frames = faces.render_frames
    bake.render_sky = faces.render_sky
