// Irradiance probes in an atlas (free camera) bake, end to end with Blender
// (docs/probes.md, docs/atlas.md): blender_atlas.py bakes the probes when the
// manifest has a grid, the importer puts them in the atlas pack, and the
// runtime lights an added object from them in atlas mode, where the atlas
// itself has no light for it.
//
// The scene is the atlas test court (tests/support/atlas_scene.h) as a
// 96 x 96 atlas at 6 texels per metre, 8 samples, 2 bounces, one frame at
// noon, probes every 2 m (2 x 1 x 2 probes at y = 1 m), and the red teapot
// (scenes/teapot.glb) added on the sunlit floor.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <glm/geometric.hpp>
#include <iostream>
#include <nlohmann/json.hpp>

#include "atlas_scene.h"
#include "atlas_view.h"
#include "bake_fixture.h"
#include "runtime_quality.h"
#include "sunlapse/gltf.h"
#include "sunlapse/manifest.h"
#include "sunlapse/pack.h"
#include "sunlapse/pack_writer.h"
#include "sunlapse/probe_field.h"
#include "sunlapse/probes.h"
#include "sunlapse/uniforms.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using test::quoted;
using test::run_cli;

constexpr int kNoon = 720;
// The teapot (0.61 x 0.30 x 0.38 m at scale 1) at 1.5 x on the floor,
// south-east of the floating box, in the view below.
const glm::vec3 kTeapotAt{1.2f, 0.0f, 1.3f};
constexpr float kTeapotScale = 1.5f;
// One sample per pixel: with supersampling, Cycles' pixel filter (1.5 px
// wide) would mix the teapot's rim into pixels of the floor around it.
const test::AtlasSpec kSpec{.first_minute = kNoon,
                            .last_minute = kNoon,
                            .step_minutes = 60,
                            .samples = 8,
                            .texels_per_meter = 6,
                            .side = 96,
                            .bounces = 2,
                            .probe_spacing_m = 2.0};
const std::string kView =
    "--eye 2.6,1.3,3.2 --target -0.2,0.6,-0.8 --yfov 50 --size 128x128 --supersampling 1 "
    "--jitter-passes 1";

