// POV-Ray renders a glTF base colour texture as Lambert albedo: a floor quad
// whose texture is sRGB red on its western half and sRGB green on its
// eastern half, lit by a sun straight overhead of irradiance pi (so the
// light colour E/pi is 1 and the radiance is the albedo itself), seen from
// above with north up. Checks the texture's sRGB decoding, the glTF -> POV
// v flip not mattering along u, and east staying on the image's right.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "bake_fixture.h"
#include "sunlapse/image.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using namespace sunlapse::test;

// Writes DIR/floor.glb: the textured quad (x, z in [-1, 1], y = 0) and a
// camera `Top` 2 m above it looking down, north (-Z) up. The texture is 6x1
// texels, three red then three green, so that bilinear filtering (which
// wraps around, glTF's default REPEAT) leaves u in [1/12, 5/12] pure red.
constexpr const char* kMakeFloor = R"PY(
import json, struct, sys, zlib
def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 6, 1, 8, 2, 0, 0, 0))
       + chunk(b"IDAT", zlib.compress(b"\x00" + bytes([188, 0, 0] * 3 + [0, 188, 0] * 3)))
       + chunk(b"IEND", b""))
positions = [(-1, 0, -1), (1, 0, -1), (1, 0, 1), (-1, 0, 1)]
blob = b"".join(struct.pack("<3f", *p) for p in positions)
blob += b"".join(struct.pack("<3f", 0, 1, 0) for p in positions)
blob += b"".join(struct.pack("<2f", (p[0] + 1) / 2, (p[2] + 1) / 2) for p in positions)
blob += struct.pack("<6H", 0, 1, 2, 0, 2, 3) + b"\0\0"
offset_png = len(blob)
blob += png
blob += b"\0" * (-len(blob) % 4)
views = [(0, 48), (48, 48), (96, 32), (128, 12), (offset_png, len(png))]
doc = {
    "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
    "nodes": [{"name": "Floor", "mesh": 0},
              {"name": "Top", "camera": 0, "translation": [0, 2, 0],
               "rotation": [-0.70710678, 0, 0, 0.70710678]}],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                                "indices": 3, "material": 0}]}],
    "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1],
                                            "baseColorTexture": {"index": 0}}}],
    "textures": [{"source": 0}], "images": [{"bufferView": 4, "mimeType": "image/png"}],
    "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
         "min": [-1, 0, -1], "max": [1, 0, 1]},
        {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
        {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}],
    "bufferViews": [{"buffer": 0, "byteOffset": o, "byteLength": n} for o, n in views],
    "buffers": [{"byteLength": len(blob)}]}
text = json.dumps(doc).encode()
text += b" " * (-len(text) % 4)
glb = struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(text) + 8 + len(blob))
glb += struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(blob), 0x004E4942) + blob
open(sys.argv[1], "wb").write(glb)
)PY";

TEST(PovrayTexture, BaseColourTextureIsTheLambertAlbedo) {
    if (!have_program("povray")) GTEST_SKIP() << "povray is not on PATH (Debian package povray)";
    if (!have_program("python3")) GTEST_SKIP() << "python3 is not on PATH (Debian package python3)";
    const fs::path dir = scratch_dir();
    std::ofstream(dir / "make_floor.py") << kMakeFloor;
    RunResult r =
        run_command("python3 " + quoted(dir / "make_floor.py") + " " + quoted(dir / "floor.glb"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    // The renderer script's own input, written by hand: the sun is straight
    // up with irradiance pi (no plan needed).
    std::ofstream(dir / "manifest.json")
        << R"({"scene": ")" << (dir / "floor.glb").string() << R"(",
 "camera": "Top", "width": 48, "height": 48, "samples": 16, "bounces": 1,
 "sky_irradiance": [0, 0, 0],
 "frames": [{"index": 0, "sun_direction": [0, 1, 0],
             "sun_irradiance": [3.14159265, 3.14159265, 3.14159265]}]})";
    r = run_command("python3 " + quoted(source_root() / "bake_scripts" / "povray_render.py") +
                    " --manifest " + quoted(dir / "manifest.json") + " --out " + quoted(dir) +
                    " --frames 0 --threads 1");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.output.find("texture ignored"), std::string::npos) << r.output;
    const Image direct = read_image(dir / "direct" / "0000.exr");
    ASSERT_EQ(direct.width, 48);

    // sRGB 188/255 decodes to linear 0.5029.
    const double c = 188.0 / 255.0;
    const double albedo = std::pow((c + 0.055) / 1.055, 2.4);
    // The camera sees x in [-0.845, 0.845] (2 m up, yfov 0.8): image columns
    // 3..14 are u in [0.12, 0.36], pure red texels; 33..44 pure green.
    const auto mean_rgb = [&](int x0, int x1, int channel) {
        double sum = 0;
        int n = 0;
        for (int y = 8; y < 40; ++y)
            for (int x = x0; x < x1; ++x, ++n) sum += direct.at(x, y, channel);
        return sum / n;
    };
    // 2%: 8-bit texels decoded exactly; what is left is anti-aliasing.
    EXPECT_NEAR(mean_rgb(3, 15, 0), albedo, 0.02 * albedo) << "west (image left) must be red";
    EXPECT_NEAR(mean_rgb(3, 15, 1), 0.0, 0.02 * albedo);
    EXPECT_NEAR(mean_rgb(33, 45, 1), albedo, 0.02 * albedo) << "east (image right) must be green";
    EXPECT_NEAR(mean_rgb(33, 45, 0), 0.0, 0.02 * albedo);
}

