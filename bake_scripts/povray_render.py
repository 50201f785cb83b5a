"""Renders bake frames with POV-Ray 3.7; the same interface as blender_render.py.

    python3 bake_scripts/povray_render.py --manifest DIR/manifest.json --out DIR \
        --frames 0,1,2 [--sky] [--threads N]

Writes DIR/direct/NNNN.exr (sun only, radiosity off, no ambient), DIR/gi/NNNN.exr
(sun with radiosity, `bounces` diffuse bounces) and with --sky DIR/sky.exr (the
uniform sky at scale 1, radiosity on, no sun); each is rendered into a work
folder inside DIR and renamed into place, so a reader never sees half a file.
Prints `sunlapse: done frame N direct+gi SECONDS` per frame and exits non-zero
on the first failure. `sunlapse bake` runs this; see docs/bake.md.

Quality settings (documented in docs/materials.md, POV-Ray section):
  antialiasing: adaptive (method 2), threshold 0.01, depth from samples
  radiosity: count = max(35, 4 x samples), error_bound 0.5,
  recursion_limit = bounces (the sky: bounces + 1), nearest_count 10, pretrace from 0.08 to
  2 pixels, brightness 1 (so indirect light keeps the sun's units).
"""

import argparse
import ctypes
import math
import os
import shutil
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gltf_to_pov  # noqa: E402
import temporaries  # noqa: E402
from bake_manifest import ManifestError, load_manifest, render_settings, require  # noqa: E402

PR_SET_PDEATHSIG = 1


def die_with_parent():
    """Runs in the POV-Ray child before exec: it dies when this script dies
    (so a bake killed with SIGKILL leaves no renderer behind)."""
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except OSError:
        pass


