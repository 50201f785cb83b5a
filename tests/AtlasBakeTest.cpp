// The atlas (free camera) mode end to end with Blender (docs/atlas.md), on
// the atlas test scene (tests/support/atlas_scene.h: a 4 x 4 m floor, a red
// 4 x 2 m north wall, a 1 m box floating 0.5 m up): a 128 x 128 atlas at 12
// texels per metre, 16 samples, 3 bounces, three frames (10:00, 12:00,
// 14:00 at Kolding on the solstice). One bake is shared by the tests that
// read it (AtlasBake::SetUpTestSuite); the others bake their own, smaller.
//
// What is checked against what:
//   - the generated lightmap UVs: every mesh has TEXCOORD_1 in [0, 1], the
//     scene keeps its camera, a rerun keeps the file byte for byte;
//   - the baked atlas against the analytic sun: an unshadowed floor texel
//     holds E (n . s) / pi, a texel in the box's umbra none, at the places
//     the UVs say (a flipped or shifted atlas fails at once);
//   - seams: the atlas sampled as the GPU does (bilinear, and mip level 1)
//     at chart edges equals the chart's inside where the light is constant;
//   - the importer: the pack's scene is scene_atlas.glb (path and hash);
//   - a scene with its own TEXCOORD_1 keeps them; charts that cannot fit
//     are refused before any frame with the density that would.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <glm/geometric.hpp>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <tuple>

#include "atlas_scene.h"
#include "atlas_view.h"
#include "bake_fixture.h"
#include "runtime_quality.h"
#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/gltf.h"
#include "sunlapse/manifest.h"
#include "sunlapse/pack.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using test::quoted;
using test::run_cli;

constexpr int kAtlasSide = 128;
constexpr double kTexelsPerMeter = 12;
constexpr int kReferenceSamples = 64;

using test::AtlasSpec;
using test::write_atlas_spec;

std::string file_bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The TEXCOORD_1 of a point on a mesh, from the triangle that holds it
// (barycentric within 1e-4) and faces `normal`, which picks the face at
// an edge two faces share; nullopt when no triangle does.
std::optional<glm::vec2> uv1_at(const GltfMesh& mesh, const glm::vec3& p, const glm::vec3& normal) {
    for (std::size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
        const unsigned a = mesh.indices[i], b = mesh.indices[i + 1], c = mesh.indices[i + 2];
        const glm::vec3 e1 = mesh.positions[b] - mesh.positions[a];
        const glm::vec3 e2 = mesh.positions[c] - mesh.positions[a];
        const glm::vec3 d = p - mesh.positions[a];
        const glm::vec3 n = glm::cross(e1, e2);
        const float area2 = glm::dot(n, n);
        if (area2 <= 0 || std::abs(glm::dot(d, n)) > 1e-3f * std::sqrt(area2)) continue;
        if (std::abs(glm::dot(glm::normalize(n), normal)) < 0.99f) continue;
        const float beta = glm::dot(glm::cross(d, e2), n) / area2;
        const float gamma = glm::dot(glm::cross(e1, d), n) / area2;
        if (beta < -1e-4f || gamma < -1e-4f || beta + gamma > 1 + 1e-4f) continue;
        return (1 - beta - gamma) * mesh.uv1[a] + beta * mesh.uv1[b] + gamma * mesh.uv1[c];
    }
    return std::nullopt;
}

const GltfMesh& mesh_named(const GltfScene& scene, const std::string& name) {
    for (const GltfMesh& mesh : scene.meshes)
        if (mesh.name == name) return mesh;
    throw Error("no mesh " + name);
}

// The atlas texel whose centre is nearest (u, v): texel (x, y) is at
// ((x + 0.5) / W, (y + 0.5) / H), row 0 at the top (the contract).
float texel(const Image& atlas, glm::vec2 uv, int channel) {
    const int x = std::clamp(int(std::floor(uv.x * float(atlas.width))), 0, atlas.width - 1);
    const int y = std::clamp(int(std::floor(uv.y * float(atlas.height))), 0, atlas.height - 1);
    return atlas.at(x, y, channel);
}

// What a GPU's bilinear filter returns at (u, v), clamp-to-edge.
float bilinear(const Image& atlas, glm::vec2 uv, int channel) {
    const float fx = uv.x * float(atlas.width) - 0.5f, fy = uv.y * float(atlas.height) - 0.5f;
    const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
    const float tx = fx - float(x0), ty = fy - float(y0);
    const auto at = [&](int x, int y) {
        return atlas.at(std::clamp(x, 0, atlas.width - 1), std::clamp(y, 0, atlas.height - 1),
                        channel);
    };
    return (1 - ty) * ((1 - tx) * at(x0, y0) + tx * at(x0 + 1, y0)) +
           ty * ((1 - tx) * at(x0, y0 + 1) + tx * at(x0 + 1, y0 + 1));
}

