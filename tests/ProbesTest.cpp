// Irradiance probes, the pure parts (docs/probes.md): the SH fit against
// analytic cases, the grid inside the scene's bounds, the manifest's probe
// keys, the importer's PCA of probe SH and the runtime's CPU evaluation.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <glm/geometric.hpp>
#include <random>

#include "sunlapse/bake_reader.h"
#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/image.h"
#include "sunlapse/manifest.h"
#include "sunlapse/probe_field.h"
#include "sunlapse/probe_import.h"
#include "sunlapse/probes.h"
#include "sunlapse/uniforms.h"
#include "sunlapse/weights.h"
#include "test_support.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

// A strip of one probe whose texels hold f(direction) in every channel.
template <typename F>
Image strip_of(F f) {
    Image strip(kProbeTileWidth, kProbeTileHeight, 3);
    for (int y = 0; y < kProbeTileHeight; ++y)
        for (int x = 0; x < kProbeTileWidth; ++x) {
            const glm::vec3 v = f(probe_tile_direction(x, y));
            for (int c = 0; c < 3; ++c) strip.at(x, y, c) = v[c];
        }
    return strip;
}

TEST(ProbeSh, BasisIsOrthonormalOnTheSphere) {
    // A fine midpoint quadrature of the sphere: the nine functions' Gram matrix is I.
    const int W = 256, H = 128;
    double gram[9][9] = {};
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const auto b = sh_basis(probe_tile_direction(x, y, W, H));
            const double w = probe_tile_solid_angle(y, W, H);
            for (int i = 0; i < 9; ++i)
                for (int j = 0; j < 9; ++j) gram[i][j] += w * b[i] * b[j];
        }
    // The published constants have 6 digits (1e-6 relative), the quadrature
    // of 32768 cells errs by ~1e-4 in the polar rows: 1e-3 separates that
    // from a wrong constant or sign (an error of at least a few per cent).
    for (int i = 0; i < 9; ++i)
        for (int j = 0; j < 9; ++j) EXPECT_NEAR(gram[i][j], i == j ? 1.0 : 0.0, 1e-3) << i << j;
}

TEST(ProbeSh, TileFitRecoversAnyOrderTwoFunctionExactly) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    ShCoefficients truth;
    for (auto& c : truth) c = glm::vec3(u(rng), u(rng), u(rng));
    const Image strip = strip_of([&](const glm::vec3& d) { return sh_evaluate(truth, d); });
    const ShCoefficients fit = fit_probe_tile(strip, 0);
    // Least squares of a function inside the fitted space is exact: only
    // float rounding (1e-7 relative on values of order 1) is left.
    for (int i = 0; i < 9; ++i)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(fit[i][c], truth[i][c], 1e-5) << i;
}

TEST(ProbeSh, ClampedCosineIrradianceMatchesRamamoorthiHanrahan) {
    // A sun of irradiance 1 from direction s: a white Lambert surface with
    // normal n reflects max(0, n.s) / pi, whose exact SH coefficients are
    // A_l Y_i(s) / pi with A_0 = pi, A_1 = 2 pi / 3, A_2 = pi / 4.
    const glm::vec3 s = glm::normalize(glm::vec3(0.3f, 0.8f, -0.5f));
    const Image strip = strip_of(
        [&](const glm::vec3& d) { return glm::vec3(std::max(0.0f, glm::dot(d, s))) / float(kPi); });
    const ShCoefficients fit = fit_probe_tile(strip, 0);
    const auto ys = sh_basis(s);
    const double a[9] = {1.0, 2.0 / 3, 2.0 / 3, 2.0 / 3, 0.25, 0.25, 0.25, 0.25, 0.25};
    double worst = 0;
    for (int i = 0; i < 9; ++i) worst = std::max(worst, std::abs(fit[i].x - a[i] * ys[i]));
    // The clamped cosine is not band-limited: its l = 4, 6, ... bands (A_4 =
    // pi/24, 4 % of A_0) alias into the 32-texel fit. Measured 0.0085 for this
    // sun (coefficients up to 0.28); it depends on where the sun falls on the
    // lat-long tile (up to 0.029 over 100 random suns, measured with numpy).
    // 0.02 for this sun; a wrong A_l or basis sign is off by >= 0.05.
    EXPECT_LT(worst, 0.02);
    // What matters at run time: the reflected light at any normal, against
    // the exact max(0, n.s)/pi. Exact L2 itself is off by 0.029 here (the known
    // L2 ringing, 9 % of the 0.318 peak); with the fit's aliasing, measured
    // 0.031 (0.040 over 100 random suns), so 0.05.
    double worst_light = 0;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 32; ++x) {
            const glm::vec3 n = probe_tile_direction(x, y, 32, 16);
            worst_light =
                std::max(worst_light, std::abs(double(sh_evaluate(fit, n).x) -
                                               std::max(0.0, double(glm::dot(n, s))) / kPi));
        }
    EXPECT_LT(worst_light, 0.05);
}

