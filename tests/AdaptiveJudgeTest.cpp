// How `bake --adaptive` judges an interval by its middle frame
// (adaptive_bake.h MiddleFrameJudge, and its margin below the import's
// allowance: AdaptiveBakeMargin), on synthetic bake folders: beyond a noise
// band, as the importer judges (composite_judge.h), so a noisy but smooth day
// passes where the same day without noise images fails, while a real change
// of the light still fails; the band is that of the three frames' noise
// (interpolated_frame_noise()), so ends noisier than the middle pass too; and
// with the importer's numbers exactly given that noise as the middle's (same
// exposure rule, same failing pixels, the same guided denoising when the bake
// has screen features). AdaptiveQuietHalves: a failed interval's half judged
// by its ends before its middle is rendered (judge_half()), on days whose
// light patch switches on between two frames.
#include <gtest/gtest.h>

#include <algorithm>

#include "bake_fixture.h"
#include "sunlapse/adaptive_bake.h"
#include "sunlapse/bake_reader.h"
#include "sunlapse/composite_judge.h"
#include "sunlapse/import_denoise.h"
#include "sunlapse/keyframes.h"
#include "synthetic_bake.h"
#include "test_support.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 9;  // 07:00 to 11:00 every 30 minutes
constexpr int kMiddle = kFrames / 2;

// A 48 x 36 day of `frames` frames every 30 minutes from 07:00, its indirect
// light smooth and changing by `slope` a frame (0: steady), linearly.
test::SyntheticDay linear_day(int frames, float slope) {
    test::SyntheticDay day;
    day.width = 48;
    day.height = 36;
    day.minutes = test::minutes_from(420, 30, frames);
    day.indirect = test::low_rank_indirect(
        day.width, day.height,
        {[=](int f) { return 0.2f + slope * f; }, [=](int f) { return 0.1f + 0.5f * slope * f; }});
    return day;
}

// Indirect light linear in time, so the interpolation of the day's two ends
// is the middle frame's light exactly and only noise (or `middle_scale`)
// tells them apart. Noise of sigma 0.02 against light of ~0.3 is visible to
// the metric (the importer's NoiseJudgeTest: the clean light fails against it).
test::SyntheticDay smooth_noisy_day(bool write_noise, float middle_scale = 1.0f) {
    test::SyntheticDay day = linear_day(kFrames, 0.01f);
    const auto linear = day.indirect;
    day.indirect = [=](int f) {
        Image image = linear(f);
        if (f == kMiddle)
            for (float& v : image.pixels) v *= middle_scale;
        return image;
    };
    day.noise_sigma = 0.02f;
    day.seed = 11;
    day.write_noise = write_noise;
    return day;
}

struct WrittenBake {
    fs::path dir;
    Manifest manifest;
};

// In `dir`, or in a fresh scratch folder (test::scratch_dir() empties it).
WrittenBake write_day(const test::SyntheticDay& day, const fs::path& dir = {}) {
    WrittenBake out;
    out.dir = dir.empty() ? test::scratch_dir() / "bake" : dir;
    out.manifest = test::write_synthetic_bake(out.dir, day);
    return out;
}

JudgeOptions options_for(const Manifest& m) {
    return adaptive_judge_options(m, MaxFailing{});
}

double alpha_of(const Manifest& m, int a, int mid, int b) {
    return double(m.frames[mid].minute - m.frames[a].minute) /
           double(m.frames[b].minute - m.frames[a].minute);
}

// The importer's judge (CompositeJudge) of frame `mid` interpolated from a and
// b, its noise image replaced by interpolated_frame_noise() of the three
// frames': what MiddleFrameJudge judges, the other way round.
PdiffResult importer_judge_with_the_ends_noise(const Bake& read, int a, int mid, int b,
                                               const JudgeOptions& options) {
    const double alpha = alpha_of(read.manifest, a, mid, b);
    std::vector<Image> noise = read.noise;
    noise[mid] = interpolated_frame_noise(read.noise[mid], read.noise[a], read.noise[b], alpha);
    const CompositeJudge importer(
        read, read.indirect, std::vector<bool>(read.manifest.frames.size(), true), options, &noise);
    return importer.judge(mid, interpolated_indirect(read.indirect[a], read.indirect[b], alpha));
}

