"""Drives the sunlapse add-on's Bake operator the way a user does, in Blender
with its UI (under xvfb-run), for AddonBakeTest:

    xvfb-run -a blender --factory-startup -noaudio -P tests/data/addon_ui_driver.py -- \
        --spec DIR/day.json --bake-dir DIR/bake --binary FAKE

Invokes Bake from a 3D view (a modal operator with a timer), then prints
`addon_ui_driver: status STATUS PROGRESS` every 0.25 s until the bake ends,
and quits.
"""

import os
import sys

import addon_utils
import bpy

argv = sys.argv[sys.argv.index("--") + 1:]
options = dict(zip(argv[::2], argv[1::2]))

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bake_scripts"))
addon_utils.enable("sunlapse_addon", default_set=True, handle_error=None)
bpy.context.preferences.addons["sunlapse_addon"].preferences.binary = options["--binary"]
settings = bpy.context.scene.sunlapse
settings.spec_path = options["--spec"]
settings.bake_dir = options["--bake-dir"]
settings.width, settings.height = 32, 24
state = {"invoked": False, "ticks": 0}


def tick():
    state["ticks"] += 1
    if not state["invoked"]:
        window = bpy.context.window_manager.windows[0]
        area = next(a for a in window.screen.areas if a.type == "VIEW_3D")
        with bpy.context.temp_override(window=window, area=area):
            result = bpy.ops.sunlapse.bake("INVOKE_DEFAULT")
        print(f"addon_ui_driver: invoke {sorted(result)[0]}", flush=True)
        state["invoked"] = True
        return 0.25
    print(f"addon_ui_driver: status {settings.status} {settings.progress}", flush=True)
    # 240 ticks: a minute; the fake binary needs a few seconds.
    if settings.status == "done" or settings.status.startswith("failed") or state["ticks"] > 240:
        bpy.ops.wm.quit_blender()
        return None
    return 0.25


bpy.app.timers.register(tick, first_interval=1.0)
