"""Converts a binary glTF scene (.glb) into a POV-Ray 3.7 scene include.

    python3 bake_scripts/gltf_to_pov.py scene.glb --camera ViewCamera \
        --width 200 --height 150 -o scene.inc

The include declares the camera `SL_Camera` and places every mesh as a
`mesh2` with normals and a Lambert texture. povray_render.py adds, per frame,
the sun (`sun_light`), the sky (`sky_sphere`) and the global settings.

The .glb is parsed here with json + struct (no glTF library in Blender-free
Python); only what the bake needs is read: triangle meshes (POSITION, NORMAL,
indices), node transforms (matrix or TRS, through the hierarchy), base colour
factors and perspective cameras.

Handedness: glTF is right-handed (+X east, +Y up, -Z north), POV-Ray is
left-handed. Negating z maps one onto the other as a mirror of the world;
mirroring the camera's right, up and forward vectors with it gives the same
image, not a mirrored one, because POV-Ray puts `right` on the image's right
whatever the handedness (see docs/materials.md, POV-Ray section).

Units: POV-Ray's diffuse finish gives pigment x light colour x cos(theta).
Blender's sun of irradiance E W/m^2 on a white Lambert surface facing it gives
radiance E/pi. So the sun's light colour is E/pi, and a uniform sky of
horizontal irradiance E_sky has radiance E_sky/pi; pixel values are then
radiance in W/(m^2 sr) in both renderers.
"""

import argparse
import json
import math
import os
import struct
import sys

import temporaries

GLB_MAGIC = 0x46546C67  # "glTF"
CHUNK_JSON = 0x4E4F534A
CHUNK_BIN = 0x004E4942

COMPONENT_FORMATS = {5120: "b", 5121: "B", 5122: "h", 5123: "H", 5125: "I", 5126: "f"}
TYPE_SIZES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
TRIANGLES = 4


class ConversionError(Exception):
    """Bad input: the message names the file and what is wrong."""


def read_glb(path):
    with open(path, "rb") as f:
        data = f.read()
    if len(data) < 20:
        raise ConversionError(f"{path}: too short to be a .glb")
    magic, version, length = struct.unpack_from("<III", data, 0)
    if magic != GLB_MAGIC or version != 2:
        raise ConversionError(f"{path}: not a binary glTF 2.0 file (.glb)")
    offset = 12
    document, binary = None, b""
    while offset + 8 <= min(length, len(data)):
        chunk_length, chunk_type = struct.unpack_from("<II", data, offset)
        chunk = data[offset + 8:offset + 8 + chunk_length]
        if chunk_type == CHUNK_JSON:
            document = json.loads(chunk.decode("utf-8"))
        elif chunk_type == CHUNK_BIN:
            binary = chunk
        offset += 8 + chunk_length
    if document is None:
        raise ConversionError(f"{path}: no JSON chunk")
    return document, binary


def read_accessor(document, binary, index, path):
    accessor = document["accessors"][index]
    if "bufferView" not in accessor:
        raise ConversionError(f"{path}: accessor {index} has no bufferView (sparse accessors are not supported)")
    if accessor.get("normalized") or "sparse" in accessor:
        raise ConversionError(f"{path}: accessor {index} is normalized or sparse (not supported)")
    view = document["bufferViews"][accessor["bufferView"]]
    if view.get("buffer", 0) != 0:
        raise ConversionError(f"{path}: accessor {index} uses an external buffer (only .glb is supported)")
    fmt = COMPONENT_FORMATS[accessor["componentType"]]
    size = TYPE_SIZES[accessor["type"]]
    element_bytes = struct.calcsize("<" + fmt * size)
    stride = view.get("byteStride", element_bytes)
    start = view.get("byteOffset", 0) + accessor.get("byteOffset", 0)
    unpack = struct.Struct("<" + fmt * size).unpack_from
    count = accessor["count"]
    if start + stride * (count - 1) + element_bytes > len(binary):
        raise ConversionError(f"{path}: accessor {index} runs past the end of the binary chunk")
    return [unpack(binary, start + i * stride) for i in range(count)]


# 4x4 matrices as row-major lists of 16 floats; vectors as tuples.
def mat_mul(a, b):
    return [sum(a[r * 4 + k] * b[k * 4 + c] for k in range(4)) for r in range(4) for c in range(4)]