TEST(AdaptiveJudge, TheInterpolatedFramesNoiseIsTheMiddlesWhereTheEndsAreAlike) {
    Image middle(4, 2, 3, 0.0f);
    for (std::size_t i = 0; i < middle.pixels.size(); ++i)
        middle.pixels[i] = 0.01f * float(i) - 0.1f;  // signed, as (I_a - I_b) / 2 is
    for (const double alpha : {0.5, 3.0 / 7.0}) {
        const Image same = interpolated_frame_noise(middle, middle, middle, alpha);
        const Image none = interpolated_frame_noise(middle, Image(), Image(), alpha);
        for (std::size_t i = 0; i < middle.pixels.size(); ++i) {
            EXPECT_NEAR(same.pixels[i], std::abs(middle.pixels[i]), 1e-6f);
            EXPECT_NEAR(none.pixels[i], std::abs(middle.pixels[i]), 1e-6f);
        }
    }
    // An end three times as noisy, at the middle (alpha 1/2): the residual's
    // variance 1 + 9 / 4 + 1 / 4 over the stationary 1 + 1 / 4 + 1 / 4.
    Image loud = middle;
    for (float& v : loud.pixels) v *= 3;
    const Image mixed = interpolated_frame_noise(middle, loud, middle, 0.5);
    for (std::size_t i = 0; i < middle.pixels.size(); ++i)
        EXPECT_NEAR(mixed.pixels[i], std::abs(middle.pixels[i]) * std::sqrt(3.5 / 1.5), 1e-6f);
    // The other end is the one that weighs more near it.
    const Image near_last = interpolated_frame_noise(middle, middle, loud, 0.75);
    const Image near_first = interpolated_frame_noise(middle, loud, middle, 0.75);
    EXPECT_GT(near_last.pixels[0], near_first.pixels[0]);

    const std::string message = test::error_of(
        [&] { interpolated_frame_noise(middle, Image(2, 2, 3, 0.0f), middle, 0.5); });
    EXPECT_NE(message.find("noise images differ in size"), std::string::npos) << message;
}

// The smooth day with noise that moves with the light: every frame but the
// middle is `ends_sigma` noisy, the middle frame quiet (a sun patch at the
// ends, shade at the middle), each with its noise image.
test::SyntheticDay noisy_ends_day(float ends_sigma, float middle_sigma, float middle_scale) {
    test::SyntheticDay day = smooth_noisy_day(/*write_noise=*/true, middle_scale);
    day.noise_sigma_of = [=](int f) { return f == kMiddle ? middle_sigma : ends_sigma; };
    return day;
}

TEST(AdaptiveJudge, EndsNoisierThanTheMiddlePassWithTheirNoiseInTheBand) {
    // The ends' noise (sigma 0.02, the interpolation's sqrt(1/2) of it) is
    // what tells the interpolation from the quiet middle (sigma 0.004): the
    // middle's band alone takes it for a change, as a bake without noise
    // images takes its noise (ANoisySmoothDayPassesOnlyWithTheNoiseBand).
    // 2 pixels allowed of 1728: measured over 8 noise seeds, the band of the
    // three frames' noise fails 0 or 1 (its Gaussian tail), the middle's
    // alone 13 to 51 (30 at this seed).
    const WrittenBake bake = write_day(noisy_ends_day(0.02f, 0.004f, 1.0f));
    const JudgeOptions options = adaptive_judge_options(bake.manifest, MaxFailing::parse("2"));
    MiddleFrameJudge judge(bake.dir, bake.manifest, options);
    const PdiffResult passed = judge.judge(0, kMiddle, kFrames - 1);
    EXPECT_TRUE(judge.passes(passed)) << passed.pixels_failed << " pixels fail";

    Bake read = read_bake(bake.dir);
    const CompositeJudge middles_band_only(read, read.indirect, std::vector<bool>(kFrames, true),
                                           options, &read.noise);
    const PdiffResult failed = middles_band_only.judge(
        kMiddle, interpolated_indirect(read.indirect[0], read.indirect[kFrames - 1], 0.5));
    EXPECT_FALSE(middles_band_only.passes(failed)) << failed.pixels_failed << " pixels fail";

    // The wider band still sees a change a viewer sees at once: the same
    // 30 % dimming fails as on the evenly noisy day (more than 100 of 1728).
    const WrittenBake dimmer = write_day(noisy_ends_day(0.02f, 0.004f, 0.7f));
    MiddleFrameJudge dimmer_judge(dimmer.dir, dimmer.manifest, options);
    const PdiffResult dimmed = dimmer_judge.judge(0, kMiddle, kFrames - 1);
    EXPECT_GT(dimmed.pixels_failed, 100);
}

TEST(AdaptiveJudge, ANoisySmoothDayPassesOnlyWithTheNoiseBand) {
    const WrittenBake with_noise = write_day(smooth_noisy_day(/*write_noise=*/true));
    MiddleFrameJudge judge(with_noise.dir, with_noise.manifest, options_for(with_noise.manifest));
    EXPECT_TRUE(judge.has_noise(kMiddle));
    const PdiffResult passed = judge.judge(0, kMiddle, kFrames - 1);
    EXPECT_TRUE(judge.passes(passed)) << passed.pixels_failed << " pixels fail";

    // The same day and noise level, but the bake has no noise images: the
    // interval's noise alone is then judged, and fails.
    const WrittenBake without = write_day(smooth_noisy_day(/*write_noise=*/false));
    MiddleFrameJudge plain(without.dir, without.manifest, options_for(without.manifest));
    EXPECT_FALSE(plain.has_noise(kMiddle));
    const PdiffResult failed = plain.judge(0, kMiddle, kFrames - 1);
    EXPECT_FALSE(plain.passes(failed)) << failed.pixels_failed << " pixels fail";
}

