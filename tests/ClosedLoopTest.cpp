// The closed loop: it really grows K when a frame fails, and it does not
// chase Monte Carlo noise (a noisy but low-rank day still compresses).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <random>

#include "loop_judge.h"
#include "sunlapse/bake_reader.h"
#include "sunlapse/basis_quantization.h"
#include "sunlapse/composite_judge.h"
#include "sunlapse/error.h"
#include "sunlapse/import.h"
#include "sunlapse/import_report.h"
#include "sunlapse/pack_coding.h"
#include "sunlapse/pack_layout.h"
#include "sunlapse/pack_writer.h"
#include "sunlapse/reconstruct.h"
#include "synthetic_bake.h"
#include "test_support.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;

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
    ASSERT_EQ(closed.report.frames.size(), 12u);  // rank3_day's, each judged below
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
    // The reference is the clean day: the noise it removed is about sigma
    // (measured 0.046-0.050 over the 40 frames, 2026-12-14). 0.01 is 20 %:
    // three times the largest departure, and far from none removed (0) or
    // the noise doubled (0.1).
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
        // 5184 values per frame: the rms of sigma-noise is sigma within ~1 %
        // (1 / sqrt(2 x 5184), one standard deviation). 10 % is ten of them,
        // so no seed fails, and far from a noise image read as variance or
        // scaled by the two half-sample renders' sqrt(2).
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

// The quantised basis (docs/pack.md "Quantised basis"): judged as stored, the
// coarsest step with which every frame passes, on the noisy day as a Blender
// bake makes it.
// That day's import with the diffused basis (the defaults otherwise: the
// default storage is half), shared by the two tests below.
const ImportResult& quantized_noisy_day() {
    static const ImportResult result = [] {
        ImportOptions options;
        options.basis_storage = BasisStorage::Diffused;
        return run(noisy_day_with_noise_images(), options, "quantized");
    }();
    return result;
}

TEST(ClosedLoop, TheQuantizedPackStillPassesEveryFrameAndIsSmaller) {
    const ImportResult& q = quantized_noisy_day();
    ImportOptions half_options;
    half_options.basis_storage = BasisStorage::Half;
    const ImportResult h = run(noisy_day_with_noise_images(), half_options, "half");
    EXPECT_TRUE(q.report.all_pass);
    // The quantisation comes after the loop: the same keyframes, the same K.
    EXPECT_EQ(q.pack.keyframe_minutes, h.pack.keyframe_minutes);
    EXPECT_EQ(q.pack.components(), h.pack.components());
    EXPECT_EQ(q.report.quantized_components, q.pack.components());
    EXPECT_GT(q.report.basis_change_exposed, 0.0);
    EXPECT_EQ(h.report.quantized_components, 0);
    EXPECT_TRUE(h.report.quantization_trials.empty());
    // verify() judged every frame from the quantised pack as stored.
    ASSERT_EQ(q.report.frames.size(), 40u);  // noisy_day's
    for (const FrameReport& f : q.report.frames)
        EXPECT_LE(f.failing_pixels, q.report.max_failing_pixels) << "frame " << f.index;
    // The file is what the loop judged, and smaller.
    const auto dir = test::scratch_dir();
    write_pack(dir / "q.pack.exr", q.pack);
    write_pack(dir / "h.pack.exr", h.pack);
    const Pack read = read_pack(dir / "q.pack.exr");
    const Pack stored = as_stored(q.pack);
    for (int k = 0; k < q.pack.components(); ++k)
        EXPECT_EQ(read.basis[std::size_t(k)].pixels, stored.basis[std::size_t(k)].pixels) << k;
    // Stored as its integers (format version 2, sunlapse/pack_coding.h), the
    // half pack as it is.
    const ExrAttributes coded = read_exr_parts(dir / "q.pack.exr").attributes;
    const ExrAttributes plain = read_exr_parts(dir / "h.pack.exr").attributes;
    for (int k = 0; k < q.pack.components(); ++k) {
        EXPECT_EQ(coded.count(integer_coding_attribute(basis_part_name(k))), 1u) << k;
        EXPECT_EQ(plain.count(integer_coding_attribute(basis_part_name(k))), 0u) << k;
    }
    EXPECT_LT(fs::file_size(dir / "q.pack.exr"), fs::file_size(dir / "h.pack.exr"));
    std::printf("quantised: change %.4g exposed, %ju bytes against %ju as half\n",
                q.report.basis_change_exposed, std::uintmax_t(fs::file_size(dir / "q.pack.exr")),
                std::uintmax_t(fs::file_size(dir / "h.pack.exr")));
}