// povray_render.py run by hand or by a farm: each bad manifest is one line
// on stderr naming the file and the key, exit status 1, no traceback.
// Before, a manifest that was not JSON or not there gave a traceback, a
// missing key printed only its name, a cubemap was rendered as one camera
// view, and nothing to render exited 0.
TEST(PovrayRenderBadInput, EachIsOneLineNamingTheFileAndTheKey) {
    if (!have_program("python3")) GTEST_SKIP() << "python3 is not on PATH (Debian package python3)";
    const fs::path dir = scratch_dir();
    const fs::path manifest = dir / "manifest.json";
    const std::string good = R"({"scene": "/nowhere.glb", "camera": "Top", "width": 8,
 "height": 8, "samples": 4, "bounces": 1, "frames": []})";
    const auto run = [&](const std::string& text, const std::string& args = "--sky") {
        std::ofstream(manifest) << text;
        // stderr alone: the one line must be there, not on stdout.
        return run_command("(python3 " +
                           quoted(source_root() / "bake_scripts" / "povray_render.py") +
                           " --manifest " + quoted(manifest) + " --out " + quoted(dir / "out") +
                           " " + args + " 2>&1 >/dev/null)");
    };
    const std::string at = "povray_render: error: " + manifest.string() + ": ";
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"{ torn", at + "not JSON: "},
        {R"({"camera": "Top"})", at + "missing key 'scene'\n"},
        {std::string(good).replace(good.find("\"width\": 8"), 10, "\"width\": \"8\""),
         at + "key 'width' must be an integer, got '8'\n"},
        {std::string(good).replace(good.find("\"samples\": 4"), 12, "\"samples\": 0"),
         at + "key 'samples' must be positive, got 0\n"},
        {std::string(good).insert(1, R"("mode": "cubemap", )"),
         at + "mode \"cubemap\" is baked by blender only\n"},
        {std::string(good).insert(1, R"("probes": {"spacing_m": 2}, )"),
         at + "probes are baked by blender only\n"},
        // A farm node that does not see the scene at the manifest's path.
        {good, at + "scene: cannot read /nowhere.glb: No such file or directory\n"},
    };
    for (const auto& [text, message] : cases) {
        const RunResult r = run(text);
        EXPECT_EQ(r.exit_code, 1) << text;
        EXPECT_EQ(r.output.rfind(message, 0), 0u) << r.output;
        EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    }
    fs::remove(manifest);
    RunResult r = run_command(
        "(python3 " + quoted(source_root() / "bake_scripts" / "povray_render.py") + " --manifest " +
        quoted(manifest) + " --out " + quoted(dir) + " --sky 2>&1 >/dev/null)");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.output.rfind(at + "cannot read: No such file or directory\n", 0), 0u) << r.output;
    r = run(good, "");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.output, "povray_render: error: nothing to render: give --frames and/or --sky\n");
}

}  // namespace
}  // namespace sunlapse