TEST(AdaptiveJudge, AMiddleFrameThirtyPercentDimmerStillFails) {
    const WrittenBake bake = write_day(smooth_noisy_day(/*write_noise=*/true, 0.7f));
    MiddleFrameJudge judge(bake.dir, bake.manifest, options_for(bake.manifest));
    const PdiffResult r = judge.judge(0, kMiddle, kFrames - 1);
    EXPECT_FALSE(judge.passes(r)) << r.pixels_failed << " pixels fail";
    // A change a viewer sees at once: far more than the allowance (0 pixels
    // at 48 x 36) fail, not a few noise-borne ones. 100 of 1728 is what the
    // importer's NoiseJudgeTest asks of the same dimming.
    EXPECT_GT(r.pixels_failed, 100);
}

TEST(AdaptiveJudge, DenoisedJudgesTheFramesTheImporterDenoises) {
    // As `sunlapse import --denoise auto` judges a bake with noise images
    // (import.cpp: denoise_bake_frames(), whose noise images are the band-
    // equivalent ones the judge reads). Whether the smooth day passes then is the
    // denoiser's matter (measured: 3 pixels fail here, 0 allowed, 48 x 36);
    // that both judges agree, and that a real change fails, is this one's.
    const DenoiseOptions denoise;
    for (const float middle_scale : {1.0f, 0.7f}) {
        SCOPED_TRACE("middle frame x " + std::to_string(middle_scale));
        const WrittenBake bake = write_day(smooth_noisy_day(/*write_noise=*/true, middle_scale));
        const JudgeOptions options = options_for(bake.manifest);
        MiddleFrameJudge adaptive(bake.dir, bake.manifest, options, denoise);

        Bake read = read_bake(bake.dir);
        std::vector<int> all(kFrames);
        for (int t = 0; t < kFrames; ++t) all[t] = t;
        denoise_bake_frames(read, all, denoise, {});
        const CompositeJudge importer(read, read.indirect, std::vector<bool>(kFrames, true),
                                      options, &read.noise);
        EXPECT_EQ(adaptive.exposure(), importer.exposure());
        const PdiffResult expected =
            importer_judge_with_the_ends_noise(read, 0, kMiddle, kFrames - 1, options);
        const PdiffResult got = adaptive.judge(0, kMiddle, kFrames - 1);
        EXPECT_EQ(got.pixels_failed, expected.pixels_failed);
        // A 30 % dimmer middle frame stays a change a viewer sees at once
        // (more than 100 of 1728 pixels, as NoiseJudgeTest's dimmed frames).
        if (middle_scale < 1) {
            EXPECT_GT(got.pixels_failed, 100);
        }
    }
}

// What `sunlapse import --denoise auto` fails for the middle frame of [0, 8]
// interpolated from its ends: its frames denoised by denoise_bake_frames()
// (guided by the bake's features when it has them), its judge, with the
// three frames' noise as the middle frame's.
long importer_failing_pixels(const WrittenBake& bake, const DenoiseOptions& denoise) {
    Bake read = read_bake(bake.dir);
    std::vector<int> all(kFrames);
    for (int t = 0; t < kFrames; ++t) all[t] = t;
    denoise_bake_frames(read, all, denoise, {});
    return importer_judge_with_the_ends_noise(read, 0, kMiddle, kFrames - 1,
                                              options_for(bake.manifest))
        .pixels_failed;
}

// The smooth noisy day seen as a wall meeting the floor at x = 24, as the
// bake's screen features say (normals 90 degrees apart, two albedos, as
// blender_render.py --features writes them; docs/manifest.md "features"):
// the wall's light is `wall_gain` x the floor's, and only the floor's
// changes at the middle frame (x `floor_middle_scale`), as a sun patch moving
// on the floor beside a window reveal.
WrittenBake write_day_with_a_feature_edge(float wall_gain, float floor_middle_scale,
                                          bool with_features, const fs::path& dir) {
    test::SyntheticDay day = smooth_noisy_day(/*write_noise=*/true);
    const auto flat = day.indirect;
    day.indirect = [=](int f) {
        Image image = flat(f);
        for (int y = 0; y < image.height; ++y)
            for (int x = 0; x < image.width; ++x)
                for (int c = 0; c < 3; ++c)
                    image.at(x, y, c) *= x < 24 ? wall_gain : f == kMiddle ? floor_middle_scale : 1;
        return image;
    };
    WrittenBake bake = write_day(day, dir);
    if (!with_features) return bake;
    test::add_wall_floor_features(bake.dir, bake.manifest);
    write_manifest(bake.dir / "manifest.json", bake.manifest);
    return bake;
}

TEST(AdaptiveJudge, DenoisedTheJudgeIsGuidedByTheBakesFeatures) {
    // Two bakes of one day whose only difference is the features: the guided
    // importer's judge and the unguided one (each with the three frames'
    // noise as the middle's) fail different pixels (measured: 84
    // against 72 and 142 against 131, so this can tell a guided judge from an
    // unguided one), and the adaptive judge fails exactly the guided
    // importer's, so the bake keeps the frames the import's judge asks for.
    const DenoiseOptions denoise;
    const fs::path scratch = test::scratch_dir();
    for (const float floor_middle_scale : {0.94f, 0.9f}) {
        SCOPED_TRACE("floor at the middle frame x " + std::to_string(floor_middle_scale));
        const WrittenBake plain =
            write_day_with_a_feature_edge(1.1f, floor_middle_scale, false, scratch / "plain");
        const WrittenBake featured =
            write_day_with_a_feature_edge(1.1f, floor_middle_scale, true, scratch / "featured");
        const long unguided = importer_failing_pixels(plain, denoise);
        const long guided = importer_failing_pixels(featured, denoise);
        EXPECT_NE(guided, unguided);
        MiddleFrameJudge judge(featured.dir, featured.manifest, options_for(featured.manifest),
                               denoise);
        EXPECT_EQ(judge.judge(0, kMiddle, kFrames - 1).pixels_failed, guided);
        MiddleFrameJudge without(plain.dir, plain.manifest, options_for(plain.manifest), denoise);
        EXPECT_EQ(without.judge(0, kMiddle, kFrames - 1).pixels_failed, unguided);
    }
}