// Mip level 1 as GPUs build it: the mean of each 2 x 2 block.
Image half_size(const Image& atlas) {
    Image out(atlas.width / 2, atlas.height / 2, atlas.channels);
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x)
            for (int c = 0; c < atlas.channels; ++c)
                out.at(x, y, c) =
                    0.25f * (atlas.at(2 * x, 2 * y, c) + atlas.at(2 * x + 1, 2 * y, c) +
                             atlas.at(2 * x, 2 * y + 1, c) + atlas.at(2 * x + 1, 2 * y + 1, c));
    return out;
}

class AtlasBake : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        if (!test::have_program("blender")) return;
        dir_ = new fs::path(fs::current_path() / "scratch" / "AtlasBake.shared");
        fs::remove_all(*dir_);
        fs::create_directories(*dir_);
        test::write_atlas_scene(*dir_ / "court.glb");
        const fs::path spec = write_atlas_spec(*dir_, *dir_ / "court.glb", {});
        bake_ = new test::RunResult(
            run_cli("bake " + quoted(spec) + " -o " + quoted(*dir_ / "bake") + " --threads 2"));
    }
    static void TearDownTestSuite() {
        delete dir_;
        delete bake_;
        dir_ = nullptr;
        bake_ = nullptr;
    }
    void SetUp() override {
        if (!test::have_program("blender"))
            GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
        ASSERT_EQ(bake_->exit_code, 0) << bake_->output;
    }
    static fs::path bake_dir() { return *dir_ / "bake"; }
    static fs::path* dir_;
    static test::RunResult* bake_;
};
fs::path* AtlasBake::dir_ = nullptr;
test::RunResult* AtlasBake::bake_ = nullptr;

TEST_F(AtlasBake, GeneratedLightmapUvsAreWrittenWithTheSceneOnce) {
    const Manifest m = read_manifest(bake_dir() / "manifest.json");
    EXPECT_EQ(m.mode, "atlas");
    EXPECT_EQ(m.atlas_scene, kAtlasScenePath);
    EXPECT_EQ(m.atlas_texels_per_meter, kTexelsPerMeter);
    for (const ManifestFrame& f : m.frames) {
        EXPECT_EQ(f.direct, "direct/" + std::string(f.index < 10 ? "000" : "00") +
                                std::to_string(f.index) + ".exr");
        EXPECT_FALSE(f.noise.empty()) << "frame " << f.index << " has no noise image";
        EXPECT_EQ(check_exr(bake_dir() / f.noise, kAtlasSide, kAtlasSide), "");
    }
    const fs::path atlas_scene = bake_dir() / kAtlasScenePath;
    const GltfScene scene = load_gltf(atlas_scene);
    ASSERT_EQ(scene.meshes.size(), 3u);
    for (const GltfMesh& mesh : scene.meshes) {
        ASSERT_EQ(mesh.uv1.size(), mesh.positions.size()) << mesh.name << " has no TEXCOORD_1";
        for (const glm::vec2& uv : mesh.uv1) {
            EXPECT_GE(std::min(uv.x, uv.y), 0.0f) << mesh.name;
            EXPECT_LE(std::max(uv.x, uv.y), 1.0f) << mesh.name;
        }
    }
    // The camera as the user made it (the exporter would recompute its yfov).
    const GltfCamera* camera = scene.find_camera("Camera");
    ASSERT_NE(camera, nullptr);
    EXPECT_FLOAT_EQ(camera->yfov_radians, 0.9f);
    EXPECT_NEAR(camera->position().z, 6.0f, 1e-4f);

    // A rerun that renders a frame again keeps the UVs it was baked with.
    const std::string before = file_bytes(atlas_scene);
    fs::remove(bake_dir() / "gi" / "0002.exr");
    const test::RunResult again = run_cli("bake " + quoted(*dir_ / "spec.json") + " -o " +
                                          quoted(bake_dir()) + " --threads 2");
    ASSERT_EQ(again.exit_code, 0) << again.output;
    EXPECT_EQ(check_exr(bake_dir() / "gi" / "0002.exr", kAtlasSide, kAtlasSide), "");
    EXPECT_EQ(file_bytes(atlas_scene), before) << "a resumed bake regenerated the lightmap UVs";
}