TEST(ProbeGrid, FillsTheBoundsWithProbesAtCellCentres) {
    // The demo hall's bounds (walls 0.4 m thick around 8 x 5 x 12 m).
    const ProbeGrid g = probe_grid_in_bounds({-4.4, -0.4, -6.4}, {4.4, 5.4, 6.4}, 1.5);
    EXPECT_EQ(g.counts, (std::array<int, 3>{6, 4, 9}));
    EXPECT_NEAR(g.spacing_m.x, 8.8 / 6, 1e-12);
    EXPECT_NEAR(g.origin.x, -4.4 + 0.5 * 8.8 / 6, 1e-12);
    EXPECT_NEAR(g.position(g.count() - 1).z, 6.4 - 0.5 * 12.8 / 9, 1e-12);
    // Probe p = i + nx (j + ny k).
    EXPECT_NEAR(g.position(1 + 6 * (2 + 4 * 3)).y, -0.4 + 2.5 * 5.8 / 4, 1e-12);
    EXPECT_EQ(g.strip_width(), 8 * 6 * 4 * 9);
    EXPECT_EQ(g.strip_height(), 4);
    // A flat scene still gets a layer of probes (one cell across).
    EXPECT_EQ(probe_grid_in_bounds({0, 0, 0}, {10, 0, 10}, 5).counts,
              (std::array<int, 3>{2, 1, 2}));
    EXPECT_EQ(test::error_of([] {
                  probe_grid_in_bounds({0, 0, 0}, {100, 10, 100}, 0.5);
              }),
              "a spacing of 0.5 m makes more than 4096 probes in the scene's bounds "
              "(100 x 10 x 100 m); use a larger spacing");
}

Manifest manifest_with_probes() {
    Manifest m;
    m.spec_hash = "0";
    m.scene = "/s.glb";
    m.camera = "C";
    m.mode = "screen";
    m.date = "2026-06-21";
    m.width = 4;
    m.height = 3;
    m.renderer = "blender";
    m.samples = 4;
    m.bounces = 2;
    m.sky = "sky.exr";
    m.probes = probe_grid_in_bounds({0, 0, 0}, {4, 2, 4}, 2);
    m.probe_sky = kProbeSkyPath;
    ManifestFrame f;
    f.minute = 600;
    f.direct = "direct/0000.exr";
    f.gi = "gi/0000.exr";
    f.probe_indirect = probe_indirect_path(0);
    m.frames.push_back(f);
    return m;
}

TEST(ProbeManifest, GridAndFilesRoundTrip) {
    const fs::path path = test::scratch_dir() / "manifest.json";
    write_manifest(path, manifest_with_probes());
    const Manifest m = read_manifest(path);
    ASSERT_TRUE(m.probes);
    EXPECT_EQ(m.probes->counts, (std::array<int, 3>{2, 1, 2}));
    EXPECT_EQ(m.probes->origin, glm::dvec3(1, 1, 1));
    EXPECT_EQ(m.probe_sky, "probes/sky.exr");
    EXPECT_EQ(m.frames[0].probe_indirect, "probes/indirect/0000.exr");
    // Without a grid the keys are absent and read back empty.
    Manifest plain = manifest_with_probes();
    plain.probes.reset();
    plain.frames[0].probe_indirect.clear();
    write_manifest(path, plain);
    EXPECT_EQ(read_text_file(path).find("probe"), std::string::npos);
    EXPECT_FALSE(read_manifest(path).probes);
}

