// The closed loop: it really grows K when a frame fails, and it does not
// chase Monte Carlo noise (a noisy but low-rank day still compresses).
#include <gtest/gtest.h>

#include <algorithm>

#include "sunlapse/import.h"
#include "synthetic_bake.h"
#include "test_support.h"

namespace sunlapse {
namespace {

// Three temporal components, each strong enough to see on its own.
test::SyntheticDay rank3_day() {
    test::SyntheticDay day;
    day.minutes = test::minutes_from(480, 20, 12);
    day.indirect = test::low_rank_indirect(
        day.width, day.height,
        {[](int) { return 0.3f; }, [](int f) { return 0.3f * std::sin(0.6f * f); },
         [](int f) { return 0.3f * std::cos(1.3f * f); }});
    return day;
}

ImportResult run(const test::SyntheticDay& day, ImportOptions options, const std::string& name) {
    const auto dir = test::scratch_dir() / name;
    test::write_synthetic_bake(dir, day);
    return import_bake(dir, options);
}

TEST(ClosedLoop, GrowsKUntilEveryFramePasses) {
    ImportOptions options;
    options.keyframes = KeyframeMode::All;
    options.components = 1;

    // Without the loop, one component leaves frames visibly wrong...
    options.quality = QualityMode::None;
    const ImportResult open = run(rank3_day(), options, "open");
    EXPECT_EQ(open.pack.components(), 1);
    long worst = 0;
    for (const FrameReport& f : open.report.frames) worst = std::max(worst, f.failing_pixels);
    EXPECT_GT(worst, open.report.max_failing_pixels);

    // ...with it, K grows to three and every frame passes.
    options.quality = QualityMode::Invisible;
    const ImportResult closed = run(rank3_day(), options, "closed");
    EXPECT_EQ(closed.pack.components(), 3);
    EXPECT_TRUE(closed.report.all_pass);
    ASSERT_GE(closed.report.closed_loop.size(), 3u);
    EXPECT_EQ(closed.report.closed_loop[0].components, 1);
    EXPECT_FALSE(closed.report.closed_loop[0].passed);
    EXPECT_GE(closed.report.closed_loop[0].first_failing_frame, 0);
    for (const FrameReport& f : closed.report.frames)
        EXPECT_LE(f.failing_pixels, closed.report.max_failing_pixels) << "frame " << f.index;
}

TEST(ClosedLoop, StartingHighFindsTheSmallestPassingK) {
    ImportOptions options;
    options.keyframes = KeyframeMode::All;
    options.components = 10;
    const ImportResult r = run(rank3_day(), options, "high");
    EXPECT_EQ(r.pack.components(), 3);
    EXPECT_TRUE(r.report.all_pass);
}

// A rank-2 day with render noise the metric can see.
test::SyntheticDay noisy_day() {
    return test::rank2_noisy_day(/*frames=*/40, /*step_minutes=*/15, /*swing_per_frame=*/0.2f,
                                 /*sigma=*/0.05f, /*seed=*/11, /*write_noise=*/false);
}

TEST(ClosedLoop, NoisyLowRankDayStillCompresses) {
    ImportOptions options;
    const ImportResult r = run(noisy_day(), options, "denoised");
    EXPECT_TRUE(r.report.noise.applied) << r.report.noise.reason;
    EXPECT_EQ(r.report.noise.signal_components, 2);
    EXPECT_TRUE(r.report.all_pass);
    EXPECT_LE(r.pack.components(), 2);
    EXPECT_LT(r.pack.keyframes(), 20);  // fewer than half the frames
    // The reference is the clean day: the noise it removed is about sigma.
    const FrameReport& f = r.report.frames[10];
    EXPECT_NEAR(f.noise_rms, 0.05, 0.01);
}

TEST(ClosedLoop, JudgedAgainstTheNoisyFramesItWouldChaseNoise) {
    // The control: the same day judged against the frames as baked needs far
    // more (the noise itself is what fails), which is why the reference is denoised.
    ImportOptions options;
    options.reference = ReferenceMode::AsBaked;
    const ImportResult r = run(noisy_day(), options, "as_baked");
    EXPECT_GT(r.pack.keyframes() * std::max(1, r.pack.components()), 2 * 20)
        << r.pack.keyframes() << " keyframes, " << r.pack.components() << " components";
}

// The same low-rank day as a Blender bake makes it, with each frame's noise
// image (two "half-sample renders" per frame, synthetic_bake.h). Noise sigma
// 0.02 on light of ~0.3 (7 %): visible everywhere to the metric at 48x36.
// Measured (docs/import.md): with 0.03 the noise band's Gaussian tail already
// makes single pixels fail (K 12, 27 keyframes), with 0.05 K 21.
constexpr float kMaskedNoiseSigma = 0.02f;
test::SyntheticDay noisy_day_with_noise_images() {
    test::SyntheticDay day = noisy_day();
    day.write_noise = true;
    day.noise_sigma = kMaskedNoiseSigma;
    return day;
}

TEST(ClosedLoop, WithNoiseImagesTheNoisyDayCompresses) {
    // Defaults: adaptive keyframes, --quality invisible, the metric's default
    // --max-failing (0 pixels at 48x36: not one pixel may fail).
    const ImportResult r = run(noisy_day_with_noise_images(), ImportOptions{}, "allowed");
    EXPECT_TRUE(r.report.noise_band);
    // The noise band, not the spectral estimate, keeps the loop off the noise.
    EXPECT_FALSE(r.report.noise.applied) << r.report.noise.reason;
    EXPECT_TRUE(r.report.all_pass);
    // The day has rank 2; one more is allowed for the noise the keyframes
    // carry into the basis.
    EXPECT_GE(r.pack.components(), 1);
    EXPECT_LE(r.pack.components(), 3);
    EXPECT_LT(r.pack.keyframes(), 20);  // fewer than half the frames
    std::printf("with noise images: K %d, %d keyframes\n", r.pack.components(), r.pack.keyframes());
    // Every frame is judged, and its noise image measures sigma.
    for (const FrameReport& f : r.report.frames) {
        ASSERT_TRUE(f.usable);
        // 5184 values per frame: the rms of sigma-noise is sigma within ~2 %.
        EXPECT_NEAR(f.noise_rms, kMaskedNoiseSigma, 0.1 * kMaskedNoiseSigma) << "frame " << f.index;
    }
}

TEST(ClosedLoop, TheSameNoiseImagesIgnoredTheLoopChasesNoise) {
    // The control: the very same files judged against the frames as baked and
    // without noise bands (--reference baked): the noise itself fails, K and the
    // keyframes grow.
    ImportOptions options;
    options.reference = ReferenceMode::AsBaked;
    const ImportResult masked = run(noisy_day_with_noise_images(), ImportOptions{}, "allowed2");
    const ImportResult r = run(noisy_day_with_noise_images(), options, "unmasked");
    EXPECT_FALSE(r.report.noise_band);
    EXPECT_GT(r.pack.keyframes() * std::max(1, r.pack.components()),
              2 * masked.pack.keyframes() * masked.pack.components())
        << r.pack.keyframes() << " keyframes, " << r.pack.components() << " components against "
        << masked.pack.keyframes() << " and " << masked.pack.components() << " with noise bands";
}

}  // namespace
}  // namespace sunlapse