TEST_F(AtlasBake, SunLightLandsWhereTheUvsSay) {
    const Manifest m = read_manifest(bake_dir() / "manifest.json");
    const ManifestFrame& noon = m.frames.at(1);
    ASSERT_EQ(noon.minute, 720);
    const Image direct = read_image(bake_dir() / noon.direct);
    const Image gi = read_image(bake_dir() / noon.gi);
    const GltfScene scene = load_gltf(bake_dir() / kAtlasScenePath);
    const GltfMesh& floor = mesh_named(scene, "Floor");
    const glm::vec3 sun = glm::normalize(glm::vec3(noon.sun_direction));
    int lit = 0, umbra = 0;
    std::vector<double> ratios;
    double worst_umbra = 0;
    // Floor points 0.1 m apart, at least 0.1 m (1.2 texels) inside its edges.
    for (float x = -1.9f; x <= 1.9f; x += 0.1f)
        for (float z = -1.9f; z <= 1.9f; z += 0.1f) {
            const glm::vec3 p(x, 0, z);
            const auto uv = uv1_at(floor, p, {0, 1, 0});
            ASSERT_TRUE(uv) << "no floor triangle holds " << x << ", " << z;
            // Clear of the penumbra and of the texel straddling the shadow
            // edge: 0.15 m is 1.8 texels at 12 per metre.
            if (!test::atlas_scene_box_shadows(p, sun, 0.15f)) {
                for (int c = 0; c < 3; ++c)
                    ratios.push_back(texel(direct, *uv, c) /
                                     (noon.sun_irradiance[c] * double(sun.y) / M_PI));
                ++lit;
            } else if (test::atlas_scene_box_shadows(p, sun, -0.15f)) {
                worst_umbra = std::max(worst_umbra, double(texel(direct, *uv, 1)) /
                                                        (noon.sun_irradiance[1] * sun.y / M_PI));
                ++umbra;
            }
        }
    ASSERT_GT(lit, 100);
    ASSERT_GT(umbra, 10);
    std::sort(ratios.begin(), ratios.end());
    std::printf("lit floor texels / Lambert: %.4f to %.4f (median %.4f); umbra at most %.4g\n",
                ratios.front(), ratios.back(), ratios[ratios.size() / 2], worst_umbra);
    // An unshadowed floor texel sees the whole sun disc at one angle: Cycles'
    // direct light there has no visibility noise, and the 0.53 deg disc
    // changes n . s by under 0.5 %; 1 % is that with room for float sums.
    EXPECT_NEAR(ratios[ratios.size() / 2], 1.0, 0.01) << "median of " << ratios.size();
    // Every lit texel, not just the median: a flipped v or a shifted chart
    // would put the box's shadow (or another chart) under some of them, at
    // ~0. Measured 0.9995 to 1.0004 (2026-12-14); 3 % is six times that
    // spread and leaves room for the texels nearest the 0.15 m clearance.
    EXPECT_GT(ratios.front(), 0.97);
    EXPECT_LT(ratios.back(), 1.03);
    // In the umbra no ray reaches the sun at all: measured 0 exactly; 1 % of
    // the lit value tells a shadow from a leak with room to spare.
    EXPECT_LT(worst_umbra, 0.01);

    // The box's underside sees no sun, only the light the sunlit floor
    // bounces up: its texels' indirect light (gi - direct) must be there.
    // It sees the floor over about half its hemisphere, so its irradiance is
    // of the order of 0.6 (the floor's albedo) x half the floor's; 5 % of the
    // floor's direct value is far below that and far above nothing.
    const GltfMesh& box = mesh_named(scene, "Box");
    double under_direct = 0, under_indirect = 0;
    int under = 0;
    for (float x = -0.4f; x <= 0.4f; x += 0.1f)
        for (float z = -0.4f; z <= 0.4f; z += 0.1f) {
            const auto uv = uv1_at(box, {x, test::kAtlasBoxMin.y, z}, {0, 1, 0});
            ASSERT_TRUE(uv);
            under_direct += texel(direct, *uv, 1);
            under_indirect += texel(gi, *uv, 1) - texel(direct, *uv, 1);
            ++under;
        }
    const double floor_direct = noon.sun_irradiance[1] * sun.y / M_PI;
    std::printf("box underside / the floor's direct light: direct %.4g, indirect %.4g\n",
                under_direct / under / floor_direct, under_indirect / under / floor_direct);
    // Measured (2026-12-14): direct 0 exactly, indirect 0.39 of the floor's
    // direct light. 0.1 % is any leak of sun through the box; 5 % is above.
    EXPECT_LT(under_direct / under, 0.001 * floor_direct);
    EXPECT_GT(under_indirect / under, 0.05 * floor_direct);
}