def parse_args():
    parser = argparse.ArgumentParser(prog="povray_render.py")
    parser.add_argument("--manifest", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--frames", default="", help="comma-separated frame indices")
    parser.add_argument("--sky", action="store_true")
    parser.add_argument("--threads", type=int, default=0)
    args = parser.parse_args()
    try:
        args.frame_list = [int(f) for f in args.frames.split(",") if f.strip()]
    except ValueError:
        parser.error(f"--frames: not a list of integers: {args.frames!r}")
    return args


def antialias_depth(samples):
    # Method 2 with depth d shoots up to (2^d + 1)^2 rays per pixel: 16 samples -> 2, 64 -> 3.
    return max(1, min(5, math.ceil(math.log2(max(samples, 2)) / 2)))


def global_settings(manifest, radiosity, sky=False):
    text = "global_settings {\n  assumed_gamma 1.0\n  max_trace_level 10\n  ambient_light 0\n"
    if radiosity:
        # Radiosity's levels are gathers. The sun is a light source, whose
        # direct light POV-Ray computes without them, so `bounces` levels are
        # its first `bounces` bounces. The sky lights the scene only through
        # radiosity: its first level is the sky's direct light, and it needs
        # one level more for as many bounces (Cycles' max_bounces counts the
        # sky's direct light as none). POV-Ray allows 20 levels at most.
        levels = max(1, min(20, manifest["bounces"] + (1 if sky else 0)))
        count = max(35, 4 * manifest["samples"])
        # Pretrace down to about two pixels: finer costs time, coarser blotches.
        pretrace_end = max(0.001, min(0.08, 2.0 / manifest["width"]))
        text += (
            "  radiosity {\n"
            f"    count {count}\n"
            "    error_bound 0.5\n"
            f"    recursion_limit {levels}\n"
            "    nearest_count 10\n"
            "    low_error_factor 0.5\n"
            "    gray_threshold 0\n"
            "    minimum_reuse 0.015\n"
            "    maximum_reuse 0.2\n"
            "    pretrace_start 0.08\n"
            f"    pretrace_end {pretrace_end:.4g}\n"
            "    brightness 1\n"
            "    adc_bailout 0.001\n"
            "    always_sample off\n"
            "    normal off\n"
            "    media off\n"
            "  }\n")
    return text + "}\n"


def frame_pov(manifest, scene, frame=None, radiosity=False, sky=False):
    text = "#version 3.7;\n" + global_settings(manifest, radiosity, sky)
    text += '#include "scene.inc"\ncamera { SL_Camera }\nbackground { rgb 0 }\n'
    if frame is not None and any(e > 0 for e in frame["sun_irradiance"]):
        text += gltf_to_pov.sun_light(scene, frame["sun_direction"], frame["sun_irradiance"])
    if sky:
        text += gltf_to_pov.sky_sphere(manifest["sky_irradiance"])
    return text


def render(manifest, work, name, pov_text, threads):
    """Renders pov_text in `work` (POV-Ray may write only below its current
    folder) to work/name.exr; returns that path and the seconds it took."""
    pov_path = os.path.join(work, name + ".pov")
    with open(pov_path, "w") as f:
        f.write(pov_text)
    depth = antialias_depth(manifest["samples"])
    command = ["povray", f"+I{name}.pov", f"+O{name}.exr", "+FE", "-UA",
               f"+W{manifest['width']}", f"+H{manifest['height']}", "-D", "-P",
               "+A0.01", "+AM2", f"+R{depth}", "-J", "-V"]
    if threads > 0:
        command.append(f"+WT{threads}")
    start = time.monotonic()
    result = subprocess.run(command, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            preexec_fn=die_with_parent)
    seconds = time.monotonic() - start
    output = os.path.join(work, name + ".exr")
    if result.returncode != 0 or not os.path.exists(output):
        sys.stdout.write(result.stdout.decode("utf-8", "replace"))
        raise RuntimeError(f"povray failed on {name}.pov (exit status {result.returncode})")
    return output, seconds


def read_manifest(path):
    """The manifest, its render settings checked (bake_manifest.py, as
    blender_render.py checks them): a ManifestError naming the file and the
    key otherwise. Only the screen mode without probes is POV-Ray's to bake
    (sunlapse bake refuses the rest; this is for a command run by hand or by
    a farm)."""
    manifest = load_manifest(path)
    render_settings(manifest, path)
    require(manifest, "frames", list, path)
    mode = manifest.get("mode", "screen")
    if mode != "screen":
        raise ManifestError(f"{path}: mode \"{mode}\" is baked by blender only")
    if manifest.get("probes"):
        raise ManifestError(f"{path}: probes are baked by blender only")
    return manifest


def failed(what):
    """The script's one error line, on stderr; the exit status to return."""
    print(f"povray_render: error: {what}", file=sys.stderr, flush=True)
    return 1


def main():
    args = parse_args()
    if not args.frame_list and not args.sky:
        return failed("nothing to render: give --frames and/or --sky")
    try:
        manifest = read_manifest(args.manifest)
    except ManifestError as e:
        return failed(e)
    out = os.path.abspath(args.out)
    work = os.path.join(out, "povray", "work-" + temporaries.owner())
    os.makedirs(work, exist_ok=True)
    os.makedirs(os.path.join(out, "direct"), exist_ok=True)
    os.makedirs(os.path.join(out, "gi"), exist_ok=True)
    try:
        try:
            scene = gltf_to_pov.convert(manifest["scene"], manifest["camera"], manifest["width"],
                                        manifest["height"], texture_dir=work)
        except OSError as e:
            if e.filename != manifest["scene"]:
                raise
            # A farm node that does not see the scene at the manifest's path.
            raise RuntimeError(f"{args.manifest}: scene: cannot read {manifest['scene']}: "
                               f"{e.strerror}")
        for warning in scene.warnings:
            print(f"povray_render: warning: {warning}")
        with open(os.path.join(work, "scene.inc"), "w") as f:
            f.write(gltf_to_pov.scene_include(scene, manifest["scene"]))
        frames = {f["index"]: f for f in manifest["frames"]}
        for index in args.frame_list:
            if index not in frames:
                raise RuntimeError(f"frame {index} is not in {args.manifest}")
            frame = frames[index]
            direct, direct_s = render(manifest, work, "direct",
                                      frame_pov(manifest, scene, frame), args.threads)
            if manifest["bounces"] == 0:
                # No bounce: the full light is the direct light (radiosity's
                # recursion_limit cannot go below 1).
                gi, gi_s = os.path.join(work, "gi.exr"), 0.0
                shutil.copyfile(direct, gi)
            else:
                gi, gi_s = render(manifest, work, "gi",
                                  frame_pov(manifest, scene, frame, radiosity=True), args.threads)
            os.replace(direct, os.path.join(out, "direct", "%04d.exr" % index))
            os.replace(gi, os.path.join(out, "gi", "%04d.exr" % index))
            print(f"sunlapse: done frame {index} direct+gi {direct_s + gi_s:.2f}", flush=True)
        # After the frames: a failing frame is then the first thing its log reports.
        if args.sky:
            path, seconds = render(manifest, work, "sky", frame_pov(manifest, scene, radiosity=True, sky=True),
                                   args.threads)
            os.replace(path, os.path.join(out, "sky.exr"))
            print(f"sunlapse: done sky {seconds:.2f}", flush=True)
    except KeyError as e:
        return failed(f"{args.manifest}: missing key {e}")
    except (gltf_to_pov.ConversionError, RuntimeError, OSError, ValueError, TypeError) as e:
        return failed(e)
    finally:
        shutil.rmtree(work, ignore_errors=True)
        try:
            os.rmdir(os.path.dirname(work))  # only when no other process works there
        except OSError:
            pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