TEST(ClosedLoop, AQuantizationThatWouldFailAFrameIsTightened) {
    // The ladder's coarsest steps are far beyond what this day's frames
    // forgive: the search must see a frame fail there and settle finer, on a
    // step that passes. (A judge blind to the quantisation would take the
    // coarsest and this test would fail.)
    const ImportResult& r = quantized_noisy_day();
    const auto& trials = r.report.quantization_trials;
    ASSERT_FALSE(trials.empty());
    double coarsest_failing = 0;
    for (const QuantizationTrial& t : trials)
        if (!t.passed) {
            EXPECT_GE(t.first_failing_frame, 0);
            EXPECT_GT(t.failing_pixels, r.report.max_failing_pixels);
            coarsest_failing = std::max(coarsest_failing, t.change_exposed);
        }
    EXPECT_GT(coarsest_failing, 0.0) << "no step failed: the search never had to tighten";
    EXPECT_LT(r.report.basis_change_exposed, coarsest_failing);
    EXPECT_TRUE(std::any_of(trials.begin(), trials.end(), [&](const QuantizationTrial& t) {
        return t.passed && t.change_exposed == r.report.basis_change_exposed;
    }));
    EXPECT_TRUE(r.report.all_pass);
}

// The storage judge (docs/pack.md "Quantised basis"): the quantised pack is
// judged against the float pack's own reconstruction, with no noise band.
// On this day the band forgives a rounding the float pack shows: the test
// re-judges the coarsest refused step as the old rule did (each frame against
// its reference within its noise band) and finds it passing every frame,
// while against the float pack a frame fails; and the step kept is invisible
// from the float pack at every frame. With the old rule (the band) the
// import took that coarser step and the last loop below failed.
TEST(ClosedLoop, AQuantizationHiddenInTheNoiseBandButVisibleAgainstTheFloatPackIsRefused) {
    // Not denoised, so that the judge below can read the frames as baked.
    ImportOptions options_q;
    options_q.denoise = DenoiseMode::Off;
    options_q.basis_storage = BasisStorage::Diffused;
    const auto dir = test::scratch_dir() / "day";
    test::write_synthetic_bake(dir, noisy_day_with_noise_images());
    const ImportResult q = import_bake(dir, options_q);
    ASSERT_FALSE(q.report.denoised);
    ASSERT_GT(q.report.quantized_components, 0);
    ImportOptions half_options = options_q;
    half_options.basis_storage = BasisStorage::Half;
    const ImportResult h = import_bake(dir, half_options);
    ASSERT_EQ(q.pack.keyframe_minutes, h.pack.keyframe_minutes);
    const Pack float_pack = as_stored(h.pack);

    // The loop's judge, rebuilt as import.cpp builds it.
    const test::LoopJudge loop(dir, q.report.max_failing_pixels);
    const Bake& bake = loop.bake;
    const std::vector<bool>& usable = loop.usable;
    const CompositeJudge& judge = loop.judge;
    ASSERT_EQ(judge.exposure(), q.report.exposure);

    // The step the old rule took: the coarsest of the ladder (tried coarsest
    // first) that passes every frame within its band.
    auto worst_failing = [&](const Pack& stored, bool against_float_pack) {
        long worst = 0;
        for (int t = 0; t < int(usable.size()); ++t) {
            if (!usable[t]) continue;
            const double minute = bake.manifest.frames[t].minute;
            const Image candidate = indirect_at(stored, minute);
            const PdiffResult r =
                against_float_pack
                    ? judge.judge_against(t, indirect_at(float_pack, minute), candidate)
                    : judge.judge(t, candidate);
            worst = std::max(worst, r.pixels_failed);
        }
        return worst;
    };
    double old_rule = 0;
    long against_float = 0;
    const nlohmann::json trials = report_json(q.report)["basis_storage"]["trials"];
    ASSERT_EQ(trials.size(), q.report.quantization_trials.size());
    for (std::size_t i = 0; i < trials.size(); ++i)  // report.json says which judge refused
        EXPECT_EQ(trials[i]["failed_against_frames"].get<bool>(),
                  q.report.quantization_trials[i].failed_against_frames);
    for (const QuantizationTrial& t : q.report.quantization_trials) {
        if (t.passed) break;
        ASSERT_FALSE(t.failed_against_frames)
            << "the float pack judge passed a step the band failed";
        const Pack coarser =
            as_stored(quantized_basis(h.pack, t.change_exposed / double(judge.exposure()),
                                      BasisRounding::Diffused)
                          .pack);
        if (worst_failing(coarser, false) > q.report.max_failing_pixels) continue;
        old_rule = t.change_exposed;
        against_float = worst_failing(coarser, true);
        break;
    }
    // The band forgives a coarser step (the old rule would have stored it)...
    ASSERT_GT(old_rule, q.report.basis_change_exposed) << "no refused step passes within the band";
    // ...the float pack shows it.
    EXPECT_GT(against_float, q.report.max_failing_pixels) << "change " << old_rule;

    const Pack kept = as_stored(q.pack);
    for (int t = 0; t < int(usable.size()); ++t) {
        if (!usable[t]) continue;
        const double minute = bake.manifest.frames[t].minute;
        EXPECT_LE(judge.judge_against(t, indirect_at(float_pack, minute), indirect_at(kept, minute))
                      .pixels_failed,
                  q.report.max_failing_pixels)
            << "frame " << t << ": the stored pack is visible against the float pack";
    }
    std::printf(
        "storage judge: kept change %.4g; the old rule's %.4g fails %ld pixels against "
        "the float pack\n",
        q.report.basis_change_exposed, old_rule, against_float);
}