TEST_F(AtlasBake, ChartEdgesSampleLikeTheirInsideNoSeams) {
    // Where the direct light is constant over a whole face (the sunlit box
    // top and its south face at noon), the atlas sampled AT the face's
    // edges, as a GPU samples it for a fragment there, must equal the face's
    // inside: an undilated chart would mix in the black texels around it
    // (down to half at bilinear, a quarter at a corner).
    const Manifest m = read_manifest(bake_dir() / "manifest.json");
    const ManifestFrame& noon = m.frames.at(1);
    const Image direct = read_image(bake_dir() / noon.direct);
    const Image direct_mip1 = half_size(direct);
    const GltfScene scene = load_gltf(bake_dir() / kAtlasScenePath);
    const GltfMesh& box = mesh_named(scene, "Box");
    const glm::vec3 lo = test::kAtlasBoxMin, hi = test::kAtlasBoxMax;
    struct Face {
        const char* name;
        glm::vec3 corner, along_a, along_b;  // the face = corner + a s + b t, s, t in [0, 1]
    };
    const Face faces[] = {{"top", {lo.x, hi.y, lo.z}, {1, 0, 0}, {0, 0, 1}},
                          {"south", {lo.x, lo.y, hi.z}, {1, 0, 0}, {0, 1, 0}}};
    double worst = 1, worst_mip = 1;
    for (const Face& face : faces) {
        const auto at = [&](float s, float t) {
            const auto uv = uv1_at(box, face.corner + s * face.along_a + t * face.along_b,
                                   glm::cross(face.along_a, face.along_b));
            EXPECT_TRUE(uv) << face.name << " " << s << ", " << t;
            return uv.value_or(glm::vec2(0));
        };
        const float inside = texel(direct, at(0.5f, 0.5f), 1);
        ASSERT_GT(inside, 0.1 * noon.sun_irradiance[1] / M_PI) << face.name << " is not sunlit";
        for (float u = 0.0f; u <= 1.0f; u += 0.05f)
            for (const glm::vec2 st :
                 {glm::vec2(u, 0), glm::vec2(u, 1), glm::vec2(0, u), glm::vec2(1, u)}) {
                const glm::vec2 uv = at(st.x, st.y);
                worst = std::min(worst, double(bilinear(direct, uv, 1)) / inside);
                worst_mip = std::min(worst_mip, double(bilinear(direct_mip1, uv, 1)) / inside);
            }
    }
    // The face's light is constant, so the only change at its edge is the
    // dilated copy of its own edge texels: 2 % covers Cycles' sub-texel
    // differences along the sun's 0.53 deg disc; a seam costs 25-75 %.
    std::cout << "chart edges / inside: bilinear " << worst << ", mip level 1 " << worst_mip
              << "\n";
    EXPECT_GT(worst, 0.98) << "bilinear at a chart edge";
    // Mip level 1 averages 2 x 2 texels, so it reaches 1 texel further out:
    // still inside the 4-texel padding.
    EXPECT_GT(worst_mip, 0.98) << "mip level 1 at a chart edge";
}

TEST_F(AtlasBake, ThePackNamesTheAtlasSceneAndItsHash) {
    const fs::path pack_path = *dir_ / "court.pack.exr";
    const test::RunResult imported =
        run_cli("import " + quoted(bake_dir()) + " -o " + quoted(pack_path));
    ASSERT_EQ(imported.exit_code, 0) << imported.output;
    const Pack pack = read_pack(pack_path);
    EXPECT_EQ(pack.mode, "atlas");
    EXPECT_EQ(pack.width, kAtlasSide);
    EXPECT_EQ(pack.height, kAtlasSide);
    EXPECT_EQ(fs::path(pack.scene), bake_dir() / kAtlasScenePath);
    EXPECT_EQ(pack.scene_hash, file_hash(bake_dir() / kAtlasScenePath));
    std::cout << imported.output << "\n";
}

TEST_F(AtlasBake, TheSkyEnvironmentIsTheWorldsRadianceAndGoesIntoThePack) {
    // blender_sky_environment.py's faces see the world alone, and the bake's
    // world is uniform: every texel is its radiance sky_irradiance / pi
    // (a furnace: the pixel filter of a constant is the constant).
    const Manifest m = read_manifest(bake_dir() / "manifest.json");
    const Image environment = read_image(bake_dir() / "sky_environment.exr");
    ASSERT_GT(environment.width, 0);
    EXPECT_EQ(environment.height, 6 * environment.width);
    double worst = 0;
    for (int y = 0; y < environment.height; ++y)
        for (int x = 0; x < environment.width; ++x)
            for (int c = 0; c < 3; ++c) {
                const double want = m.sky_irradiance[c] / M_PI;
                worst = std::max(worst, std::abs(environment.at(x, y, c) / want - 1));
            }
    // Float rounding of Cycles' film (samples of one value averaged): 1e-5.
    EXPECT_LT(worst, 1e-5) << "the environment is not the uniform world";
    // Its camera render, with the meshes hidden, leaves the bakes alone (a
    // sky bake right after it was all black): sky.exr holds light.
    const Image sky = read_image(bake_dir() / "sky.exr");
    EXPECT_GT(*std::max_element(sky.pixels.begin(), sky.pixels.end()), 0.0f);
    // The importer carries it into the pack, as half floats.
    const fs::path pack_path = *dir_ / "environment.pack.exr";
    ASSERT_EQ(run_cli("import " + quoted(bake_dir()) + " -o " + quoted(pack_path)).exit_code, 0);
    const Pack pack = read_pack(pack_path);
    ASSERT_TRUE(pack.sky_environment.has_value());
    Image stored = quality::rgb_of(environment);
    round_to_half(stored);
    EXPECT_EQ(pack.sky_environment->pixels, stored.pixels);
    // An input, though the manifest does not name it: -o never replaces it
    // (it did, and the next import refused the bake).
    const std::string before = file_bytes(bake_dir() / "sky_environment.exr");
    const test::RunResult over = run_cli("import " + quoted(bake_dir()) + " -o " +
                                         quoted(bake_dir() / "sky_environment.exr"));
    EXPECT_EQ(over.exit_code, 2);
    EXPECT_EQ(over.output, "sunlapse: error: -o " + (bake_dir() / "sky_environment.exr").string() +
                               ": is the bake's sky environment (sky_environment.exr); write the "
                               "output elsewhere\n");
    EXPECT_EQ(file_bytes(bake_dir() / "sky_environment.exr"), before);

    // A bad one is refused with the bake, before the denoiser's stage
    // (it was read, and refused, only when the pack was built).
    const fs::path copy = *dir_ / "bad_environment";
    fs::remove_all(copy);
    fs::copy(bake_dir(), copy, fs::copy_options::recursive);
    Image bad = environment;
    bad.at(2, 3, 1) = -1.0f;
    write_exr(copy / "sky_environment.exr", bad);
    const test::RunResult refused =
        run_cli("import " + quoted(copy) + " -o " + quoted(*dir_ / "bad.pack.exr"));
    EXPECT_EQ(refused.exit_code, 2);
    EXPECT_CONTAINS(refused.output,
                    "sunlapse: error: " + (copy / "sky_environment.exr").string() +
                        ": texel (2, 3) is -1, not a finite, non-negative radiance\n");
    EXPECT_EQ(refused.output.find("import: denoise"), std::string::npos) << refused.output;
}