TEST(AdaptiveJudge, ABadFeatureImageIsNamedWhenTheJudgeDenoises) {
    const WrittenBake bake =
        write_day_with_a_feature_edge(1.1f, 1.0f, true, test::scratch_dir() / "bake");
    write_exr(bake.dir / "features_albedo.exr", Image(16, 12, 3, 0.0f));
    MiddleFrameJudge judge(bake.dir, bake.manifest, options_for(bake.manifest), DenoiseOptions{});
    const std::string message = test::error_of([&] { judge.judge(0, kMiddle, kFrames - 1); });
    EXPECT_NE(message.find("features_albedo.exr: the feature image is 16x12"), std::string::npos)
        << message;
    // Not denoising, the judge has no use for the features and reads none.
    MiddleFrameJudge plain(bake.dir, bake.manifest, options_for(bake.manifest));
    EXPECT_NO_THROW(plain.judge(0, kMiddle, kFrames - 1));
}

TEST(AdaptiveJudge, JudgesAsTheImporterDoes) {
    const WrittenBake bake = write_day(smooth_noisy_day(/*write_noise=*/true, 0.9f));
    const JudgeOptions options = options_for(bake.manifest);
    MiddleFrameJudge adaptive(bake.dir, bake.manifest, options);

    const Bake read = read_bake(bake.dir);
    const std::vector<bool> usable(kFrames, true);
    const CompositeJudge importer(read, read.indirect, usable, options, &read.noise);
    // Every frame is on disk, so the adaptive judge's exposure is over the
    // same frames as the importer's.
    EXPECT_EQ(adaptive.exposure(), importer.exposure());
    // {1, 8}: an odd span, judged at alpha 3/7.
    for (const auto& [a, b] : std::vector<std::pair<int, int>>{{0, 8}, {0, 4}, {2, 6}, {1, 8}}) {
        SCOPED_TRACE("interval " + std::to_string(a) + "-" + std::to_string(b));
        const int mid = a + (b - a) / 2;
        const PdiffResult expected = importer_judge_with_the_ends_noise(read, a, mid, b, options);
        const PdiffResult got = adaptive.judge(a, mid, b);
        EXPECT_EQ(got.pixels_failed, expected.pixels_failed);
        EXPECT_EQ(adaptive.passes(got), importer.passes(expected));
    }
}

TEST(AdaptiveJudge, TheExposureFollowsTheBrightestFrameRenderedSoFar) {
    // The last frame is the brightest; a bake that has rendered only the
    // first two frames knows nothing of it.
    test::SyntheticDay day = smooth_noisy_day(/*write_noise=*/true);
    day.direct = [&](int f) { return test::sunlit_direct(day.width, day.height, 1.0f + 0.5f * f); };
    WrittenBake bake = write_day(day);
    Manifest growing = bake.manifest;
    for (std::size_t t = 2; t < growing.frames.size(); ++t)
        growing.frames[t].direct = growing.frames[t].gi = growing.frames[t].noise = "";
    MiddleFrameJudge judge(bake.dir, growing, options_for(bake.manifest));
    const float early = judge.exposure();
    growing.frames = bake.manifest.frames;  // the rest rendered
    EXPECT_EQ(judge.exposure(), early) << "changes only when told to";
    judge.update_exposure();
    EXPECT_LT(judge.exposure(), early);

    const Bake read = read_bake(bake.dir);
    const CompositeJudge importer(read, read.indirect, std::vector<bool>(kFrames, true),
                                  options_for(bake.manifest), &read.noise);
    EXPECT_EQ(judge.exposure(), importer.exposure());
}

TEST(AdaptiveJudge, AFrameWithoutImagesIsRefusedNamingIt) {
    WrittenBake bake = write_day(smooth_noisy_day(/*write_noise=*/true));
    bake.manifest.frames[kMiddle].direct = bake.manifest.frames[kMiddle].gi = "";
    MiddleFrameJudge judge(bake.dir, bake.manifest, options_for(bake.manifest));
    const std::string message = test::error_of([&] { judge.judge(0, kMiddle, kFrames - 1); });
    EXPECT_NE(message.find("frame 4"), std::string::npos) << message;
    EXPECT_NE(message.find("names no image"), std::string::npos) << message;
}