TEST(AtlasProbesBake, AnAtlasBakeBakesProbesThatLightAnAddedObject) {
    if (!test::have_program("blender"))
        GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
    const fs::path dir = test::scratch_dir();
    test::write_atlas_scene(dir / "court.glb");
    const fs::path bake = dir / "bake";
    const test::RunResult baked =
        run_cli("bake " + quoted(test::write_atlas_spec(dir, dir / "court.glb", kSpec)) + " -o " +
                quoted(bake) + " --threads 2");
    ASSERT_EQ(baked.exit_code, 0) << baked.output;

    // The bake: the manifest names the probe strips, as a camera bake's does.
    const Manifest m = read_manifest(bake / "manifest.json");
    ASSERT_TRUE(m.probes);
    // The court's bounds are 4 x 2 x 4 m: 2 x 1 x 2 cells of 2 m.
    EXPECT_EQ(m.probes->counts, (std::array<int, 3>{2, 1, 2}));
    EXPECT_EQ(m.probe_sky, "probes/sky.exr");
    ASSERT_EQ(m.frames.size(), 1u);
    EXPECT_EQ(check_exr(bake / m.frames[0].probe_indirect, kProbeTileWidth * 4, kProbeTileHeight),
              "");

    // The probe spheres are hidden from the atlas's own bakes: the same
    // spec without probes, through the same lightmap UVs, bakes the same
    // atlas bit for bit.
    {
        nlohmann::json plain_spec = nlohmann::json::parse(test::read_text(dir / "spec.json"));
        plain_spec.erase("probes");
        std::ofstream(dir / "plain.json") << plain_spec.dump(2);
        fs::create_directories(dir / "plain");
        fs::copy_file(bake / "scene_atlas.glb", dir / "plain" / "scene_atlas.glb");
        const test::RunResult r = run_cli("bake " + quoted(dir / "plain.json") + " -o " +
                                          quoted(dir / "plain") + " --threads 2");
        ASSERT_EQ(r.exit_code, 0) << r.output;
        for (const char* file : {"gi/0000.exr", "direct/0000.exr", "sky.exr"}) {
            const Image a = read_image(bake / file), b = read_image(dir / "plain" / file);
            EXPECT_TRUE(a.pixels == b.pixels) << file << " changed with the probes baked beside it";
        }
    }

    // The pack: the atlas and the probe parts.
    const fs::path pack_path = dir / "court.pack.exr";
    const test::RunResult imported = run_cli("import " + quoted(bake) + " -o " + quoted(pack_path));
    ASSERT_EQ(imported.exit_code, 0) << imported.output;
    const Pack pack = read_pack(pack_path);
    EXPECT_EQ(pack.mode, "atlas");
    ASSERT_TRUE(pack.probes);
    EXPECT_EQ(pack.probes->count(), 4);
    EXPECT_GE(pack.probes->components(), 1);
    EXPECT_EQ(pack.probes->sky.width, kProbeShCoefficients);
    EXPECT_EQ(pack.probes->sky.height, 4);

    // The same pack without its probes, to render the object both ways.
    Pack plain = pack;
    plain.probes.reset();
    const fs::path plain_path = dir / "court-no-probes.pack.exr";
    write_pack(plain_path, plain);

    // Indirect light only: in atlas mode an added object has no place in
    // the atlas, so without probes it gets none (black), with probes what
    // they hold; the scene around it keeps its atlas light exactly.
    const std::string add = " --add " + quoted(test::source_root() / "scenes" / "teapot.glb") +
                            "@" + std::to_string(kTeapotAt.x) + "," + std::to_string(kTeapotAt.y) +
                            "," + std::to_string(kTeapotAt.z) + "," + std::to_string(kTeapotScale);
    for (const auto& [p, out] :
         {std::pair{pack_path, "probes.exr"}, std::pair{plain_path, "plain.exr"}}) {
        const test::RunResult r =
            run_cli("render " + quoted(p) + " --minute " + std::to_string(kNoon) + " " + kView +
                    " --only indirect" + add + " -o " + quoted(dir / out));
        if (r.exit_code != 0 && test::says_no_gl(r.output)) SUNLAPSE_NO_GL(r.output);
        ASSERT_EQ(r.exit_code, 0) << r.output;
    }
    const Image with = quality::read_rgb(dir / "probes.exr");
    const Image without = quality::read_rgb(dir / "plain.exr");

    // What the probes say for the teapot, pixel by pixel: the CPU casts each
    // pixel's ray (the view's pinhole, +Y up) at the placed teapot and
    // evaluates the probe field there for the interpolated normal facing
    // the eye (two-sided, as the shader does), times the teapot's albedo.
    const ProbeField field = probe_field_at(pack, kNoon);
    const GltfScene teapot = load_gltf(test::source_root() / "scenes" / "teapot.glb");
    const glm::vec3 albedo = glm::vec3(teapot.materials.at(0).base_color);
    const glm::vec3 eye{2.6f, 1.3f, 3.2f}, target{-0.2f, 0.6f, -0.8f};
    const auto cast = [&](int x, int y, glm::vec3& point, glm::vec3& normal) {
        const glm::vec3 d = test::view_ray(eye, target, 50, with.width, with.height, x, y);
        float nearest = 1e30f;
        for (const GltfMesh& mesh : teapot.meshes)
            for (std::size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
                const unsigned ia = mesh.indices[i], ib = mesh.indices[i + 1],
                               ic = mesh.indices[i + 2];
                const auto placed = [&](unsigned k) {
                    return kTeapotAt + kTeapotScale * mesh.positions[k];
                };
                float t = 0, u = 0, v = 0;
                if (!test::ray_triangle(eye, d, placed(ia), placed(ib), placed(ic), t, u, v) ||
                    t >= nearest)
                    continue;
                nearest = t;
                point = eye + t * d;
                normal = glm::normalize((1 - u - v) * mesh.normals[ia] + u * mesh.normals[ib] +
                                        v * mesh.normals[ic]);
                if (glm::dot(normal, d) > 0) normal = -normal;
            }
        return nearest < 1e30f;
    };

    long on_object = 0, outside_changed = 0, compared = 0;
    double worst = 0, peak = 0;
    for (int y = 0; y < with.height; ++y)
        for (int x = 0; x < with.width; ++x) {
            const bool differs = with.at(x, y, 0) != without.at(x, y, 0) ||
                                 with.at(x, y, 1) != without.at(x, y, 1) ||
                                 with.at(x, y, 2) != without.at(x, y, 2);
            if (!differs) continue;
            // Only the object changes, and only from black (no probes: no
            // indirect light at all on an added object in atlas mode).
            if (without.at(x, y, 0) + without.at(x, y, 1) + without.at(x, y, 2) != 0) {
                ++outside_changed;
                continue;
            }
            ++on_object;
            // Pixels whose 3 x 3 neighbourhood is all teapot: at the rim the
            // GPU's rasteriser and this ray cast may pick different surfaces.
            glm::vec3 point, normal, p2, n2;
            bool inside = cast(x, y, point, normal);
            for (int j = -1; j <= 1 && inside; ++j)
                for (int i = -1; i <= 1 && inside; ++i) inside = cast(x + i, y + j, p2, n2);
            if (!inside) continue;
            const glm::vec3 expected =
                albedo * probe_radiance(field, point, normal, kLayerIndirect);
            ++compared;
            for (int c = 0; c < 3; ++c) {
                const double e = std::abs(double(with.at(x, y, c)) - double(expected[c]));
                worst = std::max(worst, e);
                peak = std::max(peak, double(expected[c]));
            }
        }
    std::cout << "teapot pixels lit by the probes: " << on_object << ", " << compared
              << " compared with the CPU's probe light: max |GPU - CPU| " << worst << " of peak "
              << peak << "\n";
    EXPECT_EQ(outside_changed, 0) << "pixels of the scene whose atlas light the probes changed";
    // At this size the teapot covers several hundred pixels.
    EXPECT_GT(on_object, 300);
    EXPECT_GT(compared, on_object / 2);
    // Noon sun on the floor around the teapot: its bounce reaches the probes
    // (peak measured 30.2, 2026-12-14; 1.0 is far above no probe light, 0).
    EXPECT_GT(peak, 1.0);
    // 1e-3 of the teapot's brightest probe light: both evaluate the same
    // SH from the same float coefficients; what differs is the GPU's
    // interpolated normal and position against this cast's, and float
    // rounding (measured 6.3e-4 of a peak of 30, i.e. 2e-5). A missing
    // albedo, a normal facing away or the wrong probe would be 10-100 % off.
    EXPECT_LE(worst, 1e-3 * peak) << "max |GPU - CPU| over the teapot";
}

}  // namespace
}  // namespace sunlapse