TEST_F(AtlasBake, ANewCameraBetweenKeyframesMatchesCycles) {
    // The flagship's promise: any camera, any minute. 11:00 lies between the
    // keyframes 10:00 and 12:00 (or farther), and this eye, south-east of
    // the box at 1.3 m looking north-west past it, was never a bake camera
    // (an atlas bake has none). The view crosses chart borders: the box's
    // edges against the floor and its shadow, the floor against the wall.
    const std::string view = "--eye 2.6,1.3,3.2 --target -0.2,0.6,-0.8 --yfov 50";
    const fs::path pack_path = *dir_ / "view.pack.exr";
    const test::RunResult imported =
        run_cli("import " + quoted(bake_dir()) + " -o " + quoted(pack_path));
    ASSERT_EQ(imported.exit_code, 0) << imported.output;
    for (const auto& [size, out] :
         {std::pair{"128x128", "runtime.exr"}, std::pair{"512x512", "runtime_x4.exr"},
          std::pair{"128x128 --only direct", "runtime_direct.exr"}}) {
        const test::RunResult r = run_cli("render " + quoted(pack_path) + " --minute 660 " + view +
                                          " --size " + size + " -o " + quoted(*dir_ / out));
        if (r.exit_code != 0 && test::says_no_gl(r.output)) SUNLAPSE_NO_GL(r.output);
        ASSERT_EQ(r.exit_code, 0) << r.output;
    }
    // Cycles at 11:00 from the same eye (sun + sky at s(t), full GI), twice
    // with independent noise.
    AtlasSpec at_11;
    at_11.first_minute = at_11.last_minute = 660;
    const fs::path ref_dir = *dir_ / "reference";
    fs::create_directories(ref_dir);
    const fs::path ref_spec = write_atlas_spec(ref_dir, *dir_ / "court.glb", at_11);
    ASSERT_EQ(run_cli("plan " + quoted(ref_spec) + " -o " + quoted(ref_dir)).exit_code, 0);
    // And the sun alone (no bounces, no sky): Cycles' direct light at 11:00.
    {
        nlohmann::json direct = nlohmann::json::parse(test::read_text(ref_dir / "manifest.json"));
        direct["bounces"] = 0;
        direct["frames"][0]["sky_scale"] = 0.0;
        std::ofstream(ref_dir / "direct.json") << direct.dump(2);
    }
    for (const auto& [manifest, out, seed] : {std::tuple{"manifest.json", "cycles0.exr", 0},
                                              std::tuple{"manifest.json", "cycles1.exr", 1},
                                              std::tuple{"direct.json", "cycles_direct.exr", 0}}) {
        const test::RunResult r = test::run_command(
            "blender -b --factory-startup -noaudio -P " +
            quoted(test::source_root() / "bake_scripts" / "blender_reference.py") +
            " -- --manifest " + quoted(ref_dir / manifest) + " --frame 0 --out " +
            quoted(ref_dir / out) +
            " --size 128x128 --eye=2.6,1.3,3.2 --target=-0.2,0.6,-0.8 --yfov 50 --samples " +
            std::to_string(kReferenceSamples) + " --seed " + std::to_string(seed) + " --threads 2");
        ASSERT_EQ(r.exit_code, 0) << r.output;
    }
    const Image cycles0 = quality::read_rgb(ref_dir / "cycles0.exr");
    const Image cycles1 = quality::read_rgb(ref_dir / "cycles1.exr");
    // The sky seen past the court is Cycles' world; the runtime draws no
    // background in atlas mode. Judged: the surfaces, where the baked light
    // is; the runtime's background pixels take Cycles' so that the metric,
    // which looks at neighbourhoods, sees no edge the bake could not make.
    const Image mask = test::geometry_mask(load_gltf(*dir_ / "court.glb"), {2.6f, 1.3f, 3.2f},
                                           {-0.2f, 0.6f, -0.8f}, 50, 128, 128);
    const auto with_cycles_sky = [&](const Image& image) {
        return test::outside_mask_from(image, cycles0, mask);
    };
    const float exposure = auto_exposure(cycles0);
    const Image plain = with_cycles_sky(quality::read_rgb(*dir_ / "runtime.exr"));
    const Image filtered = with_cycles_sky(
        quality::cycles_pixel_filter(quality::read_rgb(*dir_ / "runtime_x4.exr"), 4));
    // The runtime draws every surface pixel (its composite is lit at least
    // by the sky there): a blank or misplaced render fails here.
    long unlit = 0;
    for (int y = 0; y < plain.height; ++y)
        for (int x = 0; x < plain.width; ++x)
            if (mask.at(x, y, 0) > 0 &&
                plain.at(x, y, 0) + plain.at(x, y, 1) + plain.at(x, y, 2) <= 0)
                ++unlit;
    EXPECT_EQ(unlit, 0) << "surface pixels the runtime left black";
    // The view's mean light against Cycles': a bias (the whole view darker
    // or brighter, as an unnormalised bake, a missing term or coarse
    // keyframes make) hides in PSNR among the noise but not in the mean.
    const double reference_mean = test::mean_luminance(cycles0, mask);
    const double runtime_ratio = test::mean_luminance(plain, mask) / reference_mean;
    const double noise_ratio = test::mean_luminance(cycles1, mask) / reference_mean;
    std::cout << "atlas view 11:00 mean luminance over the surfaces / Cycles': runtime "
              << runtime_ratio << ", Cycles seed 1 " << noise_ratio << "\n";
    // Measured 0.996 (0.990 while the pack's sun was interpolated between
    // frames 2 h apart), Cycles' own 1.00003: 1.5 % leaves room for what the
    // runtime does interpolate, the indirect light and the sky weights
    // between keyframes (23 % of this view's light), and the 16-sample
    // bake's noise in the view's ~1000 texels, and still fails a bake whose
    // normalisation or sky term is off by the 2 % a viewer starts to see.
    EXPECT_NEAR(runtime_ratio, 1.0, 0.015);
    EXPECT_NEAR(noise_ratio, 1.0, 0.015);
    // The direct light on its own, surface by surface: the runtime's sun at
    // a minute between frames must be the sun at that minute. Over sunlit
    // pixels where Cycles' sun-only render is flat (its 5 x 5 neighbourhood
    // within 2 % of the pixel: no shadow edge, no edge between two faces
    // that a pixel filter would mix; and an unoccluded pixel there has no
    // noise, every shadow ray of a sun lamp reaching it), runtime / Cycles
    // within 1 %. Measured: all such pixels within 0.25 %; with the sun
    // lerped between 10:00 and 12:00 the wall and the box's sides were 3.4 %
    // dark (over a quarter of the sunlit pixels).
    {
        const Image cycles_direct = quality::read_rgb(ref_dir / "cycles_direct.exr");
        const Image runtime_direct = quality::read_rgb(*dir_ / "runtime_direct.exr");
        const auto lum = [](const Image& i, int x, int y) {
            return 0.2126 * i.at(x, y, 0) + 0.7152 * i.at(x, y, 1) + 0.0722 * i.at(x, y, 2);
        };
        double brightest = 0;
        for (int y = 0; y < cycles_direct.height; ++y)
            for (int x = 0; x < cycles_direct.width; ++x)
                brightest = std::max(brightest, lum(cycles_direct, x, y));
        long lit = 0, off = 0;
        for (int y = 2; y + 2 < cycles_direct.height; ++y)
            for (int x = 2; x + 2 < cycles_direct.width; ++x) {
                const double centre = lum(cycles_direct, x, y);
                bool flat = mask.at(x, y, 0) > 0 && centre > 0.02 * brightest;
                for (int j = -2; j <= 2 && flat; ++j)
                    for (int i = -2; i <= 2 && flat; ++i)
                        flat = std::abs(lum(cycles_direct, x + i, y + j) - centre) <= 0.02 * centre;
                if (!flat) continue;
                ++lit;
                off += std::abs(lum(runtime_direct, x, y) / centre - 1) > 0.01;
            }
        std::cout << "direct light runtime / Cycles: " << off << " of " << lit
                  << " sunlit pixels off by more than 1 %\n";
        // Measured 7975 flat sunlit pixels of the 16384 (2026-12-14); 5000
        // fails a render that is misplaced, blank or looking elsewhere.
        EXPECT_GT(lit, 5000);
        // 1 % of them: a flat neighbourhood in Cycles may still hold a
        // shadow-map texel's edge of the runtime's.
        EXPECT_LE(off, lit / 100);
    }
    const auto runtime = test::compare_surfaces(plain, cycles0, exposure, mask);
    const auto runtime_aa = test::compare_surfaces(filtered, cycles0, exposure, mask);
    const auto noise = test::compare_surfaces(cycles1, cycles0, exposure, mask);
    std::cout << "atlas view 11:00 vs Cycles: as rendered " << runtime.psnr_db << " dB, "
              << runtime.failing_percent() << " % failing; anti-aliased " << runtime_aa.psnr_db
              << " dB, " << runtime_aa.failing_percent() << " %; Cycles seed 1 vs 0 "
              << noise.psnr_db << " dB, " << noise.failing_percent() << " %\n";
    for (const auto* figures : {&runtime, &runtime_aa}) {
        // The goal for a new camera between keyframes.
        EXPECT_GE(figures->psnr_db, 28.0);
        // Two Cycles renders differ by twice the reference's noise variance;
        // 3 dB below that lets the runtime's own error (the bake's 16-sample
        // atlas noise, 8 cm texels, shadow-map edges) be as large as the
        // reference's noise, no more. Measured: 42.9 dB as rendered and
        // anti-aliased, against 41.6 (41.8 before the atlas was denoised
        // chart by chart; 40.1 while the pack's sun was interpolated between
        // frames).
        EXPECT_GE(figures->psnr_db, noise.psnr_db - 3.0);
        // The 2 % of failing surface pixels, counted beyond those the
        // reference's own noise makes fail (measured: 1.0 % against 1.6 %;
        // 1.7 % before the chart-by-chart denoising, 3.4 % with the
        // interpolated sun, 6.9 % with the quantised basis that atlas packs
        // no longer get; the failures are speckles in the shadow and on the
        // wall, noise, with none along the box's or the wall's chart edges).
        EXPECT_LE(figures->failing_percent(), noise.failing_percent() + 2.0);
    }
    // The whole frame, the sky past the court included: the runtime draws
    // the bake's sky environment x s(t) where it sees no surface, as Cycles
    // shows its world there; the same goal and bound as over the surfaces.
    // Measured 44.7 dB, 0.70 % failing against Cycles' 43.4 dB, 1.08 %.
    const Image whole(128, 128, 3, 1.0f);
    const auto frame =
        test::compare_surfaces(quality::read_rgb(*dir_ / "runtime.exr"), cycles0, exposure, whole);
    const auto frame_noise = test::compare_surfaces(cycles1, cycles0, exposure, whole);
    std::cout << "atlas view 11:00, whole frame: runtime " << frame.psnr_db << " dB, "
              << frame.failing_percent() << " % failing; Cycles seed 1 vs 0 " << frame_noise.psnr_db
              << " dB, " << frame_noise.failing_percent() << " %\n";
    EXPECT_GE(frame.psnr_db, 28.0);
    EXPECT_LE(frame.failing_percent(), frame_noise.failing_percent() + 2.0);
}