TEST(AdaptiveJudge, ANoiseImageOfAnotherSizeIsRefusedNamingIt) {
    // An end's noise image enters the middle's band, so a wrong one is named
    // whichever frame of the interval it belongs to.
    const WrittenBake bake = write_day(smooth_noisy_day(/*write_noise=*/true));
    write_exr(bake.dir / bake.manifest.frames[kFrames - 1].noise, Image(16, 12, 3, 0.0f));
    MiddleFrameJudge judge(bake.dir, bake.manifest, options_for(bake.manifest));
    const std::string message = test::error_of([&] { judge.judge(0, kMiddle, kFrames - 1); });
    EXPECT_NE(message.find("frame 8: noise/0008.exr is 16x12, the frame 48x36"), std::string::npos)
        << message;
}

MaxFailing pixels(long n) {
    MaxFailing m;
    m.is_fraction = false;
    m.value = double(n);
    return m;
}

TEST(AdaptiveBakeMargin, TheDefaultIsASixthOfTheAllowanceRoundedUp) {
    // The demo day's size: 0.02 % of 200 x 150 is 6 pixels, and the middle
    // frame gets 5 (docs/adaptive.md).
    Manifest demo;
    demo.width = 200;
    demo.height = 150;
    EXPECT_EQ(adaptive_judge_options(demo, MaxFailing{}).max_failing_pixels, 6);
    EXPECT_EQ(middle_frame_judge_options(demo, MaxFailing{}, std::nullopt).max_failing_pixels, 5);
    // 800 x 600 allows 96, a sixth of which is 16.
    EXPECT_EQ(default_middle_margin_pixels(96), 16);
    // Rounded up: any allowance keeps a pixel of room; none needs none.
    EXPECT_EQ(default_middle_margin_pixels(1), 1);
    EXPECT_EQ(default_middle_margin_pixels(7), 2);
    EXPECT_EQ(default_middle_margin_pixels(0), 0);
    // An explicit margin replaces the default; 0 is the judge without one.
    EXPECT_EQ(middle_frame_allowance_pixels(6, 0), 6);
    EXPECT_EQ(middle_frame_allowance_pixels(6, 6), 0);
    const std::string message =
        test::error_of([&] { middle_frame_judge_options(demo, MaxFailing{}, 7); });
    EXPECT_NE(message.find("--middle-margin: 7 pixels is more than the 6 pixels --max-failing "
                           "allows at 200 x 150"),
              std::string::npos)
        << message;
}

// The bisection `bake --adaptive` runs (keyframes.h adaptive_bake()) with
// every frame already on disk, judged by the middle frame's judge as
// run_adaptive_bake() sets it up: the frames it would render.
// With `quiet_halves`, a failed interval's halves are judged by
// judge_half() as run_adaptive_bake() judges them by default.
std::vector<int> bisected(const WrittenBake& bake, const MaxFailing& allowance, long margin,
                          std::vector<JudgedInterval>* judged, bool quiet_halves = false) {
    MiddleFrameJudge judge(bake.dir, bake.manifest,
                           middle_frame_judge_options(bake.manifest, allowance, margin));
    AdaptiveBakeSummary summary;
    const std::vector<int> frames = judged_bisection(
        std::vector<bool>(bake.manifest.frames.size(), true), [](const std::vector<int>&) {},
        [&]() -> MiddleFrameJudge& { return judge; }, quiet_halves, summary);
    *judged = summary.intervals;
    return frames;
}

TEST(AdaptiveBakeMargin, AMiddleFrameFailingByExactlyTheMarginIsSplit) {
    // A middle frame 10 % dimmer than the light around it fails a few
    // pixels beyond its noise band: however many, N, an import allowing N
    // would accept the interval, and a bake with a 1-pixel margin must not.
    const WrittenBake bake = write_day(smooth_noisy_day(/*write_noise=*/true, 0.9f));
    MiddleFrameJudge measure(bake.dir, bake.manifest, options_for(bake.manifest));
    const long n = measure.judge(0, kMiddle, kFrames - 1).pixels_failed;
    ASSERT_GT(n, 0) << "the day must make the middle frame fail some pixels";

    std::vector<JudgedInterval> without_margin, with_margin, with_room;
    // The import's allowance, no margin: the ends and the middle, accepted.
    EXPECT_EQ(bisected(bake, pixels(n), 0, &without_margin), (std::vector<int>{0, kMiddle, 8}));
    ASSERT_EQ(without_margin.size(), 1u);
    EXPECT_TRUE(without_margin[0].passed);
    // One pixel of margin: the middle frame now fails by exactly the margin
    // (n against n - 1) and the interval is split, so the quarter frames are
    // rendered and judged too.
    const std::vector<int> split = bisected(bake, pixels(n), 1, &with_margin);
    ASSERT_FALSE(with_margin.empty());
    EXPECT_EQ(with_margin[0].pixels_failed, n);
    EXPECT_FALSE(with_margin[0].passed);
    EXPECT_NE(std::find(split.begin(), split.end(), 2), split.end());
    EXPECT_NE(std::find(split.begin(), split.end(), 6), split.end());
    // An import allowing one more pixel gives the margin's room back.
    EXPECT_EQ(bisected(bake, pixels(n + 1), 1, &with_room), (std::vector<int>{0, kMiddle, 8}));
}

