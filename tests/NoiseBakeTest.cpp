// Per-frame noise images from a real Blender bake (64x48, 16 samples, 3
// frames of the demo hall): every frame gets noise/NNNN.exr, the manifest
// names it, it measures noise that is there and small next to the light, and
// a frame missing only its noise image is rendered again on resume, alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "bake_fixture.h"
#include "sunlapse/bake.h"
#include "sunlapse/image.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using namespace sunlapse::test;

// Means over 8 x 8 blocks of an RGB image (64x48: 8 x 6 blocks x 3 channels).
std::vector<float> block_means(const std::vector<float>& rgb, int width, int height) {
    constexpr int kBlock = 8;
    std::vector<float> out;
    for (int by = 0; by + kBlock <= height; by += kBlock)
        for (int bx = 0; bx + kBlock <= width; bx += kBlock)
            for (int c = 0; c < 3; ++c) {
                double sum = 0;
                for (int y = by; y < by + kBlock; ++y)
                    for (int x = bx; x < bx + kBlock; ++x)
                        sum += rgb[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3 + c];
                out.push_back(float(sum / (kBlock * kBlock)));
            }
    return out;
}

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
        const std::vector<float> light = indirect_of(out_, index);
        const double noise_rms = rms(noise[std::size_t(index)]);
        const double noise_blocks = rms(block_means(noise[std::size_t(index)], 64, 48));
        const double light_blocks = rms(block_means(light, 64, 48));
        std::printf("frame %d: noise rms %.4g, indirect rms %.4g; over 8x8 blocks %.4g and %.4g\n",
                    index, noise_rms, rms(light), noise_blocks, light_blocks);
        EXPECT_GT(noise_rms, 0.0);
        // 16 samples of a closed hall lit through windows: per pixel the noise
        // is large (measured 0.57 and 0.66 of the indirect light's rms, again
        // on 2026-12-14), but well below the light: 0.8 leaves room for
        // another Cycles build's sampling...
        EXPECT_LT(noise_rms, 0.8 * rms(light));
        // ...and independent from pixel to pixel, so over 8 x 8 blocks it
        // averages down ~8-fold while the light does not: far below it there
        // (expected ~0.6 / 8 = 0.08 of the light; 0.2 would mean correlated
        // noise or renders that disagree).
        EXPECT_LT(noise_blocks, 0.2 * light_blocks);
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