TEST(AtlasBakeOwnUvs, ASceneWithItsOwnLightmapUvsKeepsThem) {
    if (!test::have_program("blender"))
        GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
    const fs::path dir = test::scratch_dir();
    test::write_atlas_scene(dir / "court_uv1.glb", {.own_lightmap_uvs = true});
    AtlasSpec s;
    s.first_minute = s.last_minute = 720;  // one frame, noon
    s.samples = 4;
    const fs::path spec = write_atlas_spec(dir, dir / "court_uv1.glb", s);
    const test::RunResult bake =
        run_cli("bake " + quoted(spec) + " -o " + quoted(dir / "bake") + " --threads 2");
    ASSERT_EQ(bake.exit_code, 0) << bake.output;
    // The user's file, byte for byte: its UVs, materials and camera untouched.
    EXPECT_EQ(file_bytes(dir / "bake" / kAtlasScenePath), file_bytes(dir / "court_uv1.glb"));
    // And the bake wrote through them: the sun on the floor where the
    // scene's own floor chart puts it (u, v = 0.05 + 0.4 (x, z + 2) / 4).
    const Manifest m = read_manifest(dir / "bake" / "manifest.json");
    const Image direct = read_image(dir / "bake" / m.frames.at(0).direct);
    const glm::vec3 sun = glm::normalize(glm::vec3(m.frames[0].sun_direction));
    const glm::vec3 p(1.5f, 0, 1.5f);  // the floor's south-east, clear of the box's shadow
    ASSERT_FALSE(test::atlas_scene_box_shadows(p, sun, 0.15f));
    const double expected = m.frames[0].sun_irradiance[1] * sun.y / M_PI;
    // As in SunLightLandsWhereTheUvsSay: no visibility noise there, 1 %.
    EXPECT_NEAR(texel(direct, test::atlas_scene_floor_uv1(p.x, p.z), 1) / expected, 1.0, 0.01);
}