// A light patch that switches on between two frames and stays (a sun patch
// reaching a wall): from frame `on_from` on, `patch` more indirect light in a
// 12 x 10 rectangle beside the sunlit one (test::sunlit_direct(), whose light
// would hide it), over smooth light that changes by `slope` a frame (0:
// steady, so the frames agree wherever the patch is not; outside the
// rectangle only, unless `slope_in_patch`). No noise, so that only the light
// tells frames from their interpolation.
test::SyntheticDay step_day(int frames, int on_from, float patch, float slope = 0.0f,
                            bool slope_in_patch = true) {
    test::SyntheticDay day = linear_day(frames, slope);
    const auto background = day.indirect;
    const Image steady = background(0);
    day.indirect = [=](int f) {
        Image image = background(f);
        for (int y = 10; y < 20; ++y)
            for (int x = 32; x < 44; ++x)
                for (int c = 0; c < 3; ++c) {
                    if (!slope_in_patch) image.at(x, y, c) = steady.at(x, y, c);
                    if (f >= on_from) image.at(x, y, c) += patch;
                }
        return image;
    };
    return day;
}

// Frame t interpolated from a and b, judged by the importer's judge against
// the frame itself: whether a bake that skipped t would show it.
long importer_failing_between(const WrittenBake& bake, int a, int t, int b) {
    const Bake read = read_bake(bake.dir);
    const CompositeJudge importer(read, read.indirect,
                                  std::vector<bool>(read.manifest.frames.size(), true),
                                  options_for(read.manifest));
    return importer
        .judge(t, interpolated_indirect(read.indirect[a], read.indirect[b],
                                        alpha_of(read.manifest, a, t, b)))
        .pixels_failed;
}

TEST(AdaptiveQuietHalves, TheStepModelsRatioScalesTheShortHalfOnly) {
    EXPECT_DOUBLE_EQ(step_model_ratio(0.5, Half::First), 1.0);
    EXPECT_DOUBLE_EQ(step_model_ratio(0.5, Half::Second), 1.0);
    // A 3-step interval's middle at 1/3: a step in the second half shows a
    // third of itself at the middle and half at the half's own middle.
    EXPECT_DOUBLE_EQ(step_model_ratio(1.0 / 3.0, Half::Second), 1.5);
    EXPECT_DOUBLE_EQ(step_model_ratio(1.0 / 3.0, Half::First), 1.0);  // 0.75, never below 1
    EXPECT_DOUBLE_EQ(step_model_ratio(4.0 / 9.0, Half::Second), 1.125);
}

TEST(AdaptiveQuietHalves, AHalfWhoseEndsAgreeWhereTheMiddleFailedIsAcceptedAndTheOtherIsNot) {
    // The patch switches on at frame 7 of 0-8: the middle frame 4 is dark
    // there where the interpolation of 0 and 8 is half lit.
    const WrittenBake bake = write_day(step_day(kFrames, 7, 0.3f));
    MiddleFrameJudge judge(bake.dir, bake.manifest,
                           middle_frame_judge_options(bake.manifest, MaxFailing{}, std::nullopt));
    ASSERT_FALSE(judge.passes(judge.judge(0, kMiddle, kFrames - 1)))
        << "the patch must make the middle frame fail";
    // [0, 4]: dark at both ends where the middle failed, linear elsewhere.
    const PdiffResult first = judge.judge_half(0, kMiddle, kFrames - 1, Half::First);
    EXPECT_EQ(first.pixels_failed, 0);
    EXPECT_TRUE(judge.passes(first));
    // [4, 8]: dark at 4, lit at 8, where the middle failed: neither witness.
    const PdiffResult second = judge.judge_half(0, kMiddle, kFrames - 1, Half::Second);
    EXPECT_FALSE(judge.passes(second));
    // Only inside the patch (12 x 10 pixels, and what the metric's pyramid
    // spreads of its edges: a few pixels around).
    EXPECT_LE(second.pixels_failed, 16 * 14);
    ASSERT_EQ(second.failure_map.size(), std::size_t(48 * 36));
    EXPECT_EQ(second.failure_map[std::size_t(32 * 48 + 2)], 0);  // far from the patch
    // And that is the truth: the first half's frames are invisible when
    // interpolated from its ends, the second half's middle is not.
    for (int t = 1; t < kMiddle; ++t) EXPECT_EQ(importer_failing_between(bake, 0, t, kMiddle), 0);
    EXPECT_GT(importer_failing_between(bake, kMiddle, 6, kFrames - 1), 6);
}

TEST(AdaptiveQuietHalves, UnderLightThatChangesVisiblyAcrossTheHalfItIsSplit) {
    // The same patch, and light that brightens by 0.015 a frame (about 7 %
    // of itself) everywhere: 0 and 4 no longer agree in the patch, so only the
    // middle's residual could vouch there, and it failed. The half is
    // split, as the bisection splits it: the rule never accepts on the
    // ends' word where the ends differ.
    const WrittenBake bake = write_day(step_day(kFrames, 7, 0.3f, /*slope=*/0.015f));
    MiddleFrameJudge judge(bake.dir, bake.manifest,
                           middle_frame_judge_options(bake.manifest, MaxFailing{}, std::nullopt));
    ASSERT_FALSE(judge.passes(judge.judge(0, kMiddle, kFrames - 1)));
    EXPECT_FALSE(judge.passes(judge.judge_half(0, kMiddle, kFrames - 1, Half::First)));
}