def node_local_matrix(node):
    if "matrix" in node:
        m = node["matrix"]  # glTF stores column-major
        return [m[c * 4 + r] for r in range(4) for c in range(4)]
    tx, ty, tz = node.get("translation", (0.0, 0.0, 0.0))
    qx, qy, qz, qw = node.get("rotation", (0.0, 0.0, 0.0, 1.0))
    sx, sy, sz = node.get("scale", (1.0, 1.0, 1.0))
    rotation = [
        1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw),
        2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw),
        2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy),
    ]
    m = [0.0] * 16
    for r in range(3):
        m[r * 4 + 0] = rotation[r * 3 + 0] * sx
        m[r * 4 + 1] = rotation[r * 3 + 1] * sy
        m[r * 4 + 2] = rotation[r * 3 + 2] * sz
    m[3], m[7], m[11], m[15] = tx, ty, tz, 1.0
    return m


def transform_point(m, p):
    return tuple(m[r * 4] * p[0] + m[r * 4 + 1] * p[1] + m[r * 4 + 2] * p[2] + m[r * 4 + 3] for r in range(3))


def transform_direction(m, v):
    return tuple(m[r * 4] * v[0] + m[r * 4 + 1] * v[1] + m[r * 4 + 2] * v[2] for r in range(3))


def normal_matrix(m):
    """Inverse transpose of the upper 3x3, as a 4x4 without translation."""
    a = [m[r * 4 + c] for r in range(3) for c in range(3)]
    cof = [
        a[4] * a[8] - a[5] * a[7], a[5] * a[6] - a[3] * a[8], a[3] * a[7] - a[4] * a[6],
        a[2] * a[7] - a[1] * a[8], a[0] * a[8] - a[2] * a[6], a[1] * a[6] - a[0] * a[7],
        a[1] * a[5] - a[2] * a[4], a[2] * a[3] - a[0] * a[5], a[0] * a[4] - a[1] * a[3],
    ]
    det = a[0] * cof[0] + a[1] * cof[1] + a[2] * cof[2]
    if abs(det) < 1e-20:
        det = 1.0
    # inverse = cofactor^T / det, so inverse transpose = cofactor / det.
    n = [0.0] * 16
    for r in range(3):
        for c in range(3):
            n[r * 4 + c] = cof[r * 3 + c] / det
    n[15] = 1.0
    return n


def normalize(v):
    length = math.sqrt(sum(x * x for x in v))
    return tuple(x / length for x in v) if length > 0 else v


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def to_pov(v):
    """glTF (right-handed) to POV-Ray (left-handed): mirror z."""
    return (v[0], v[1], -v[2])


def pov_vector(v):
    return "<%.9g, %.9g, %.9g>" % tuple(v)


def walk_nodes(document):
    """Yields (node, world matrix) for every node of the default scene."""
    scene_index = document.get("scene", 0)
    scenes = document.get("scenes") or [{"nodes": list(range(len(document.get("nodes", []))))}]
    identity = [1.0 if r == c else 0.0 for r in range(4) for c in range(4)]
    stack = [(i, identity) for i in scenes[scene_index].get("nodes", [])]
    while stack:
        index, parent = stack.pop()
        node = document["nodes"][index]
        world = mat_mul(parent, node_local_matrix(node))
        yield node, world
        stack.extend((child, world) for child in node.get("children", []))


class Scene:
    """The converted scene: POV text for meshes and camera, and its bounds (POV axes)."""

    def __init__(self):
        self.meshes_pov = []
        self.camera_pov = None
        self.bounds_min = [math.inf] * 3
        self.bounds_max = [-math.inf] * 3
        self.warnings = []

    def centre(self):
        return tuple((a + b) / 2 for a, b in zip(self.bounds_min, self.bounds_max))

    def radius(self):
        return 0.5 * math.sqrt(sum((b - a) ** 2 for a, b in zip(self.bounds_min, self.bounds_max)))


def base_colour_texture(document, binary, material_index, texture_dir, scene, path):
    """Writes the material's base colour texture (PNG or JPEG, from the .glb's
    binary chunk) into texture_dir once; returns (file name, POV image type,
    TEXCOORD set), or None when the material has none."""
    if material_index is None:
        return None
    pbr = document["materials"][material_index].get("pbrMetallicRoughness", {})
    info = pbr.get("baseColorTexture")
    if info is None:
        return None
    texture = document["textures"][info["index"]]
    source = texture.get("source")
    image = document["images"][source] if source is not None else {}
    kind = {"image/png": ("png", "png"), "image/jpeg": ("jpeg", "jpg")}.get(image.get("mimeType"))
    if "bufferView" not in image or kind is None or texture_dir is None:
        scene.warnings.append(f"material {material_index}: base colour texture ignored "
                              "(not an embedded PNG/JPEG), factor used")
        return None
    name = "texture%d.%s" % (source, kind[1])
    target = os.path.join(texture_dir, name)
    if not os.path.exists(target):
        view = document["bufferViews"][image["bufferView"]]
        start = view.get("byteOffset", 0)
        with open(target, "wb") as f:
            f.write(binary[start:start + view["byteLength"]])
    return name, kind[0], info.get("texCoord", 0)


