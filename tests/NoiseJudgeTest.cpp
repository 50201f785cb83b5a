// The judge with per-frame noise images (composite_judge.h): only what a
// candidate changes beyond the frame's noise band is judged, so the clean
// light passes against its noisy source while light that is really wrong
// still fails; and
// a bad noise file is refused with a line naming the frame and the file.
#include <gtest/gtest.h>

#include "sunlapse/bake_reader.h"
#include "sunlapse/composite_judge.h"
#include "sunlapse/error.h"
#include "sunlapse/import.h"
#include "synthetic_bake.h"
#include "test_support.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;

// 12 frames of rank-2 light with visible noise and the renderer's noise images.
test::SyntheticDay noisy_day() {
    return test::rank2_noisy_day(/*frames=*/12, /*step_minutes=*/30, /*swing_per_frame=*/0.5f,
                                 /*sigma=*/0.02f, /*seed=*/5, /*write_noise=*/true);
}

class NoiseJudge : public ::testing::Test {
  protected:
    void SetUp() override {
        day_ = noisy_day();
        dir_ = test::scratch_dir() / "bake";
        test::write_synthetic_bake(dir_, day_);
        bake_ = read_bake(dir_);
        usable_.assign(bake_.indirect.size(), true);
        options_.metric.fov_degrees = default_fov_degrees(day_.width);
        options_.max_failing_pixels = 0;  // the default 0.02 % at 48x36
    }
    test::SyntheticDay day_;
    fs::path dir_;
    Bake bake_;
    std::vector<bool> usable_;
    JudgeOptions options_;
};

TEST_F(NoiseJudge, TheCleanLightPassesOnlyWithTheNoiseBand) {
    const CompositeJudge with_noise(bake_, bake_.indirect, usable_, options_, &bake_.noise);
    const CompositeJudge without(bake_, bake_.indirect, usable_, options_);
    for (int t = 0; t < int(day_.minutes.size()); ++t) {
        SCOPED_TRACE("frame " + std::to_string(t));
        ASSERT_TRUE(with_noise.has_noise(t));
        EXPECT_FALSE(without.has_noise(t));
        const Image clean = day_.indirect(t);
        // The noise is visible: the noise-free light "fails" against the
        // noisy frame when the noise is not allowed for...
        EXPECT_FALSE(without.passes(without.judge(t, clean)));
        // ...and passes when it is.
        EXPECT_TRUE(with_noise.passes(with_noise.judge(t, clean)))
            << with_noise.judge(t, clean).pixels_failed << " pixels fail";
    }
}

TEST_F(NoiseJudge, LightThatIsReallyWrongStillFails) {
    const CompositeJudge judge(bake_, bake_.indirect, usable_, options_, &bake_.noise);
    for (int t = 0; t < int(day_.minutes.size()); ++t) {
        SCOPED_TRACE("frame " + std::to_string(t));
        // 30 % less indirect light everywhere: a change a viewer sees at
        // once, several times the noise (0.3 x ~0.3 against sigma 0.02).
        Image dim = day_.indirect(t);
        for (float& v : dim.pixels) v *= 0.7f;
        const PdiffResult r = judge.judge(t, dim);
        EXPECT_FALSE(judge.passes(r)) << r.pixels_failed << " pixels fail";
        // A region, not specks: measured 379-593 of the 1728 pixels per frame
        // (2026-12-14). 100 (6 %) is far above the allowance (0 pixels) and
        // the 0-1 pixels a band's Gaussian tail lets fail, and a quarter of
        // the least measured, so another seed's noise still clears it.
        EXPECT_GT(r.pixels_failed, 100);
    }
}

TEST_F(NoiseJudge, ABadNoiseFileIsRefusedNamingTheFrameAndTheFile) {
    write_exr(dir_ / test::frame_file("noise", 3), Image(10, 10, 3, 0.0f));
    const std::string message = test::error_of([&] { read_bake(dir_); });
    EXPECT_NE(message.find("frame 3 (minute 510, 08:30): noise file"), std::string::npos)
        << message;
    EXPECT_NE(message.find("noise/0003.exr"), std::string::npos) << message;
    EXPECT_NE(message.find("size"), std::string::npos) << message;

    write_exr(dir_ / test::frame_file("noise", 3), Image(day_.width, day_.height, 3, 0.0f));
    fs::remove(dir_ / test::frame_file("noise", 4));
    const std::string missing = test::error_of([&] { read_bake(dir_); });
    EXPECT_NE(missing.find("frame 4 (minute 540, 09:00): noise file"), std::string::npos)
        << missing;
    EXPECT_NE(missing.find("missing"), std::string::npos) << missing;
}

}  // namespace
}  // namespace sunlapse
