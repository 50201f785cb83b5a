"""sunlapse for Blender: write a bake spec from the open scene and run the bake.

Install: Edit > Preferences > Add-ons > Install... > bake_scripts/sunlapse_addon.py.
The panel is in the 3D view's sidebar (N), tab "sunlapse":
  place (latitude, longitude, UTC offset), date, first/last hour, step,
  image size, samples, bounces, renderer, mode, camera, spec path, bake folder;
  "Write spec" exports the open scene to a .glb beside the spec (same name) and
  writes the spec JSON (docs/spec.md); "Bake" writes the spec, then runs
  `sunlapse bake SPEC -o DIR` and shows its progress in Blender's progress bar
  and status bar. The sunlapse binary is an add-on preference (default:
  `sunlapse` on PATH).

In background Blender (`blender -b`) the Bake operator runs to completion
before it returns (there is no event loop for a modal operator), printing
`sunlapse addon: progress DONE/TOTAL` as it goes.
"""

import datetime
import json
import os
import queue
import re
import subprocess
import threading

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

bl_info = {
    "name": "sunlapse",
    "author": "sunlapse",
    "version": (1, 0, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > sunlapse",
    "description": "Bake a day of sunlight (direct, GI, sky) for sunlapse's real-time runtime",
    "category": "Render",
}

SPEC_RENDERERS = [("blender", "Blender Cycles", ""), ("povray", "POV-Ray", "")]
SPEC_MODES = [("screen", "Screen", "Fixed camera: basis images are camera renders"),
              ("cubemap", "Cubemap", "Rotate-only camera: six faces"),
              ("atlas", "Atlas", "Free camera: lightmap texels")]

# `sunlapse bake` prints, when not on a terminal, lines like
# "bake: 3/10, 4.5 per minute, ETA 1m 30s" ("bake --adaptive: level 3: 2/8"
# with --adaptive); the frames done over the total. Anchored to that label:
# "bake: /bakes/1/5: 0 of 288 frames already done" is a folder, not 1 of 5.
PROGRESS_LINE = re.compile(r"^bake(?: --adaptive: [a-z0-9 ]+)?: (\d+)/(\d+)(?:,|$)")


class SpecError(Exception):
    pass


def is_camera(_settings, obj):
    return obj.type == "CAMERA"


class SunlapseSettings(bpy.types.PropertyGroup):
    latitude: FloatProperty(name="Latitude", description="Degrees, north positive",
                            default=55.49, min=-90.0, max=90.0)
    longitude: FloatProperty(name="Longitude", description="Degrees, east positive",
                             default=9.47, min=-180.0, max=180.0)
    utc_offset_hours: FloatProperty(name="UTC offset", description="Local clock minus UTC, hours",
                                    default=2.0, min=-14.0, max=14.0)
    date: StringProperty(name="Date", description="YYYY-MM-DD", default="2024-06-21")
    first_hour: FloatProperty(name="First hour", description="Local clock hour of the first frame",
                              default=4.0, min=0.0, max=23.99)
    last_hour: FloatProperty(name="Last hour", description="Local clock hour of the last frame (inclusive)",
                             default=22.0, min=0.0, max=23.99)
    step_minutes: IntProperty(name="Step (min)", default=5, min=1, max=1439)
    width: IntProperty(name="Width", default=200, min=1, max=16384)
    height: IntProperty(name="Height", default=150, min=1, max=16384)
    samples: IntProperty(name="Samples", default=32, min=1, max=1 << 16)
    bounces: IntProperty(name="Bounces", default=4, min=0, max=128)
    renderer: EnumProperty(name="Renderer", items=SPEC_RENDERERS, default="blender")
    mode: EnumProperty(name="Mode", items=SPEC_MODES, default="screen")
    camera: PointerProperty(name="Camera", type=bpy.types.Object, poll=is_camera,
                            description="The view camera (default: the scene's camera)")
    spec_path: StringProperty(name="Spec", subtype="FILE_PATH", default="//sunlapse/day.json",
                              description="Bake spec to write; the scene goes beside it as .glb")
    bake_dir: StringProperty(name="Bake folder", subtype="DIR_PATH", default="//sunlapse/bake")
    adaptive: BoolProperty(name="Adaptive", default=False,
                           description="Render only the frames the keyframe bisection asks for "
                                       "(sunlapse bake --adaptive, docs/adaptive.md)")
    replace_changed: BoolProperty(name="Replace a changed bake", default=False,
                                  description="When the bake folder holds a bake of another spec, "
                                              "discard its frames and bake this one there "
                                              "(sunlapse bake --force)")
    # Last state of a bake, for the panel (and for tests in background Blender).
    progress: StringProperty(name="Progress", default="")
    status: StringProperty(name="Status", default="")


class SunlapsePreferences(bpy.types.AddonPreferences):
    bl_idname = __name__

    binary: StringProperty(name="sunlapse binary", subtype="FILE_PATH", default="sunlapse",
                           description="Path of the sunlapse program (or a name on PATH)")

    def draw(self, _context):
        self.layout.prop(self, "binary")


def sunlapse_binary(context):
    addon = context.preferences.addons.get(__name__)
    binary = addon.preferences.binary if addon else ""
    return bpy.path.abspath(binary) if binary.startswith("//") else (binary or "sunlapse")


def absolute(path):
    if path.startswith("//") and not bpy.data.filepath:
        raise SpecError(f"'{path}' is relative to the .blend file: save the file or give an absolute path")
    return os.path.abspath(bpy.path.abspath(path))


def shortest(value):
    """Blender's float properties are single precision: the shortest decimal
    that is the same float32, so a typed 55.49 is written as 55.49, not
    55.4900016784668."""
    import numpy
    return float(numpy.format_float_positional(numpy.float32(value)))


def build_spec(settings, camera_name, scene_file_name):
    """The spec as a dict, validated as far as Blender can tell; sunlapse
    checks it again, fully, when it reads it (docs/spec.md)."""
    try:
        datetime.date.fromisoformat(settings.date)
    except ValueError:
        raise SpecError(f"date: '{settings.date}' is not a real date in the form YYYY-MM-DD")
    first = int(round(settings.first_hour * 60))
    last = min(1439, int(round(settings.last_hour * 60)))
    if first > last:
        raise SpecError(f"first hour {settings.first_hour:g} is after last hour {settings.last_hour:g}")
    return {
        "scene": scene_file_name,
        "camera": camera_name,
        "location": {"latitude": shortest(settings.latitude), "longitude": shortest(settings.longitude),
                     "utc_offset_hours": shortest(settings.utc_offset_hours)},
        "date": settings.date,
        "minutes": {"first": first, "last": last, "step": settings.step_minutes},
        "image": {"width": settings.width, "height": settings.height},
        "render": {"renderer": settings.renderer, "samples": settings.samples, "bounces": settings.bounces},
        "mode": settings.mode,
    }


def write_spec(context):
    """Exports the open scene beside the spec and writes the spec; returns its path."""
    settings = context.scene.sunlapse
    camera = settings.camera or context.scene.camera
    if camera is None or camera.type != "CAMERA":
        raise SpecError("no camera: pick one in the sunlapse panel or set the scene's camera")
    spec_path = absolute(settings.spec_path)
    if not spec_path.endswith(".json"):
        raise SpecError(f"spec '{spec_path}' must end in .json")
    scene_path = spec_path[:-len(".json")] + ".glb"
    spec = build_spec(settings, camera.name, os.path.basename(scene_path))
    os.makedirs(os.path.dirname(spec_path), exist_ok=True)

    # Debian's Blender 3.4 glTF add-on still calls numpy.bool, which numpy 1.24 removed.
    import numpy
    if "bool" not in numpy.__dict__:
        numpy.bool = bool
    temporary_scene = scene_path + ".tmp.glb"
    result = bpy.ops.export_scene.gltf(
        filepath=temporary_scene, export_format="GLB", export_yup=True, export_apply=True,
        export_normals=True, export_cameras=True, export_lights=False, use_selection=False,
        export_colors=False)  # the bake and the runtime use the base colour alone
    if "FINISHED" not in result:
        raise SpecError(f"exporting the scene to {scene_path} failed")
    os.replace(temporary_scene, scene_path)
    temporary_spec = spec_path + ".tmp"
    with open(temporary_spec, "w") as f:
        json.dump(spec, f, indent=2)
        f.write("\n")
    os.replace(temporary_spec, spec_path)
    return spec_path


class SUNLAPSE_OT_write_spec(bpy.types.Operator):
    bl_idname = "sunlapse.write_spec"
    bl_label = "Write spec"
    bl_description = "Export the scene as .glb and write the bake spec beside it"

    def execute(self, context):
        try:
            path = write_spec(context)
        except (SpecError, OSError) as error:
            self.report({"ERROR"}, f"sunlapse: {error}")
            return {"CANCELLED"}
        self.report({"INFO"}, f"sunlapse: wrote {path}")
        return {"FINISHED"}


class BakeProcess:
    """`sunlapse bake` as a child process whose output lines a thread collects."""

    def __init__(self, command):
        self.lines = queue.Queue()
        self.tail = []
        self.process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                        stdin=subprocess.DEVNULL, text=True, bufsize=1)
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.process.stdout:
            self.lines.put(line.rstrip("\r\n"))
        self.lines.put(None)

    def drain(self, block=False):
        """Returns the lines that arrived; None at the end marks the process's end."""
        out = []
        while True:
            try:
                line = self.lines.get(block=block, timeout=0.25 if block else None)
            except queue.Empty:
                return out
            out.append(line)
            if line is None:
                return out
            self.tail = (self.tail + [line])[-5:]
            block = False