// A frame whose light is its own: the noisy rank-2 day with, at frame 20
// only, a dim patch of light that no other frame has (the sun patch leaving
// a wall, docs/import.md "Boosting failing keyframes"). Its energy is below
// the noise's share of every tail component (40 keyframes), so the plain PCA
// finds it only with many components; doubling the keyframe's weight brings
// it up.
test::SyntheticDay day_with_a_frame_of_its_own() {
    test::SyntheticDay day = noisy_day_with_noise_images();
    const auto shared = day.indirect;
    day.indirect = [shared, w = day.width, h = day.height](int f) {
        Image image = shared(f);
        if (f != 20) return image;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const float dx = float(x - 34), dy = float(y - 12);
                const float patch = 0.12f * std::exp(-(dx * dx + dy * dy) / 8.0f);
                for (int c = 0; c < 3; ++c) image.at(x, y, c) += patch;
            }
        return image;
    };
    return day;
}

TEST(ClosedLoop, AFailingKeyframeWeighsMoreBeforeKGrows) {
    ImportOptions options;
    options.denoise = DenoiseMode::Off;  // the noise as baked: the tail it hides in
    options.keyframes = KeyframeMode::All;  // 40 keyframes: a long tail of noise
    options.failing_keyframe_doublings = 0;
    const ImportResult plain = run(day_with_a_frame_of_its_own(), options, "own_plain");
    options.failing_keyframe_doublings = 2;
    options.boost_after_components = 0;  // at its first failure as a keyframe
    const ImportResult boosted = run(day_with_a_frame_of_its_own(), options, "own_boosted");
    ASSERT_TRUE(plain.report.all_pass);
    ASSERT_TRUE(boosted.report.all_pass);
    std::printf("a frame of its own: K %d plain, K %d with its weight doubled %d times\n",
                plain.pack.components(), boosted.pack.components(),
                boosted.report.frames[20].weight_doublings);
    // Measured: K 15 plain, K 3 with two doublings (K 2-3 for patches of
    // 0.10-0.15). Its weight, not K, is what the boosted loop raised: rank 2,
    // the patch, and one for the noise the keyframes carry (as above).
    EXPECT_EQ(plain.report.frames[20].weight_doublings, 0);
    EXPECT_GT(boosted.report.frames[20].weight_doublings, 0);
    EXPECT_LE(boosted.pack.components(), 4);
    EXPECT_GE(plain.pack.components(), 2 * boosted.pack.components());
    ASSERT_EQ(boosted.report.frames.size(), 40u);  // noisy_day's
    for (const FrameReport& f : boosted.report.frames)
        EXPECT_LE(f.failing_pixels, boosted.report.max_failing_pixels) << "frame " << f.index;

    // Patience longer than the loop needs: K grows as without the boost.
    options.boost_after_components = 100;
    const ImportResult patient = run(day_with_a_frame_of_its_own(), options, "own_patient");
    EXPECT_EQ(patient.pack.components(), plain.pack.components());
    EXPECT_EQ(patient.report.frames[20].weight_doublings, 0);
}