def material_pov(document, index, texture=None):
    """Lambert: the glTF base colour (factor, times the texture when there is
    one) as pigment; no specular, no ambient."""
    colour = (1.0, 1.0, 1.0)
    if index is not None:
        pbr = document["materials"][index].get("pbrMetallicRoughness", {})
        colour = tuple(pbr.get("baseColorFactor", (1.0, 1.0, 1.0, 1.0))[:3])
    if texture is None:
        return ("texture { pigment { rgb %s } finish { diffuse 1 ambient 0 emission 0 "
                "specular 0 phong 0 reflection 0 } }" % pov_vector(colour))
    name, kind, _ = texture
    # POV-Ray cannot multiply an image map by a colour; a grey factor (the
    # usual white) becomes the diffuse weight, a coloured one its mean.
    weight = sum(colour) / 3.0
    # glTF textures are sRGB-encoded; POV-Ray decodes them with `gamma srgb`.
    return ('texture { uv_mapping pigment { image_map { %s "%s" gamma srgb interpolate 2 } } '
            "finish { diffuse %.7g ambient 0 emission 0 specular 0 phong 0 reflection 0 } }"
            % (kind, name, weight))


def camera_pov(node, world, camera, width, height):
    yfov = camera["perspective"]["yfov"]
    aspect = width / height
    position = to_pov(transform_point(world, (0.0, 0.0, 0.0)))
    forward = normalize(to_pov(transform_direction(world, (0.0, 0.0, -1.0))))
    right = to_pov(transform_direction(world, (1.0, 0.0, 0.0)))
    # Exactly perpendicular (POV-Ray warns otherwise). The mirror made the
    # basis left-handed, right x up = forward, so up = forward x right.
    right = normalize(tuple(r - dot(right, forward) * f for r, f in zip(right, forward)))
    up = cross(forward, right)
    # POV's `angle` is the horizontal field of view; keep glTF's vertical one.
    angle_deg = math.degrees(2.0 * math.atan(aspect * math.tan(yfov / 2.0)))
    return ("#declare SL_Camera = camera {\n  perspective\n  location %s\n  right %s\n  up %s\n"
            "  direction %s\n  angle %.7g\n}\n" % (
                pov_vector(position), pov_vector(tuple(aspect * x for x in right)),
                pov_vector(up), pov_vector(forward), angle_deg))


