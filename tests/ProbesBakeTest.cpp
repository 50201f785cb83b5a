// Irradiance probes through the real pipeline (docs/probes.md): Blender bakes
// them beside a tiny bake, the importer fits and compresses them, and the
// light they hold is what the scene's geometry says it must be.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "bake_fixture.h"
#include "sunlapse/bake_reader.h"
#include "sunlapse/pack.h"
#include "sunlapse/probe_field.h"
#include "sunlapse/probe_import.h"
#include "tiny_scene.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using namespace sunlapse::test;
using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;

fs::path with_probes(const fs::path& spec, double spacing_m, const std::string& name) {
    json j = json::parse(read_text(spec));
    j["probes"] = {{"spacing_m", spacing_m}};
    const fs::path out = spec.parent_path() / name;
    std::ofstream(out) << j.dump(2);
    return out;
}

TEST(ProbesBake, TinyHallBakesProbesThatLeaveTheImagesAloneAndImportIntoThePack) {
    if (!have_program("blender")) GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
    const fs::path dir = scratch_dir();
    TinySpec day;            // 64x48, 16 samples
    day.first_minute = 560;  // 09:20 and 13:40: sun through the east and south windows
    day.last_minute = 820;
    day.step_minutes = 260;
    const fs::path probe_spec =
        with_probes(write_tiny_spec(dir, day, "plain.json"), 3.0, "probes.json");
    const fs::path bake = dir / "bake";
    const RunResult baked =
        run_cli("bake " + quoted(probe_spec) + " -o " + quoted(bake) + " --jobs 2");
    ASSERT_EQ(baked.exit_code, 0) << baked.output;

    const Manifest m = read_manifest(bake / "manifest.json");
    ASSERT_TRUE(m.probes);
    // The hall with its walls is 8.8 x 5.8 x 12.8 m: 3 x 2 x 4 cells of ~3 m.
    EXPECT_EQ(m.probes->counts, (std::array<int, 3>{3, 2, 4}));
    EXPECT_EQ(m.probe_sky, "probes/sky.exr");
    for (const ManifestFrame& f : m.frames) {
        EXPECT_EQ(f.probe_indirect, probe_indirect_path(f.index));
        EXPECT_EQ(check_exr(bake / f.probe_indirect, 8 * 24, 4), "");
    }

    // The probe spheres are hidden from the images' renders: the same frame
    // baked without probes is the same image, bit for bit.
    TinySpec one = day;
    one.last_minute = one.first_minute;
    const fs::path plain_bake = dir / "plain_bake";
    const RunResult plain = run_cli("bake " + quoted(write_tiny_spec(dir, one, "one.json")) +
                                    " -o " + quoted(plain_bake) + " --jobs 1");
    ASSERT_EQ(plain.exit_code, 0) << plain.output;
    EXPECT_EQ(read_image(plain_bake / "gi" / "0000.exr").pixels,
              read_image(bake / "gi" / "0000.exr").pixels);
    EXPECT_FALSE(fs::exists(plain_bake / "probes"));

    const fs::path pack_path = dir / "hall.pack.exr";
    const RunResult imported = run_cli("import " + quoted(bake) + " -o " + quoted(pack_path) +
                                       " --keyframes all --quality none --components 2");
    ASSERT_EQ(imported.exit_code, 0) << imported.output;
    const Pack pack = read_pack(pack_path);
    ASSERT_TRUE(pack.probes);
    EXPECT_EQ(pack.probes->counts, m.probes->counts);
    EXPECT_GE(pack.probes->components(), 1);
    EXPECT_EQ(pack.keyframes(), 2);
    // Sunlit days put indirect light at every probe inside the hall: the
    // mean over normals (the l = 0 term) is positive in all three channels.
    const ProbeField field = probe_field_at(pack, 560);
    int lit = 0;
    for (const ShCoefficients& sh : field.indirect)
        lit += sh[0].x > 0 && sh[0].y > 0 && sh[0].z > 0;
    EXPECT_EQ(lit, m.probes->count());
    // The sky's probes see the sky through the windows: positive too.
    EXPECT_GT(pack.probes->sky.at(0, 0, 2), 0.0f);
}

// What a white Lambert surface at p with normal d reflects from a floor
// square [-h, h]^2 at y = 0 of uniform radiance L (and nothing else), E / pi:
// (L / pi) integral over the floor of max(0, d.w) cos(floor) / r^2 dA.
double floor_light(const glm::dvec3& p, const glm::dvec3& d, double h, double L) {
    const int n = 128;  // 12.5 cm cells: under 0.5 % from the integral at 1 m height
    const double cell = 2 * h / n;
    double sum = 0;
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < n; ++k) {
            const glm::dvec3 v = glm::dvec3(-h + (i + 0.5) * cell, 0, -h + (k + 0.5) * cell) - p;
            const double r2 = glm::dot(v, v), r = std::sqrt(r2);
            sum += std::max(0.0, glm::dot(d, v / r)) * (p.y / r) / r2 * cell * cell;
        }
    return L * sum / kPi;
}