TEST(AdaptiveQuietHalves, WhereTheLightChangesLinearlyTheMiddleVouchesForTheHalf) {
    // The light brightens everywhere but in the patch's rectangle, which is
    // steady until the patch: 0 and 4 differ over most of the image, where
    // the middle frame passed (the change is linear), and agree where it
    // failed. Each witness covers what the other cannot.
    const WrittenBake bake =
        write_day(step_day(kFrames, 7, 0.3f, /*slope=*/0.015f, /*slope_in_patch=*/false));
    MiddleFrameJudge judge(bake.dir, bake.manifest,
                           middle_frame_judge_options(bake.manifest, MaxFailing{}, std::nullopt));
    ASSERT_FALSE(judge.passes(judge.judge(0, kMiddle, kFrames - 1)));
    EXPECT_TRUE(judge.passes(judge.judge_half(0, kMiddle, kFrames - 1, Half::First)));
    EXPECT_FALSE(judge.passes(judge.judge_half(0, kMiddle, kFrames - 1, Half::Second)));
    for (int t = 1; t < kMiddle; ++t) EXPECT_EQ(importer_failing_between(bake, 0, t, kMiddle), 0);
}

TEST(AdaptiveQuietHalves, EndsThatOneEndsLightHidesAreStillSeenAtTheOther) {
    // The patch switching on at frame 7, and at frame 8 direct sunlight
    // over the patch's rectangle so bright that the display clips it: there
    // 8's indirect light and 4's look the same, at 4 they do not. The
    // frames of [4, 8] are lit like either end, so both ends are looked at.
    test::SyntheticDay day = step_day(kFrames, 7, 0.3f);
    day.direct = [&](int f) {
        Image direct = test::sunlit_direct(day.width, day.height, 1.0f);
        if (f == kFrames - 1)
            for (int y = 10; y < 20; ++y)
                for (int x = 32; x < 44; ++x)
                    for (int c = 0; c < 3; ++c) direct.at(x, y, c) = 4.0f;
        return direct;
    };
    const WrittenBake bake = write_day(day);
    MiddleFrameJudge judge(bake.dir, bake.manifest,
                           middle_frame_judge_options(bake.manifest, MaxFailing{}, std::nullopt));
    ASSERT_FALSE(judge.passes(judge.judge(0, kMiddle, kFrames - 1)));
    EXPECT_FALSE(judge.passes(judge.judge_half(0, kMiddle, kFrames - 1, Half::Second)));
    EXPECT_GT(importer_failing_between(bake, kMiddle, 6, kFrames - 1), 6);

    // The same day backwards (the patch leaving at 2, the glare at 0): the
    // half [0, 4], whose first end hides the patch.
    test::SyntheticDay backwards = day;
    backwards.indirect = [&](int f) { return day.indirect(kFrames - 1 - f); };
    backwards.direct = [&](int f) { return day.direct(kFrames - 1 - f); };
    const WrittenBake reversed = write_day(backwards, test::scratch_dir() / "backwards");
    MiddleFrameJudge judge_back(
        reversed.dir, reversed.manifest,
        middle_frame_judge_options(reversed.manifest, MaxFailing{}, std::nullopt));
    ASSERT_FALSE(judge_back.passes(judge_back.judge(0, kMiddle, kFrames - 1)));
    EXPECT_FALSE(judge_back.passes(judge_back.judge_half(0, kMiddle, kFrames - 1, Half::First)));
    EXPECT_GT(importer_failing_between(reversed, 0, 2, kMiddle), 6);
}

TEST(AdaptiveQuietHalves, AnOffCentreMiddlesResidualIsScaledBeforeItVouchesForAHalf) {
    // Frames 0-3, the patch on at 3: the middle frame 1 sees a third of the
    // step against its interpolation, frame 2 (the half [1, 3]'s middle) half
    // of it. The brightest patch whose third the middle still passes:
    float level = 0;
    for (float p = 0.01f; p < 2.0f; p *= 1.25f) {
        const WrittenBake probe = write_day(step_day(4, 3, p));
        MiddleFrameJudge judge(probe.dir, probe.manifest,
                               middle_frame_judge_options(probe.manifest, MaxFailing{}, 0));
        if (!judge.passes(judge.judge(0, 1, 3))) break;
        level = p;
    }
    ASSERT_GT(level, 0.0f) << "even the faintest patch failed the middle frame";
    const WrittenBake bake = write_day(step_day(4, 3, level));
    ASSERT_GT(importer_failing_between(bake, 1, 2, 3), 6)
        << "at " << level << " the half's middle must show the step where the middle did not";
    MiddleFrameJudge judge(bake.dir, bake.manifest,
                           middle_frame_judge_options(bake.manifest, MaxFailing{}, 0));
    ASSERT_TRUE(judge.passes(judge.judge(0, 1, 3)));
    // Unscaled, the middle's pass would vouch for [1, 3], whose ends differ
    // in the patch; scaled by 1.5 it does not.
    EXPECT_FALSE(judge.passes(judge.judge_half(0, 1, 3, Half::Second)));
}

