"""Helpers of scripts/measure_cubemap.sh (docs/cubemap.md, "Figures at the demo size").

    python3 cubemap_views.py eye SCENE.glb CAMERA
        prints the named camera node's translation X,Y,Z (glTF world axes)
    python3 cubemap_views.py target X,Y,Z YAW PITCH
        prints eye + d(yaw, pitch), d = (sin yaw cos pitch, sin pitch, -cos yaw cos pitch)
        (the runtime's view direction, core/include/sunlapse/cubemap.h)
    python3 cubemap_views.py camera SCENE.glb OUT.glb X,Y,Z YAW PITCH YFOV NAME
        SCENE.glb plus a perspective camera node NAME at X,Y,Z looking along
        d(yaw, pitch), up glTF +Y (blender_reference.py's place_camera), vertical
        field of view YFOV degrees: a screen bake through it gives Cycles' own
        direct, gi and sky at the rotated view (the error budget's terms)
    blender -b --factory-startup -noaudio -P cubemap_views.py -- mix OUT.exr W1 A.exr [W2 B.exr]...
        OUT = sum of Wi Ai (float RGB; inside Blender, whose EXR reader blender_exr uses)

A glTF edit keeps the binary chunk as it is and appends to the JSON chunk:
nodes, cameras and the scene's node list only grow, so every index in the
file stays valid.
"""

import json
import math
import os
import struct
import sys

GLB_MAGIC, GLB_JSON = 0x46546C67, 0x4E4F534A


def read_glb(path):
    data = open(path, "rb").read()
    magic, version, _ = struct.unpack("<III", data[:12])
    length, kind = struct.unpack("<II", data[12:20])
    if magic != GLB_MAGIC or version != 2 or kind != GLB_JSON:
        raise SystemExit(f"cubemap_views.py: {path}: not a binary glTF 2.0 file")
    return json.loads(data[20:20 + length]), data[20 + length:]


def write_glb(path, gltf, rest):
    text = json.dumps(gltf).encode()
    text += b" " * (-len(text) % 4)  # chunks are 4-byte aligned; JSON pads with spaces
    body = struct.pack("<II", len(text), GLB_JSON) + text + rest
    temporary = f"{path}.tmp-{os.getpid()}"
    with open(temporary, "wb") as f:
        f.write(struct.pack("<III", GLB_MAGIC, 2, 12 + len(body)) + body)
    os.replace(temporary, path)


def vector(text):
    v = [float(c) for c in text.split(",")]
    if len(v) != 3:
        raise SystemExit(f"cubemap_views.py: '{text}': expected X,Y,Z")
    return v


def view_direction(yaw_deg, pitch_deg):
    y, p = math.radians(yaw_deg), math.radians(pitch_deg)
    return (math.sin(y) * math.cos(p), math.sin(p), -math.cos(y) * math.cos(p))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def normalized(a):
    length = math.sqrt(sum(c * c for c in a))
    return tuple(c / length for c in a)


def quaternion_of_columns(x, y, z):
    """(x, y, z, w) of the rotation whose matrix has columns x, y, z."""
    m = [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]
    w = math.sqrt(max(0.0, 1 + m[0][0] + m[1][1] + m[2][2])) / 2
    qx = math.copysign(math.sqrt(max(0.0, 1 + m[0][0] - m[1][1] - m[2][2])) / 2, m[2][1] - m[1][2])
    qy = math.copysign(math.sqrt(max(0.0, 1 - m[0][0] + m[1][1] - m[2][2])) / 2, m[0][2] - m[2][0])
    qz = math.copysign(math.sqrt(max(0.0, 1 - m[0][0] - m[1][1] + m[2][2])) / 2, m[1][0] - m[0][1])
    return [qx, qy, qz, w]


def eye(scene, camera):
    gltf, _ = read_glb(scene)
    node = next((n for n in gltf["nodes"] if n.get("name") == camera), None)
    if node is None:
        raise SystemExit(f"cubemap_views.py: {scene}: no node named '{camera}'")
    print(",".join(f"{v:.6f}" for v in node.get("translation", [0, 0, 0])))


def target(position, yaw, pitch):
    e = vector(position)
    d = view_direction(float(yaw), float(pitch))
    print(",".join(f"{a + b:.6f}" for a, b in zip(e, d)))


def camera(scene, out, position, yaw, pitch, yfov, name):
    gltf, rest = read_glb(scene)
    forward = view_direction(float(yaw), float(pitch))
    if abs(forward[1]) > 0.9999:
        raise SystemExit("cubemap_views.py: camera: pitch +-90 has no up from glTF +Y")
    right = normalized(cross(forward, (0.0, 1.0, 0.0)))
    up = cross(right, forward)
    # A glTF camera looks down its local -Z with +Y up.
    rotation = quaternion_of_columns(right, up, tuple(-c for c in forward))
    gltf.setdefault("cameras", []).append({
        "type": "perspective",
        "perspective": {"yfov": math.radians(float(yfov)), "znear": 0.01, "zfar": 1000.0}})
    gltf["nodes"].append({"name": name, "camera": len(gltf["cameras"]) - 1,
                          "translation": vector(position), "rotation": rotation})
    gltf["scenes"][gltf.get("scene", 0)].setdefault("nodes", []).append(len(gltf["nodes"]) - 1)
    write_glb(out, gltf, rest)


def mix(out, *terms):
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..",
                                    "bake_scripts"))
    import blender_exr  # inside Blender only: it reads EXRs through bpy

    if not terms or len(terms) % 2:
        raise SystemExit("cubemap_views.py: mix OUT.exr W1 A.exr [W2 B.exr]...")
    total = None
    for weight, path in zip(terms[0::2], terms[1::2]):
        term = float(weight) * blender_exr.read_rgb(path)
        if total is not None and term.shape != total.shape:
            raise SystemExit(f"cubemap_views.py: mix: {path} is {term.shape}, not {total.shape}")
        total = term if total is None else total + term
    blender_exr.write_rgb(out, total.astype("float32"))


def main():
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
    verbs = {"eye": (eye, 2), "target": (target, 3), "camera": (camera, 7), "mix": (mix, None)}
    if not args or args[0] not in verbs:
        raise SystemExit(__doc__)
    verb, count = verbs[args[0]]
    if count is not None and len(args) - 1 != count:
        raise SystemExit(f"cubemap_views.py: {args[0]} takes {count} arguments\n{__doc__}")
    verb(*args[1:])


if __name__ == "__main__":
    main()