TEST(ProbesBake, ProbesAboveASunlitFloorSeeItsLightFromBelow) {
    // A 16 x 16 m floor (albedo 0.7) under the noon sun, probes 1 m above
    // it: the floor reflects radiance L = 0.7 E_sun sin(elevation) / pi, and
    // each probe must hold what that lit square alone gives it, through the
    // same SH fit: L facing down, about L / 2 sideways (less where an edge is
    // near), nothing facing up.
    if (!have_program("blender")) GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
    const fs::path dir = scratch_dir();
    write_tiny_scene(dir / "floor.gltf");
    json spec = {{"scene", "floor.gltf"},
                 {"camera", "Camera"},
                 {"location", {{"latitude", 55.49}, {"longitude", 9.47}, {"utc_offset_hours", 2}}},
                 {"date", "2026-06-21"},
                 {"minutes", {{"first", 800}, {"last", 800}, {"step", 10}}},
                 {"image", {{"width", 16}, {"height", 12}}},
                 {"render", {{"renderer", "blender"}, {"samples", 64}, {"bounces", 2}}},
                 {"mode", "screen"},
                 {"probes", {{"spacing_m", 4}}}};
    std::ofstream(dir / "spec.json") << spec.dump(2);
    const RunResult baked =
        run_cli("bake " + quoted(dir / "spec.json") + " -o " + quoted(dir / "bake") + " --jobs 1");
    ASSERT_EQ(baked.exit_code, 0) << baked.output;
    const Bake bake = read_bake(dir / "bake");
    const std::optional<ProbeDay> day = read_probe_day(bake);
    ASSERT_TRUE(day);
    // Bounds 16 x 2 x 16 m: 4 x 1 x 4 probes at x, z = -6, -2, 2, 6 and y = 1.
    ASSERT_EQ(day->grid.counts, (std::array<int, 3>{4, 1, 4}));
    const ManifestFrame& f = bake.manifest.frames[0];
    const double L = 0.7 * f.sun_irradiance.x * f.sun_direction.y / kPi;
    double worst_up = -1e30;  // printed: the largest light facing up, of L
    for (int p = 0; p < day->grid.count(); ++p) {
        ShCoefficients sh;
        for (int i = 0; i < kProbeShCoefficients; ++i)
            sh[std::size_t(i)] =
                glm::vec3(day->indirect[0].at(i, p, 0), day->indirect[0].at(i, p, 1),
                          day->indirect[0].at(i, p, 2));
        const glm::dvec3 at = day->grid.position(p);
        Image tile(kProbeTileWidth, kProbeTileHeight, 3);
        for (int y = 0; y < kProbeTileHeight; ++y)
            for (int x = 0; x < kProbeTileWidth; ++x)
                tile.at(x, y, 0) =
                    float(floor_light(at, glm::dvec3(probe_tile_direction(x, y)), 8, L));
        const ShCoefficients expected = fit_probe_tile(tile, 0);
        for (const glm::vec3 n : {glm::vec3(0, -1, 0), glm::vec3(1, 0, 0), glm::vec3(-1, 0, 0),
                                  glm::vec3(0, 0, 1), glm::vec3(0, 0, -1)}) {
            // Beyond the lit square: the box's shadow and its own bounced
            // light, a few per cent of L, and the bake's noise: at 16 samples
            // a texel two of these 80 checks were off by 0.12 L and 0.16 L, so
            // 64 samples (a 9 s test) and 0.12 L. A wrong unit, a missing
            // bounce or a mirrored axis is off by L / 2 or more.
            EXPECT_NEAR(sh_evaluate(sh, n).x / L, sh_evaluate(expected, n).x / L, 0.12)
                << "probe at " << at.x << ", " << at.z << " facing " << n.x << ", " << n.y << ", "
                << n.z;
        }
        // Facing up there is only the unlit sky and the box's underside:
        // measured at most -0.002 L (the order-2 fit's ringing below a dark
        // hemisphere; 2026-12-14). 0.1 L is what the underside's bounce could
        // give at most; a probe facing the wrong way reads ~L.
        worst_up = std::max(worst_up, double(sh_evaluate(sh, {0, 1, 0}).x) / L);
        EXPECT_LT(sh_evaluate(sh, {0, 1, 0}).x / L, 0.1) << "probe at " << at.x << ", " << at.z;
    }
    std::printf("probes facing up: at most %.4f L\n", worst_up);
}

}  // namespace
}  // namespace sunlapse