TEST(ProbeManifest, BadProbeKeysAreNamed) {
    const fs::path path = test::scratch_dir() / "manifest.json";
    write_manifest(path, manifest_with_probes());
    const std::string good = read_text_file(path);
    auto error_with = [&](const std::string& from, const std::string& to) {
        std::string text = good;
        const auto at = text.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        text.replace(at, from.size(), to);
        write_text_file(path, text);
        return test::error_of([&] { read_manifest(path); });
    };
    EXPECT_EQ(error_with("\"tile\": [\n      8,\n      4\n    ]", "\"tile\": [16, 4]"),
              path.string() + ": probes.tile: must be [8, 4] (this build's tile)");
    EXPECT_EQ(error_with("\"counts\": [\n      2,", "\"counts\": [\n      0,"),
              path.string() + ": probes.counts: must be integers in [1, 4096]");
    // A frame's strip without the grid it belongs to (an unknown key is ignored).
    EXPECT_EQ(error_with("\"probes\": {", "\"not_probes\": {"),
              path.string() + ": frames[0].probe_indirect: needs a top-level 'probes' grid");
}

TEST(ProbeImport, StripsFitToShAndPcaKeepsTheDay) {
    ProbeDay day;
    day.grid = probe_grid_in_bounds({0, 0, 0}, {4, 2, 2}, 2);  // 2 x 1 x 1 probes
    ASSERT_EQ(day.grid.count(), 2);
    // Indirect light from a floor below, of a strength that changes over the
    // day and differs between the probes.
    const glm::vec3 up(0, 1, 0);
    const int frames = 5;
    for (int t = 0; t < frames; ++t) {
        Image strip(day.grid.strip_width(), day.grid.strip_height(), 3);
        for (int p = 0; p < 2; ++p)
            for (int y = 0; y < kProbeTileHeight; ++y)
                for (int x = 0; x < kProbeTileWidth; ++x) {
                    const glm::vec3 d = probe_tile_direction(x, y);
                    const float floor = (0.2f + 0.1f * t) * (1.0f - d.y) * 0.5f * float(p + 1);
                    for (int c = 0; c < 3; ++c) strip.at(p * kProbeTileWidth + x, y, c) = floor;
                }
        day.indirect.push_back(probe_sh(strip, day.grid));
    }
    day.sky = Image(kProbeShCoefficients, 2, 3);
    const std::vector<int> keys = {0, 2, 4};
    const PackProbes probes = compress_probes(day, keys);
    // The floor light is one pattern times a strength: rank 1.
    EXPECT_EQ(probes.components(), 1);
    ASSERT_EQ(probes.coefficients.size(), 3u);
    for (std::size_t t = 0; t < keys.size(); ++t)
        for (int p = 0; p < 2; ++p) {
            ShCoefficients sh;
            for (int i = 0; i < 9; ++i)
                sh[std::size_t(i)] =
                    probes.coefficients[t] * glm::vec3(probes.basis[0].at(i, p, 0),
                                                       probes.basis[0].at(i, p, 1),
                                                       probes.basis[0].at(i, p, 2));
            // (1 - cos) / 2 is of order 1, so the fit is exact: rounding only.
            const float strength = (0.2f + 0.1f * float(keys[t])) * float(p + 1);
            EXPECT_NEAR(sh_evaluate(sh, -up).x, strength, 1e-5);
            EXPECT_NEAR(sh_evaluate(sh, up).x, 0.0f, 1e-5);
        }
}

