// The manifest's sky_samples reach Cycles (bake_scripts/blender_render.py):
// the ONE sky image is rendered with them, the frames keep their own samples,
// and a manifest from before the key renders the sky with the frames'
// samples. Tiny: the demo hall at 32x24, a few samples; Cycles prints
// "Sample N/N" when a render finishes, which says what each render used.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "sunlapse/files.h"
#include "sunlapse/manifest.h"
#include "sunlapse/sun.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace sunlapse;

namespace {

// The demo hall at noon on the solstice: one sunlit frame.
Manifest tiny_hall(int samples, int sky_samples) {
    Manifest m;
    m.scene = fs::canonical(test::source_root() / "scenes/hall.glb").string();
    m.camera = "ViewCamera";
    m.mode = "screen";
    m.date = "2024-06-21";
    m.width = 32;
    m.height = 24;
    m.renderer = "blender";
    m.samples = samples;
    m.sky_samples = sky_samples;  // 0: absent from the JSON
    m.bounces = 2;
    m.sky_irradiance = sky_irradiance_at_scale_one_w_m2();
    ManifestFrame f;
    f.index = 0;
    f.minute = 780;
    f.sun_elevation_deg = 50;
    f.sun_azimuth_deg = 180;
    f.sun_direction = direction_from_elevation_azimuth(50, 180);
    f.sun_irradiance = direct_normal_irradiance_w_m2(50);
    f.sky_scale = sky_scale(50);
    m.frames.push_back(f);
    return m;
}

test::RunResult render(const fs::path& manifest, const fs::path& out, const std::string& what) {
    const fs::path script = test::source_root() / "bake_scripts/blender_render.py";
    return test::run_command("blender -b --factory-startup -noaudio -P '" + script.string() +
                             "' -- --manifest '" + manifest.string() + "' --out '" + out.string() +
                             "' " + what + " --threads 2");
}

bool finished_with(const std::string& log, int samples) {
    const std::string n = std::to_string(samples);
    return log.find("Sample " + n + "/" + n + "\n") != std::string::npos;
}

class SkySamples : public ::testing::Test {
  protected:
    void SetUp() override {
        if (!test::have_program("blender"))
            GTEST_SKIP() << "blender is not installed (apt-get install blender)";
        dir_ = test::scratch_dir();
    }
    fs::path dir_;
};

TEST_F(SkySamples, TheSkyImageHasItsOwnSamplesAndTheFramesKeepTheirs) {
    write_manifest(dir_ / "manifest.json", tiny_hall(4, 24));
    const test::RunResult r = render(dir_ / "manifest.json", dir_, "--frames 0 --sky");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(fs::exists(dir_ / "sky.exr"));
    EXPECT_TRUE(finished_with(r.output, 24)) << "the sky was not rendered with 24 samples\n"
                                             << r.output;
    // The frame: two half renders (a, b) of 4 / 2 samples each.
    EXPECT_TRUE(finished_with(r.output, 2)) << r.output;
    EXPECT_FALSE(finished_with(r.output, 4)) << r.output;
}

TEST_F(SkySamples, AManifestWithoutTheKeyRendersTheSkyWithTheFramesSamples) {
    write_manifest(dir_ / "manifest.json", tiny_hall(6, 0));
    ASSERT_EQ(read_text_file(dir_ / "manifest.json").find("sky_samples"), std::string::npos);
    const test::RunResult r = render(dir_ / "manifest.json", dir_, "--sky");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(finished_with(r.output, 6)) << r.output;
}

TEST_F(SkySamples, ABadValueIsOneLineNamingTheKey) {
    write_manifest(dir_ / "manifest.json", tiny_hall(4, 0));
    nlohmann::json j = nlohmann::json::parse(read_text_file(dir_ / "manifest.json"));
    j["sky_samples"] = 0;
    write_text_file(dir_ / "manifest.json", j.dump());
    const test::RunResult r = render(dir_ / "manifest.json", dir_, "--sky");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.output.find("blender_render: error: "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("key 'sky_samples' must be a positive integer, got 0"),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "sky.exr"));
}

}  // namespace