def progress_of(line):
    match = PROGRESS_LINE.match(line.strip())
    if not match:
        return None
    done, total = int(match.group(1)), int(match.group(2))
    return (done, total) if 0 <= done <= total and total > 0 else None


class SUNLAPSE_OT_bake(bpy.types.Operator):
    bl_idname = "sunlapse.bake"
    bl_label = "Bake"
    bl_description = "Write the spec, then run `sunlapse bake` with progress (Esc cancels)"

    def start(self, context):
        settings = context.scene.sunlapse
        spec_path = write_spec(context)
        bake_dir = absolute(settings.bake_dir)
        command = [sunlapse_binary(context), "bake", spec_path, "-o", bake_dir]
        if settings.adaptive:
            command.append("--adaptive")
        if settings.replace_changed:
            command.append("--force")
        try:
            self.bake = BakeProcess(command)
        except OSError as error:
            raise SpecError(f"cannot run '{command[0]}': {error.strerror} (set the sunlapse binary "
                            f"in the add-on's preferences)")
        settings.progress = ""
        settings.status = "running"
        context.window_manager.progress_begin(0, 1)

    def handle(self, context, lines):
        """Takes new output lines; True once the process has ended."""
        settings = context.scene.sunlapse
        for line in lines:
            if line is None:
                return True
            progress = progress_of(line)
            if progress:
                done, total = progress
                settings.progress = f"{done}/{total}"
                context.window_manager.progress_update(done / total)
                if bpy.app.background:
                    print(f"sunlapse addon: progress {done}/{total}", flush=True)
                elif context.workspace:
                    context.workspace.status_text_set(f"sunlapse bake: {line.split(':', 1)[-1].strip()}")
        return False

    def finish(self, context):
        code = self.bake.process.wait()
        context.window_manager.progress_end()
        if context.workspace and not bpy.app.background:
            context.workspace.status_text_set(None)
        settings = context.scene.sunlapse
        if code != 0:
            settings.status = f"failed ({code})"
            tail = " | ".join(self.bake.tail[-2:])
            self.report({"ERROR"}, f"sunlapse bake failed with exit status {code}: {tail}")
            return {"CANCELLED"}
        settings.status = "done"
        self.report({"INFO"}, f"sunlapse bake done: {absolute(settings.bake_dir)}")
        return {"FINISHED"}

    def execute(self, context):
        try:
            self.start(context)
        except (SpecError, OSError) as error:
            self.report({"ERROR"}, f"sunlapse: {error}")
            return {"CANCELLED"}
        if bpy.app.background:
            while not self.handle(context, self.bake.drain(block=True)):
                pass
            return self.finish(context)
        self.timer = context.window_manager.event_timer_add(0.25, window=context.window)
        context.window_manager.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type == "ESC":
            self.bake.process.terminate()
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        if not self.handle(context, self.bake.drain()):
            return {"RUNNING_MODAL"}
        context.window_manager.event_timer_remove(self.timer)
        return self.finish(context)