TEST(ClosedLoop, ABoostOutsideItsRangeIsRefusedNamingTheOption) {
    ImportOptions options;
    options.failing_keyframe_doublings = 17;
    try {
        run(rank3_day(), options, "boost_range");
        FAIL() << "17 doublings were accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("--boost-failing"), std::string::npos) << e.what();
    }
}

// The noisy day with a sky as a renderer leaves it: 0.3 with Monte Carlo
// noise of 0.01 (at s(t) 0.5, 0.15 of light beside ~0.3 of indirect).
ImportResult run_with_noisy_sky(const ImportOptions& options, const std::string& name) {
    const auto dir = test::scratch_dir() / name;
    test::write_synthetic_bake(dir, noisy_day_with_noise_images());
    Image sky(48, 36, 3);
    std::mt19937 random(5);
    std::normal_distribution<float> noise(0.0f, 0.01f);
    for (float& v : sky.pixels) v = 0.3f + noise(random);
    write_exr(dir / "sky.exr", sky);
    return import_bake(dir, options);
}

TEST(ClosedLoop, AQuantizedSkyIsTheCoarsestStepEveryFramePassesLitWith) {
    ImportOptions options;
    options.basis_storage = BasisStorage::Quantized;
    const ImportResult basis_only = run_with_noisy_sky(options, "sky_half");
    options.quantized_sky = true;
    const ImportResult q = run_with_noisy_sky(options, "sky_quantized");
    ASSERT_TRUE(q.report.all_pass);
    EXPECT_EQ(basis_only.report.sky_step_linear, 0.0);
    // The sky comes after the basis: the same basis, its own step.
    EXPECT_EQ(q.report.basis_change_exposed, basis_only.report.basis_change_exposed);
    const double step = q.report.sky_step_linear;
    ASSERT_GT(step, 0.0);
    int exponent = 0;
    EXPECT_EQ(std::frexp(step, &exponent), 0.5) << step << " is not a power of two";
    // Whole multiples of the step, exact in half: the file holds what was judged.
    const Pack stored = as_stored(q.pack);
    for (std::size_t i = 0; i < stored.sky.pixels.size(); ++i) {
        const double n = double(stored.sky.pixels[i]) / step;
        ASSERT_EQ(n, std::round(n)) << "sky value " << i;
    }
    // The ladder's coarser steps were tried and failed a frame first.
    int refused = 0;
    for (const std::string& line : q.report.notes)
        if (line.rfind("quantized sky", 0) == 0 && line.find(" fails (") != std::string::npos)
            ++refused;
    EXPECT_GT(refused, 0);
    // verify() judged every frame lit with the sky as stored.
    ASSERT_EQ(q.report.frames.size(), 40u);  // noisy_day's
    for (const FrameReport& f : q.report.frames)
        EXPECT_LE(f.failing_pixels, q.report.max_failing_pixels) << "frame " << f.index;
    const auto dir = test::scratch_dir();
    write_pack(dir / "sky_q.pack.exr", q.pack);
    write_pack(dir / "sky_h.pack.exr", basis_only.pack);
    EXPECT_LT(fs::file_size(dir / "sky_q.pack.exr"), fs::file_size(dir / "sky_h.pack.exr"));
    std::printf("quantised sky: step %.4g (%.4g exposed), %ju bytes against %ju\n", step,
                q.report.sky_change_exposed, std::uintmax_t(fs::file_size(dir / "sky_q.pack.exr")),
                std::uintmax_t(fs::file_size(dir / "sky_h.pack.exr")));
}

TEST(ClosedLoop, AQuantizedSkyWithAHalfBasisIsRefusedNamingTheOption) {
    ImportOptions options;
    options.quantized_sky = true;  // basis_storage stays Half
    try {
        run(rank3_day(), options, "sky_half_basis");
        FAIL() << "a quantised sky over a half basis was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("--sky-storage"), std::string::npos) << e.what();
    }
}

TEST(ImportReport, TheSizeLineReadsForPacksSmallerAndLargerThanRaw) {
    ImportReport report;
    report.raw_bytes = 1000;
    report.pack_bytes = 9;
    EXPECT_EQ(summary_ratio(report), "0.9 % of raw, 99.1 % smaller");
    // A day of a few tiny frames: the header alone outweighs them.
    report.pack_bytes = 2878;
    EXPECT_EQ(summary_ratio(report), "288 % of raw, 2.88 x larger");
}

}  // namespace
}  // namespace sunlapse
