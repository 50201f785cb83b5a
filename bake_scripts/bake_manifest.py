"""The manifest as the renderer scripts read it: loaded and checked, or one
ManifestError naming the file and the key (docs/manifest.md has the keys).

    load_manifest(path)              -> the JSON object
    render_settings(manifest, path)  -> scene, camera, width, height,
                                        samples, bounces, each checked
    require(table, key, kind, where) -> table[key], checked to be of kind:
                                        str, int, float, list, or "rgb"
                                        (three finite numbers)

Plain Python, shared by blender_render.py (inside Blender) and
povray_render.py (outside it), so that both refuse a manifest in the same
words. `sunlapse bake` writes manifests that pass; these checks are for a
command run by hand or by a farm on a manifest edited or torn since.
"""

import json
import math


class ManifestError(Exception):
    """A manifest that cannot be rendered: its message is one line naming
    the file (and the frame) and the key."""


_KINDS = {str: "a string", int: "an integer", float: "a number", list: "a list"}


def require(table, key, kind, where):
    """table[key] checked to be of `kind`, or a ManifestError naming `where`
    and the key. Booleans are not numbers here, though Python's are ints."""
    if key not in table:
        raise ManifestError(f"{where}: missing key '{key}'")
    value = table[key]
    if kind == "rgb":
        if (not isinstance(value, list) or len(value) != 3
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
            raise ManifestError(f"{where}: key '{key}' must be an array of 3 numbers")
        if not all(math.isfinite(v) for v in value):
            raise ManifestError(f"{where}: key '{key}' must be finite")
        return [float(v) for v in value]
    if kind is float:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    elif kind is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
    else:
        ok = isinstance(value, kind)
    if not ok:
        raise ManifestError(f"{where}: key '{key}' must be {_KINDS[kind]}, got {value!r}")
    return value


def load_manifest(path):
    """The manifest's JSON object, or a ManifestError naming the file."""
    try:
        with open(path) as f:
            manifest = json.load(f)
    except OSError as error:
        raise ManifestError(f"{path}: cannot read: {error.strerror}")
    except ValueError as error:  # json.JSONDecodeError, and bytes that are not UTF-8
        raise ManifestError(f"{path}: not JSON: {error}")
    if not isinstance(manifest, dict):
        raise ManifestError(f"{path}: expected a JSON object")
    return manifest


def render_settings(manifest, path):
    """What every renderer needs of a loaded manifest, checked: the scene and
    its camera, the image size, the samples and the bounces."""
    settings = {
        "scene": require(manifest, "scene", str, path),
        "camera": require(manifest, "camera", str, path),
        "width": require(manifest, "width", int, path),
        "height": require(manifest, "height", int, path),
        "samples": require(manifest, "samples", int, path),
        "bounces": require(manifest, "bounces", int, path),
    }
    for key in ("width", "height", "samples"):
        if settings[key] <= 0:
            raise ManifestError(f"{path}: key '{key}' must be positive, got {settings[key]}")
    if settings["bounces"] < 0:
        raise ManifestError(f"{path}: key 'bounces' must be >= 0, got {settings['bounces']}")
    return settings