TEST(AdaptiveQuietHalves, OnAStepDayTheQuietHalvesRenderFewerFramesAndSkipNothingVisible) {
    // 0-16, the patch on at 11. The bisection alone renders 0, 4, 8, 9, 10,
    // 11, 12, 14, 16; with quiet halves [0, 8], [8, 10] and [12, 16] have
    // ends that agree in the patch and are accepted without their middles.
    const WrittenBake bake = write_day(step_day(17, 11, 0.3f));
    std::vector<JudgedInterval> plain, quiet;
    EXPECT_EQ(bisected(bake, MaxFailing{}, 0, &plain),
              (std::vector<int>{0, 4, 8, 9, 10, 11, 12, 14, 16}));
    const std::vector<int> frames = bisected(bake, MaxFailing{}, 0, &quiet, /*quiet_halves=*/true);
    EXPECT_EQ(frames, (std::vector<int>{0, 8, 10, 11, 12, 16}));
    // Every frame skipped, interpolated from its rendered neighbours, is
    // invisible by the importer's judge (its 0.02 % of 48 x 36 is no pixel).
    for (std::size_t i = 0; i + 1 < frames.size(); ++i)
        for (int t = frames[i] + 1; t < frames[i + 1]; ++t) {
            SCOPED_TRACE("frame " + std::to_string(t));
            EXPECT_EQ(importer_failing_between(bake, frames[i], t, frames[i + 1]), 0);
        }
}

TEST(AdaptiveBakeCli, ABadMiddleMarginIsRefusedNamingTheOption) {
    const fs::path dir = test::scratch_dir();
    const fs::path bake = dir / "bake";
    for (const std::string bad : {"lots", "-1", "2.5"}) {
        SCOPED_TRACE("--middle-margin " + bad);
        const test::RunResult r =
            test::run_cli("bake " + test::quoted(dir / "day.json") + " -o " + test::quoted(bake) +
                          " --adaptive --middle-margin " + bad);
        EXPECT_NE(r.exit_code, 0);
        EXPECT_NE(r.output.find("--middle-margin: '" + bad + "' is not a whole number of pixels"),
                  std::string::npos)
            << r.output;
        EXPECT_FALSE(fs::exists(bake));
    }
    // More than the allowance: at 64 x 48 the import's 0.02 % is no pixel at
    // all, so no margin is possible; refused from the spec, before the bake
    // folder exists.
    const fs::path spec = test::write_tiny_spec(dir, test::TinySpec{});
    const test::RunResult r = test::run_cli("bake " + test::quoted(spec) + " -o " +
                                            test::quoted(bake) + " --adaptive --middle-margin 1");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.output.find("--middle-margin: 1 pixels is more than the 0 pixels --max-failing "
                            "allows at 64 x 48"),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(bake));
    // The margin, like the allowance, is --adaptive's only.
    const test::RunResult alone = test::run_cli("bake " + test::quoted(spec) + " -o " +
                                                test::quoted(bake) + " --middle-margin 1");
    EXPECT_NE(alone.exit_code, 0);
    EXPECT_NE(alone.output.find("--adaptive"), std::string::npos) << alone.output;
}

// Both were accepted and ignored: with --emit-jobs an adaptive bake rendered
// the day locally where a job list was asked for.
TEST(AdaptiveBakeCli, EmitJobsAndFramesAreRefusedBeforeAnythingIsRendered) {
    const fs::path dir = test::scratch_dir();
    const fs::path spec = test::write_tiny_spec(dir, test::TinySpec{});
    const fs::path bake = dir / "bake", jobs = dir / "jobs.txt";
    const std::string base =
        "bake " + test::quoted(spec) + " -o " + test::quoted(bake) + " --adaptive ";
    const test::RunResult emit = test::run_cli(base + "--emit-jobs " + test::quoted(jobs));
    EXPECT_EQ(emit.exit_code, 2) << emit.output;
    EXPECT_EQ(emit.output,
              "sunlapse: error: --emit-jobs: not with --adaptive, which decides each level's "
              "frames from the frames rendered before; emit the jobs of a plain bake\n");
    const test::RunResult frames = test::run_cli(base + "--frames 1:1");
    EXPECT_EQ(frames.exit_code, 2) << frames.output;
    EXPECT_EQ(frames.output,
              "sunlapse: error: --frames: not with --adaptive, which chooses its frames itself\n");
    EXPECT_FALSE(fs::exists(bake));
    EXPECT_FALSE(fs::exists(jobs));
}

TEST(AdaptiveBakeCli, ABadMaxFailingIsRefusedBeforeAnythingIsRendered) {
    const fs::path dir = test::scratch_dir();
    const test::RunResult r =
        test::run_cli("bake " + test::quoted(dir / "day.json") + " -o " +
                      test::quoted(dir / "bake") + " --adaptive --max-failing lots");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.output.find("--max-failing: 'lots'"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "bake"));
    // The judge's allowance is --adaptive's only.
    const test::RunResult alone = test::run_cli("bake " + test::quoted(dir / "day.json") + " -o " +
                                                test::quoted(dir / "bake") + " --max-failing 10");
    EXPECT_NE(alone.exit_code, 0);
    EXPECT_NE(alone.output.find("--adaptive"), std::string::npos) << alone.output;
}

}  // namespace
}  // namespace sunlapse