class SUNLAPSE_PT_panel(bpy.types.Panel):
    bl_label = "sunlapse"
    bl_idname = "SUNLAPSE_PT_panel"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "sunlapse"

    def draw(self, context):
        settings = context.scene.sunlapse
        layout = self.layout
        col = layout.column(align=True)
        col.label(text="Place")
        col.prop(settings, "latitude")
        col.prop(settings, "longitude")
        col.prop(settings, "utc_offset_hours")
        col = layout.column(align=True)
        col.label(text="Day")
        col.prop(settings, "date")
        col.prop(settings, "first_hour")
        col.prop(settings, "last_hour")
        col.prop(settings, "step_minutes")
        col = layout.column(align=True)
        col.label(text="Render")
        row = col.row(align=True)
        row.prop(settings, "width")
        row.prop(settings, "height")
        col.prop(settings, "samples")
        col.prop(settings, "bounces")
        col.prop(settings, "renderer")
        col.prop(settings, "mode")
        col.prop(settings, "camera")
        col = layout.column(align=True)
        col.prop(settings, "spec_path")
        col.prop(settings, "bake_dir")
        row = layout.row(align=True)
        row.prop(settings, "adaptive")
        row.prop(settings, "replace_changed")
        row = layout.row(align=True)
        row.operator(SUNLAPSE_OT_write_spec.bl_idname)
        row.operator(SUNLAPSE_OT_bake.bl_idname)
        if settings.status:
            layout.label(text=f"Bake: {settings.status} {settings.progress}")


CLASSES = (SunlapseSettings, SunlapsePreferences, SUNLAPSE_OT_write_spec, SUNLAPSE_OT_bake, SUNLAPSE_PT_panel)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.sunlapse = PointerProperty(type=SunlapseSettings)


def unregister():
    del bpy.types.Scene.sunlapse
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
