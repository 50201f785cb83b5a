// The screen features the importer's denoiser is guided by (docs/manifest.md
// "features"): `sunlapse bake` renders them once with the sky and names them
// in the manifest; blender_render.py --features-only adds them to a bake that
// has none without touching its frames. Tiny: the demo hall at 64x48, one
// frame of 4 samples.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "bake_fixture.h"
#include "sunlapse/image.h"
#include "sunlapse/manifest.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace sunlapse;

namespace {

class FeaturesBake : public ::testing::Test {
  protected:
    void SetUp() override {
        if (!test::have_program("blender"))
            GTEST_SKIP() << "blender is not installed (apt-get install blender)";
        dir_ = test::scratch_dir();
        test::TinySpec spec;
        spec.first_minute = spec.last_minute = 780;  // one sunlit frame
        spec.samples = 4;
        spec.bounces = 1;
        const fs::path path = test::write_tiny_spec(dir_, spec);
        bake_ = dir_ / "bake";
        const test::RunResult r = test::run_cli("bake " + test::quoted(path) + " -o " +
                                                test::quoted(bake_) + " --threads 2");
        ASSERT_EQ(r.exit_code, 0) << r.output;
        spec_ = path;
    }
    fs::path dir_, bake_, spec_;
};

TEST_F(FeaturesBake, TheBakeRendersAndNamesTheFeatures) {
    const Manifest m = read_manifest(bake_ / "manifest.json");
    ASSERT_EQ(m.features_normal, "features_normal.exr");
    ASSERT_EQ(m.features_albedo, "features_albedo.exr");
    const Image normal = read_image(bake_ / m.features_normal);
    const Image albedo = read_image(bake_ / m.features_albedo);
    ASSERT_EQ(normal.width, 64);
    ASSERT_EQ(normal.height, 48);
    ASSERT_TRUE(albedo.same_size(normal));
    // Inside a surface the normal is a unit vector; a pixel over an edge holds
    // the pixel-filtered mean of both sides' (shorter), one that sees no
    // surface (the sky through a window) 0. Most of the hall's pixels are
    // inside a surface: at least half within 1 % of unit length, none longer.
    int unit = 0;
    for (int y = 0; y < normal.height; ++y)
        for (int x = 0; x < normal.width; ++x) {
            double length2 = 0;
            for (int c = 0; c < 3; ++c) length2 += double(normal.at(x, y, c)) * normal.at(x, y, c);
            const double length = std::sqrt(length2);
            ASSERT_LT(length, 1.01) << x << "," << y;
            unit += std::abs(length - 1.0) < 0.01;
            for (int c = 0; c < 3; ++c) {
                ASSERT_GE(albedo.at(x, y, c), 0.0f) << x << "," << y;  // a reflectance
                ASSERT_LE(albedo.at(x, y, c), 1.0f) << x << "," << y;
            }
        }
    EXPECT_GT(unit, normal.width * normal.height / 2) << unit << " unit normals";
    // A rerun finds everything done: the features are not rendered again.
    const test::RunResult again =
        test::run_cli("bake " + test::quoted(spec_) + " -o " + test::quoted(bake_));
    ASSERT_EQ(again.exit_code, 0) << again.output;
    EXPECT_NE(again.output.find("complete"), std::string::npos) << again.output;
    EXPECT_EQ(read_manifest(bake_ / "manifest.json").features_normal, "features_normal.exr");
}

TEST_F(FeaturesBake, FeaturesOnlyAddsThemWithoutTouchingTheFrames) {
    Manifest m = read_manifest(bake_ / "manifest.json");
    const Image gi_before = read_image(bake_ / m.frames[0].gi);
    const Image normal_before = read_image(bake_ / m.features_normal);
    fs::remove(bake_ / m.features_normal);
    fs::remove(bake_ / m.features_albedo);
    m.features_normal.clear();
    m.features_albedo.clear();
    write_manifest(bake_ / "manifest.json", m);
    // What an existing bake from before the features looks like.
    ASSERT_EQ(read_manifest(bake_ / "manifest.json").features_normal, "");
    const fs::path script = test::source_root() / "bake_scripts/blender_render.py";
    const test::RunResult r =
        test::run_command("blender -b --factory-startup -noaudio -P " + test::quoted(script) +
                          " -- --manifest " + test::quoted(bake_ / "manifest.json") + " --out " +
                          test::quoted(bake_) + " --features-only --threads 2");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Manifest after = read_manifest(bake_ / "manifest.json");
    EXPECT_EQ(after.features_normal, "features_normal.exr");
    EXPECT_EQ(after.features_albedo, "features_albedo.exr");
    EXPECT_EQ(after.frames[0].gi, m.frames[0].gi);
    EXPECT_EQ(read_image(bake_ / after.frames[0].gi).pixels, gi_before.pixels);
    // The same camera, scene and samples give the same first-hit normals.
    const Image normal = read_image(bake_ / after.features_normal);
    ASSERT_TRUE(normal.same_size(normal_before));
    double largest = 0;
    for (std::size_t i = 0; i < normal.pixels.size(); ++i)
        largest = std::max(largest, double(std::abs(normal.pixels[i] - normal_before.pixels[i])));
    // Same seed, same samples: Cycles' render is deterministic on one machine
    // up to thread scheduling of float sums; 1e-3 of a unit vector.
    EXPECT_LT(largest, 1e-3);
    // --features-only with --frames is refused in one line.
    const test::RunResult both =
        test::run_command("blender -b --factory-startup -noaudio -P " + test::quoted(script) +
                          " -- --manifest " + test::quoted(bake_ / "manifest.json") + " --out " +
                          test::quoted(bake_) + " --features-only --frames 0");
    EXPECT_NE(both.exit_code, 0);
    EXPECT_NE(both.output.find("blender_render: error: --features-only renders the features alone"),
              std::string::npos)
        << both.output;
}

}  // namespace