// A bake's probe strips are read once each, and one that is the wrong size
// or holds a NaN is named with its frame and file.
TEST(ProbeImport, BadStripsAreNamedWithTheirFrameAndFile) {
    const fs::path dir = test::scratch_dir();
    Bake bake;
    bake.dir = dir;
    ProbeGrid grid;
    grid.counts = {2, 1, 1};
    bake.manifest.probes = grid;
    ManifestFrame frame;
    frame.index = 0;
    frame.minute = 600;
    frame.probe_indirect = probe_indirect_path(0);
    bake.manifest.frames = {frame};
    bake.manifest.probe_sky = kProbeSkyPath;
    bake.rendered = {true};
    fs::create_directories(dir / "probes");
    const Image good(grid.strip_width(), grid.strip_height(), 3, 0.25f);
    write_exr(dir / kProbeSkyPath, good);
    write_exr(dir / probe_indirect_path(0), good);
    ASSERT_TRUE(read_probe_day(bake).has_value());
    const std::string where = (dir / "manifest.json").string() +
                              ": frame 0 (minute 600, 10:00): " + probe_indirect_path(0) + ": ";
    Image nan = good;
    nan.at(3, 2, 1) = std::nanf("");
    write_exr(dir / probe_indirect_path(0), nan);
    EXPECT_EQ(test::error_of([&] { read_probe_day(bake); }), where + "non-finite pixels");
    write_exr(dir / probe_indirect_path(0), Image(grid.strip_width() + 1, grid.strip_height(), 3));
    EXPECT_NE(test::error_of([&] { read_probe_day(bake); }).find(where), std::string::npos)
        << test::error_of([&] { read_probe_day(bake); });
}

Pack pack_with_linear_probes() {
    Pack pack;
    pack.keyframe_minutes = {600, 700};
    pack.sun = {{600, {0, 1, 0}, {1, 1, 1}, 0.5f}, {700, {0, 1, 0}, {1, 1, 1}, 1.0f}};
    PackProbes probes;
    probes.origin = {0, 0, 0};
    probes.spacing_m = {2, 1, 1};
    probes.counts = {3, 1, 1};
    Image basis(kProbeShCoefficients, 3, 3), sky(kProbeShCoefficients, 3, 3);
    for (int p = 0; p < 3; ++p)
        for (int c = 0; c < 3; ++c) {
            basis.at(0, p, c) = float(p + 1);  // isotropic, growing along x
            basis.at(2, p, c) = 0.5f;          // brighter facing up (+Y)
            sky.at(0, p, c) = 1.0f;
        }
    probes.basis = {basis};
    probes.coefficients = {1.0f, 3.0f};
    probes.sky = sky;
    pack.probes = probes;
    return pack;
}

TEST(ProbeField, InterpolatesInTimeAndSpaceAndClampsOutsideTheGrid) {
    const Pack pack = pack_with_linear_probes();
    const ProbeField field = probe_field_at(pack, 650);  // weight (1 + 3) / 2 = 2, s = 0.75
    const glm::vec3 side(1, 0, 0);                       // Y_2 = 0 there
    const float y0 = float(0.5 / std::sqrt(kPi));        // Y_00 = 1 / (2 sqrt(pi))
    // Halfway between probes 0 and 1 (x = 1 m): (1 + 2) / 2 x 2 x Y_0.
    EXPECT_NEAR(probe_radiance(field, {1, 0, 0}, side, kLayerIndirect).x, 3.0f * y0, 1e-5);
    EXPECT_NEAR(probe_radiance(field, {3.5f, 0, 0}, side, kLayerIndirect).x, 2 * 2.75f * y0, 1e-5);
    // Beyond the last probe and below the first: the nearest end's probes.
    EXPECT_NEAR(probe_radiance(field, {9, 5, -3}, side, kLayerIndirect).x, 2 * 3.0f * y0, 1e-5);
    EXPECT_NEAR(probe_radiance(field, {-9, 0, 0}, side, kLayerIndirect).x, 2 * 1.0f * y0, 1e-5);
    // The direction: facing up adds 2 x 0.5 x Y_1 term, Y_1 = sqrt(3 / (4 pi)).
    EXPECT_NEAR(probe_radiance(field, {0, 0, 0}, {0, 1, 0}, kLayerIndirect).x,
                2 * (y0 + 0.5f * float(std::sqrt(3.0 / (4.0 * kPi)))), 1e-5);
    // The sky term is s(t) x sky, separately selectable.
    EXPECT_NEAR(probe_radiance(field, {2, 0, 0}, side, kLayerSky).x, 0.75f * y0, 1e-6);
    EXPECT_NEAR(probe_radiance(field, {2, 0, 0}, side, kLayerSky | kLayerIndirect).x,
                0.75f * y0 + 2 * 2.0f * y0, 1e-5);
    // Outside the keyframes: no indirect light (like the images' weights).
    EXPECT_EQ(probe_radiance(probe_field_at(pack, 500), {2, 0, 0}, side, kLayerIndirect).x, 0.0f);
}