// The frames are only as good as the lightmap UVs they were baked through,
// and UVs made again need not be the same (bake.cpp,
// forget_frames_without_atlas_scene()): a rerun that finds the atlas scene
// gone says so, makes it again and bakes every frame and the sky again.
TEST(AtlasBakeRerun, AnAtlasSceneThatIsGoneIsMadeAgainAndItsFramesBakedAgain) {
    if (!test::have_program("blender"))
        GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
    const fs::path dir = test::scratch_dir();
    test::write_atlas_scene(dir / "court.glb");
    AtlasSpec s;
    s.first_minute = s.last_minute = 720;  // one frame, noon
    s.samples = 4;
    const fs::path spec = write_atlas_spec(dir, dir / "court.glb", s);
    const std::string bake_command =
        "bake " + quoted(spec) + " -o " + quoted(dir / "bake") + " --threads 2";
    test::RunResult bake = run_cli(bake_command);
    ASSERT_EQ(bake.exit_code, 0) << bake.output;
    const fs::path direct =
        dir / "bake" / read_manifest(dir / "bake" / "manifest.json").frames.at(0).direct;
    // Marked, so that a frame baked again is told from one kept: the
    // renderer writes a new file, never this one's bytes.
    fs::last_write_time(direct, fs::file_time_type::clock::now() - std::chrono::hours(1));
    const auto marked = fs::last_write_time(direct);
    fs::remove(dir / "bake" / kAtlasScenePath);

    bake = run_cli(bake_command);
    ASSERT_EQ(bake.exit_code, 0) << bake.output;
    EXPECT_CONTAINS(bake.output, "bake: " + (dir / "bake" / kAtlasScenePath).string() +
                                     " is missing: the frames baked through its lightmap UVs "
                                     "are discarded\n");
    EXPECT_TRUE(fs::is_regular_file(dir / "bake" / kAtlasScenePath));
    ASSERT_TRUE(fs::is_regular_file(direct));
    EXPECT_NE(fs::last_write_time(direct), marked);
    EXPECT_EQ(read_manifest(dir / "bake" / "manifest.json").frames.at(0).direct,
              fs::relative(direct, dir / "bake").string());

    // With the scene in place, a rerun keeps the frames.
    const auto baked = fs::last_write_time(direct);
    bake = run_cli(bake_command);
    ASSERT_EQ(bake.exit_code, 0) << bake.output;
    EXPECT_EQ(bake.output.find("is missing"), std::string::npos) << bake.output;
    EXPECT_EQ(fs::last_write_time(direct), baked);
}

