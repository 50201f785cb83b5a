// Per-frame noise images from a real Blender bake (64x48, 16 samples, 3
// frames of the demo hall): every frame gets noise/NNNN.exr, the manifest
// names it, it measures noise that is there and small next to the light, and
// a frame missing only its noise image is rendered again on resume, alone.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "bake_fixture.h"
#include "sunlapse/bake.h"
#include "sunlapse/image.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using namespace sunlapse::test;

double rms(const std::vector<float>& values) {
    double sum = 0;
    for (float v : values) sum += double(v) * double(v);
    return std::sqrt(sum / double(values.size()));
}

std::vector<float> indirect_of(const fs::path& bake, int index) {
    const Image direct = read_image(bake / direct_image_path(index));
    const Image gi = read_image(bake / gi_image_path(index));
    std::vector<float> out(gi.pixels.size());
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = gi.pixels[i] - direct.pixels[i];
    return out;
}

class NoiseBake : public ::testing::Test {
  protected:
    void SetUp() override {
        if (!have_program("blender"))
            GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
        dir_ = scratch_dir();
        spec_.first_minute = 120;  // 02:00 night, 07:00, 12:00
        spec_.last_minute = 720;
        spec_.step_minutes = 300;
        out_ = dir_ / "out";
    }
    RunResult bake() const {
        return run_cli("bake " + quoted(write_tiny_spec(dir_, spec_)) + " -o " + quoted(out_) +
                       " --jobs 1");
    }
    fs::path dir_, out_;
    TinySpec spec_;
};

TEST_F(NoiseBake, EveryFrameHasANoiseImageThatMeasuresItsNoiseAndResumesAlone) {
    const RunResult first = bake();
    ASSERT_EQ(first.exit_code, 0) << first.output;
    const auto manifest = nlohmann::json::parse(read_text(out_ / "manifest.json"));
    ASSERT_EQ(manifest["frames"].size(), 3u);
    std::vector<std::vector<float>> noise;
    for (const auto& frame : manifest["frames"]) {
        const int index = frame["index"];
        SCOPED_TRACE("frame " + std::to_string(index));
        ASSERT_TRUE(frame.contains("noise"));
        ASSERT_EQ(frame["noise"], noise_image_path(index));
        EXPECT_EQ(check_exr(out_ / noise_image_path(index), spec_.width, spec_.height), "");
        noise.push_back(read_image(out_ / noise_image_path(index)).pixels);
    }
    // Night: no render, so no noise at all.
    EXPECT_EQ(rms(noise[0]), 0.0);
    for (int index : {1, 2}) {
        SCOPED_TRACE("frame " + std::to_string(index));
        const double noise_rms = rms(noise[std::size_t(index)]);
        const double light_rms = rms(indirect_of(out_, index));
        std::printf("frame %d: noise rms %.4g, indirect rms %.4g (ratio %.3f)\n", index, noise_rms,
                    light_rms, noise_rms / light_rms);
        EXPECT_GT(noise_rms, 0.0);
        // 16 samples in a closed hall: the noise is visible but far below the
        // light itself (measured about 0.2 of the indirect rms here); half of
        // it would mean the two renders do not show the same scene.
        EXPECT_LT(noise_rms, 0.5 * light_rms);
        // Zero mean: (I_a - I_b) / 2 of two renders of one frame; a mean
        // beyond a tenth of its rms would be a bias between the two renders.
        double mean = 0;
        for (float v : noise[std::size_t(index)]) mean += v;
        mean /= double(noise[std::size_t(index)].size());
        EXPECT_LT(std::abs(mean), 0.1 * noise_rms);
    }
    // Seeds of their own per frame: the two sunlit frames' noise images are
    // uncorrelated (with one seed for the day they were strongly correlated).
    double ab = 0, aa = 0, bb = 0;
    for (std::size_t i = 0; i < noise[1].size(); ++i) {
        ab += double(noise[1][i]) * noise[2][i];
        aa += double(noise[1][i]) * noise[1][i];
        bb += double(noise[2][i]) * noise[2][i];
    }
    const double correlation = ab / std::sqrt(aa * bb);
    // 9216 values: independent noise gives |r| ~ 0.01; 0.2 is far beyond chance.
    EXPECT_LT(std::abs(correlation), 0.2) << "correlation " << correlation;

    // Resume: a frame that lost only its noise image is rendered again, alone.
    const auto kept_time = fs::last_write_time(out_ / direct_image_path(1));
    const auto redone_time = fs::last_write_time(out_ / direct_image_path(2));
    fs::remove(out_ / noise_image_path(2));
    const RunResult second = bake();
    ASSERT_EQ(second.exit_code, 0) << second.output;
    EXPECT_NE(second.output.find("2 of 3 frames already done; rendering 1"), std::string::npos)
        << second.output;
    EXPECT_EQ(check_exr(out_ / noise_image_path(2), spec_.width, spec_.height), "");
    EXPECT_EQ(fs::last_write_time(out_ / direct_image_path(1)), kept_time);
    EXPECT_NE(fs::last_write_time(out_ / direct_image_path(2)), redone_time);
    const auto resumed = nlohmann::json::parse(read_text(out_ / "manifest.json"));
    EXPECT_EQ(resumed["frames"][2]["noise"], noise_image_path(2));
}

}  // namespace
}  // namespace sunlapse