// Before the first keyframe and after the last, the probes' light fades with
// the images' to the dark samples beside the sunlit run (weights.h), so an
// added object is lit as the scene around it is. (Until 2026-12-14 the probes
// read no sun table: dark at 585, where the images still had half their light.)
TEST(ProbeField, FadesAtTheNightAsTheImagesWeightsDo) {
    Pack pack = pack_with_linear_probes();
    pack.sun.insert(pack.sun.begin(), PackSunSample{570, {0, 1, 0}, {0, 0, 0}, 0.0f});
    pack.sun.push_back(PackSunSample{730, {0, 1, 0}, {0, 0, 0}, 0.0f});
    // The images' weights with the probes' coefficients: the same table.
    Pack images = pack;
    images.coefficients = pack.probes->coefficients;
    images.basis.resize(pack.probes->basis.size());
    const glm::vec3 side(1, 0, 0);
    const float y0 = float(0.5 / std::sqrt(kPi));
    for (const double minute : {570.0, 585.0, 600.0, 650.0, 715.0, 730.0}) {
        SCOPED_TRACE("minute " + std::to_string(minute));
        const float w = weights_at(images, minute)[0];
        // Probe 0's isotropic term is 1 x w (Y_00 = y0 facing sideways).
        EXPECT_NEAR(probe_radiance(probe_field_at(pack, minute), {0, 0, 0}, side, kLayerIndirect).x,
                    w * y0, 1e-6);
    }
    // Halfway from the dark 09:30 to the 10:00 keyframe: half its weight of 1.
    EXPECT_FLOAT_EQ(weights_at(images, 585.0)[0], 0.5f);
    EXPECT_FLOAT_EQ(weights_at(images, 715.0)[0], 1.5f);
}

TEST(ProbeField, ProbesInsideGeometryAreLeftOutOfTheInterpolation) {
    // Probe 2 (x = 4 m) sees no sky at all: it is inside a pillar or a wall,
    // and its black light must not darken what is beside it.
    Pack pack = pack_with_linear_probes();
    for (int i = 0; i < kProbeShCoefficients; ++i)
        for (int c = 0; c < 3; ++c) pack.probes->sky.at(i, 2, c) = 0.0f;
    const ProbeField field = probe_field_at(pack, 650);
    EXPECT_EQ(field.valid, (std::vector<float>{1, 1, 0}));
    const glm::vec3 side(1, 0, 0);
    const float y0 = float(0.5 / std::sqrt(kPi));  // Y_00 = 1 / (2 sqrt(pi))
    // Between probes 1 and 2 only probe 1 counts, at full weight.
    EXPECT_NEAR(probe_radiance(field, {3.5f, 0, 0}, side, kLayerIndirect).x, 2 * 2.0f * y0, 1e-5);
    EXPECT_NEAR(probe_radiance(field, {2.5f, 0, 0}, side, kLayerSky).x, 0.75f * y0, 1e-6);
    // Beyond the last probe only the invalid one is around: no light.
    EXPECT_EQ(probe_radiance(field, {9, 0, 0}, side, kLayerIndirect | kLayerSky).x, 0.0f);
}

}  // namespace
}  // namespace sunlapse