TEST(AtlasBakeRefusals, ChartsThatDoNotFitAreRefusedBeforeAnyFrame) {
    if (!test::have_program("blender"))
        GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
    const fs::path dir = test::scratch_dir();
    test::write_atlas_scene(dir / "court.glb");
    AtlasSpec s;
    // 30 m^2 at 20 texels per metre is 12000 texels, under the 16384 of
    // 128 x 128, so the spec's lower bound lets it through; but the 4 m floor
    // alone is 80 + 8 texels across and the wall's chart no longer fits
    // beside or below it.
    s.texels_per_meter = 20;
    const fs::path spec = write_atlas_spec(dir, dir / "court.glb", s);
    const test::RunResult bake = run_cli("bake " + quoted(spec) + " -o " + quoted(dir / "bake"));
    EXPECT_NE(bake.exit_code, 0);
    EXPECT_CONTAINS(bake.output, "atlas.texels_per_meter: the 8 charts of");
    EXPECT_CONTAINS(bake.output,
                    "do not fit a 128x128 atlas at 20 texels per metre with 4 texels "
                    "of padding; at most ");
    EXPECT_FALSE(fs::exists(dir / "bake" / kAtlasScenePath));
    EXPECT_FALSE(fs::exists(dir / "bake" / "direct" / "0000.exr"));
}

TEST(AtlasBakeRefusals, ChartsThatFitAtNoDensityAskForMoreTexels) {
    if (!test::have_program("blender"))
        GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
    const fs::path dir = test::scratch_dir();
    test::write_atlas_scene(dir / "court.glb");
    AtlasSpec s;
    // 30 m^2 at 0.5 texels per metre passes the spec's bound (7.5 of 256
    // texels), but each of the 8 charts keeps 3 texels and 4 of padding a
    // side, 11 x 11, and two never sit side by side in 16.
    s.texels_per_meter = 0.5;
    s.side = 16;
    const fs::path spec = write_atlas_spec(dir, dir / "court.glb", s);
    const test::RunResult bake = run_cli("bake " + quoted(spec) + " -o " + quoted(dir / "bake"));
    EXPECT_NE(bake.exit_code, 0);
    EXPECT_CONTAINS(bake.output, "do not fit a 16x16 atlas at any density");
    EXPECT_CONTAINS(bake.output, "give the atlas more texels (image.width, image.height)");
    EXPECT_FALSE(fs::exists(dir / "bake" / "direct" / "0000.exr"));
}

}  // namespace
}  // namespace sunlapse