def convert(path, camera_name, width, height, texture_dir=None):
    """The scene in POV-Ray terms; base colour textures are written into
    texture_dir (the folder of the include; None: textures are ignored)."""
    document, binary = read_glb(path)
    scene = Scene()
    for node, world in walk_nodes(document):
        if "camera" in node and node.get("name") == camera_name:
            camera = document["cameras"][node["camera"]]
            if camera.get("type") != "perspective":
                raise ConversionError(f"{path}: camera '{camera_name}' is not perspective")
            scene.camera_pov = camera_pov(node, world, camera, width, height)
        if "mesh" not in node:
            continue
        nworld = normal_matrix(world)
        mesh = document["meshes"][node["mesh"]]
        for p, primitive in enumerate(mesh["primitives"]):
            label = f"{node.get('name', '?')} primitive {p}"
            if primitive.get("mode", TRIANGLES) != TRIANGLES:
                scene.warnings.append(f"{label}: not triangles, skipped")
                continue
            attributes = primitive["attributes"]
            positions = [to_pov(transform_point(world, v))
                         for v in read_accessor(document, binary, attributes["POSITION"], path)]
            normals = None
            if "NORMAL" in attributes:
                normals = [normalize(to_pov(transform_direction(nworld, v)))
                           for v in read_accessor(document, binary, attributes["NORMAL"], path)]
            if "indices" in primitive:
                indices = [i[0] for i in read_accessor(document, binary, primitive["indices"], path)]
            else:
                indices = list(range(len(positions)))
            if len(indices) % 3 or not indices:
                scene.warnings.append(f"{label}: no whole triangles, skipped")
                continue
            if max(indices) >= len(positions):
                raise ConversionError(f"{path}: {label}: index past the vertex count")
            for v in positions:
                for k in range(3):
                    scene.bounds_min[k] = min(scene.bounds_min[k], v[k])
                    scene.bounds_max[k] = max(scene.bounds_max[k], v[k])
            material = primitive.get("material")
            texture = base_colour_texture(document, binary, material, texture_dir, scene, path)
            uvs = None
            if texture is not None:
                uv_key = "TEXCOORD_%d" % texture[2]
                if uv_key in attributes:
                    # glTF's v runs down the image, POV-Ray's up.
                    uvs = [(u, 1.0 - v) for u, v in read_accessor(document, binary, attributes[uv_key], path)]
                else:
                    scene.warnings.append(f"{label}: textured but no {uv_key}, factor used")
                    texture = None
            if texture is not None:
                pbr = document["materials"][material].get("pbrMetallicRoughness", {})
                factor = pbr.get("baseColorFactor", (1.0, 1.0, 1.0, 1.0))[:3]
                if max(factor) - min(factor) > 1e-6:
                    scene.warnings.append(f"{label}: coloured factor on a texture approximated by its mean")
            lines = [f"// {label}", "mesh2 {", "  vertex_vectors { %d," % len(positions)]
            lines.append(",\n".join("    " + pov_vector(v) for v in positions))
            lines.append("  }")
            if normals is not None:
                lines.append("  normal_vectors { %d," % len(normals))
                lines.append(",\n".join("    " + pov_vector(n) for n in normals))
                lines.append("  }")
            if uvs is not None:
                lines.append("  uv_vectors { %d," % len(uvs))
                lines.append(",\n".join("    <%.9g, %.9g>" % uv for uv in uvs))
                lines.append("  }")
            faces = ",\n".join("    <%d, %d, %d>" % tuple(indices[i:i + 3])
                               for i in range(0, len(indices), 3))
            lines.append("  face_indices { %d,\n%s\n  }" % (len(indices) // 3, faces))
            if uvs is not None:
                lines.append("  uv_indices { %d,\n%s\n  }" % (len(indices) // 3, faces))
            lines.append("  " + material_pov(document, material, texture))
            lines.append("}")
            scene.meshes_pov.append("\n".join(lines))
    if scene.camera_pov is None:
        raise ConversionError(f"{path}: no perspective camera node named '{camera_name}'")
    if not scene.meshes_pov:
        raise ConversionError(f"{path}: no triangle meshes")
    return scene


def scene_include(scene, source):
    return (f"// Generated by bake_scripts/gltf_to_pov.py from {os.path.basename(source)}.\n"
            "// POV-Ray axes: glTF's with z negated (left-handed).\n"
            + scene.camera_pov + "\n" + "\n".join(scene.meshes_pov) + "\n")


def sun_light(scene, direction_gltf, irradiance_w_m2):
    """A parallel light along the manifest's sun direction, colour E/pi (see the module doc).

    POV-Ray casts shadows only from objects between the light's location and
    the surface, so the location sits well outside the scene's bounds."""
    direction = normalize(to_pov(direction_gltf))
    centre = scene.centre()
    distance = 10.0 * scene.radius() + 100.0
    location = tuple(c + distance * d for c, d in zip(centre, direction))
    colour = tuple(e / math.pi for e in irradiance_w_m2)
    return ("light_source {\n  %s\n  color rgb %s\n  parallel\n  point_at %s\n}\n"
            % (pov_vector(location), pov_vector(colour), pov_vector(centre)))


def sky_sphere(sky_irradiance_w_m2):
    """A uniform emitting sky of radiance E_sky/pi (horizontal irradiance E_sky)."""
    colour = tuple(e / math.pi for e in sky_irradiance_w_m2)
    return "sky_sphere { pigment { rgb %s } }\n" % pov_vector(colour)


def write_atomically(path, text):
    """Write text to path through a temporary beside it, named by this
    machine and process as the bake's are (temporaries.py), so a killed or
    failed run leaves the old file whole and no half-written one."""
    folder, name = os.path.split(os.path.abspath(path))
    temporary = os.path.join(folder, f".tmp-{temporaries.owner()}-{name}")
    try:
        with open(temporary, "w") as f:
            f.write(text)
        os.replace(temporary, path)
    except OSError:
        try:
            os.remove(temporary)
        except OSError:
            pass
        raise


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("glb")
    parser.add_argument("--camera", required=True)
    parser.add_argument("--width", type=int, required=True)
    parser.add_argument("--height", type=int, required=True)
    parser.add_argument("-o", "--out", required=True)
    args = parser.parse_args()
    try:
        scene = convert(args.glb, args.camera, args.width, args.height,
                        os.path.dirname(os.path.abspath(args.out)))
    except (ConversionError, OSError, KeyError, ValueError) as e:
        print(f"gltf_to_pov: error: {e}", file=sys.stderr)
        return 2
    for warning in scene.warnings:
        print(f"gltf_to_pov: warning: {warning}", file=sys.stderr)
    try:
        write_atomically(args.out, scene_include(scene, args.glb))
    except OSError as e:
        print(f"gltf_to_pov: error: {args.out}: cannot write: {e.strerror}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
