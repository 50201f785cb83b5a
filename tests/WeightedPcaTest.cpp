// Column-weighted PCA over time (temporal_basis.h): each frame counts in the
// basis by its weight, and the coefficients are still the projections of the
// unweighted frames. The plain PCA minimises the absolute squared error over
// the day, so a dim stretch with a spatial pattern of its own is rebuilt with
// a large relative error; weighted by 1 / its norm, every frame counts equally.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sunlapse/import.h"
#include "sunlapse/temporal_basis.h"
#include "support/temporal_sequence.h"
#include "synthetic_bake.h"
#include "test_support.h"

namespace sunlapse {
namespace {

using test::rank3;
using test::Sequence;

double rebuilt(const TemporalBasis& b, std::size_t r, int t) {
    double value = 0;
    for (int k = 0; k < b.components; ++k)
        value += double(b.coefficients[std::size_t(k) * b.frames + t]) * b.basis[k][r];
    return value;
}

// ||rebuilt_t - truth_t|| / ||truth_t||
double relative_error(const TemporalBasis& b, const Sequence& truth, int t) {
    double error = 0, norm = 0;
    for (std::size_t r = 0; r < truth.rows; ++r) {
        const double d = rebuilt(b, r, t) - truth.at(r, t);
        error += d * d;
        norm += double(truth.at(r, t)) * truth.at(r, t);
    }
    return std::sqrt(error / norm);
}

TEST(WeightedPca, AnyWeightsRebuildARankThreeSequenceToFloatPrecision) {
    // The coefficient formula diag(lambda)^-1 V^T W G is a projection: with all
    // three components, whatever the weights, the sequence comes back exactly.
    const Sequence s = rank3(3000, 40);
    std::vector<double> weights;
    for (int t = 0; t < s.frames; ++t) weights.push_back(0.1 + 3.0 * ((t * 7) % 11) / 11.0);
    const TemporalSpectrum spectrum =
        temporal_spectrum(s.rows, s.frames, s.source(), false, {}, weights);
    EXPECT_EQ(spectrum.weights, weights);
    const TemporalBasis three = temporal_basis(spectrum, 3, s.source());
    const TemporalBasis two = temporal_basis(spectrum, 2, s.source());
    double worst3 = 0, worst2 = 0;
    for (int t = 0; t < s.frames; ++t)
        for (std::size_t r = 0; r < s.rows; r += 7) {
            worst3 = std::max(worst3, std::abs(rebuilt(three, r, t) - s.at(r, t)));
            worst2 = std::max(worst2, std::abs(rebuilt(two, r, t) - s.at(r, t)));
        }
    // Values reach ~3; as in PcaTest, 1e-5 is float precision for this solve
    // (the weights spread 30x, so a little more roundoff than unweighted).
    EXPECT_LT(worst3, 1e-5);
    EXPECT_GT(worst2, 1e-2);  // and the test can fail: two are not enough
    // All three components hold all the (unweighted) energy, up to the float
    // Gram's roundoff beyond the rank: ~float epsilon (1.2e-7) of the total,
    // as in UnitWeightsAreThePlainPca below (5.7e-9 off on OpenBLAS's SSYRK,
    // under 1e-9 on Eigen's kernel: their sums run in different orders).
    EXPECT_NEAR(spectrum.energy_captured(3), 1.0, 1e-6);
    EXPECT_LT(spectrum.energy_captured(2), 1.0 - 1e-3);  // two do not hold it all
}

TEST(WeightedPca, UnitWeightsAreThePlainPca) {
    const Sequence s = rank3(2000, 24);
    const TemporalSpectrum plain = temporal_spectrum(s.rows, s.frames, s.source());
    const TemporalSpectrum ones = reweighted(plain, std::vector<double>(24, 1.0));
    const TemporalBasis a = temporal_basis(plain, 3, s.source());
    const TemporalBasis b = temporal_basis(ones, 3, s.source());
    // Same eigenproblem, same sign convention: the same basis and coefficients
    // up to the roundoff of the Gram solve (1e-5 relative of values ~1).
    for (std::size_t i = 0; i < a.coefficients.size(); ++i)
        EXPECT_NEAR(a.coefficients[i], b.coefficients[i], 1e-5) << i;
    for (int k = 0; k < 3; ++k)
        for (std::size_t r = 0; r < s.rows; r += 101)
            EXPECT_NEAR(a.basis[k][r], b.basis[k][r], 1e-4 * std::abs(a.basis[0][r]) + 1e-5);
    // energy_captured() divides by trace(G), captured() by the sum of the
    // eigenvalues clamped at 0: they differ by the float Gram's roundoff
    // eigenvalues beyond the rank, ~float epsilon (1.2e-7) of the total.
    for (int k = 1; k <= 3; ++k) EXPECT_NEAR(ones.energy_captured(k), plain.captured(k), 1e-6) << k;
}

// A day of 60 frames: 50 bright ones (two patterns, light ~0.6, noise 3 % of
// the light) and a dim dawn stretch of 10 frames (light ~0.003) with a
// pattern of its own. The dawn pattern's whole energy over the stretch (~0.4)
// is below the bright frames' noise components (~1.5 each), so the plain PCA
// takes noise before it.
struct DimDawn {
    Sequence truth, noisy;
    static constexpr int kDawn = 10;
};

DimDawn dim_dawn_day() {
    const std::size_t N = 4000;
    const int T = 60;
    DimDawn d;
    d.truth = {N, T, std::vector<float>(N * T)};
    d.noisy = d.truth;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.2f, 1.0f), centred(-0.5f, 0.5f);
    std::normal_distribution<float> g(0.0f, 1.0f);
    // The second and the dawn pattern vary around zero, so neither is largely
    // the first one again (two positive random images are ~90 % parallel).
    std::vector<float> bright0(N), bright1(N), dawn(N);
    for (std::size_t r = 0; r < N; ++r) {
        bright0[r] = u(rng);
        bright1[r] = centred(rng);
        dawn[r] = centred(rng);
    }
    for (int t = 0; t < T; ++t)
        for (std::size_t r = 0; r < N; ++r) {
            float v;
            if (t < DimDawn::kDawn)
                v = 0.005f * (0.3f * bright0[r] + dawn[r]) * (1.0f + 0.1f * t);
            else
                v = (1.0f + 0.01f * t) * bright0[r] + 0.5f * std::sin(0.2f * t) * bright1[r];
            d.truth.x[std::size_t(t) * N + r] = v;
            d.noisy.x[std::size_t(t) * N + r] = v + 0.03f * std::abs(v) * g(rng);
        }
    return d;
}

TEST(WeightedPca, EqualWeightsRebuildTheDimDawnWithSmallerRelativeError) {
    const DimDawn day = dim_dawn_day();
    const Sequence& x = day.noisy;
    const TemporalSpectrum plain = temporal_spectrum(x.rows, x.frames, x.source());
    const TemporalSpectrum equal = reweighted(plain, inverse_norm_weights(plain));
    const int K = 3;  // the day's rank
    const TemporalBasis a = temporal_basis(plain, K, x.source());
    const TemporalBasis b = temporal_basis(equal, K, x.source());
    double plain_dawn = 0, equal_dawn = 0, plain_day = 0, equal_day = 0;
    for (int t = 0; t < x.frames; ++t) {
        const double ea = relative_error(a, day.truth, t), eb = relative_error(b, day.truth, t);
        if (t < DimDawn::kDawn) {
            plain_dawn = std::max(plain_dawn, ea);
            equal_dawn = std::max(equal_dawn, eb);
        } else {
            plain_day = std::max(plain_day, ea);
            equal_day = std::max(equal_day, eb);
        }
    }
    std::printf(
        "worst relative error, dawn: plain %.4f, weighted %.4f; day: plain %.4f, "
        "weighted %.4f\n",
        plain_dawn, equal_dawn, plain_day, equal_day);
    // Plain: the dawn pattern is missing, so the dawn frames are off by about
    // its share of their light (~0.9). Weighted: it is the third component,
    // and what is left is the frames' 3 % noise, partly projected.
    EXPECT_GT(plain_dawn, 0.3);
    EXPECT_LT(equal_dawn, 0.1);
    // The bright frames lose little: both within the noise of 3 % (projected
    // onto 3 components of 60 the noise left is far below it).
    EXPECT_LT(equal_day, 0.03);
    EXPECT_LT(plain_day, 0.03);
    // Eckart-Young: the plain PCA holds the most unweighted energy at any K.
    for (int k = 1; k <= 5; ++k)
        EXPECT_LE(equal.energy_captured(k), plain.captured(k) + 1e-12) << k;
}

// The same shape of day as a bake, through the whole importer: 24 bright
// frames (two smooth patterns, light ~0.3) and a dim dawn of 6 frames with a
// pattern of its own (below). Render noise scales with the light, as Monte Carlo noise at a fixed
// sample count does (5 % of each frame's mean indirect light), and each
// frame has its noise image (two half renders a, b: the frame gets
// (a + b) / 2, the noise image (a - b) / 2, both of standard deviation sigma_t).
constexpr int kDawnFrames = 6;
constexpr float kRelativeNoise = 0.05f;
// The dawn's pattern (smooth_pattern 3) at 0.02 under a direct level of 0.02.
// Its noise, 5 % of its light, is some 20x smaller than the bright frames',
// so is what its noise band forgives: the plain PCA's absolute error, spread
// over the day by the bright frames' noise components, fails the dawn frames
// (by 2-4 pixels, measured) until K 11-13, where the weighted one fits
// them at K 3. Measured with the plain PCA: at 0.015 the dawn's pattern is
// close enough to the bright ones' (plain K 2, weighted 3), at 0.03 it is
// taken third (plain K 4, weighted 3), at 0.02 plain K 13, weighted 3.
constexpr float kDawnLight = 0.02f, kDawnDirect = 0.02f;
constexpr int kDawnPattern = 3;

std::filesystem::path write_dim_dawn_bake(const std::string& name) {
    test::SyntheticDay day;
    day.width = 48;
    day.height = 36;
    day.minutes = test::minutes_from(300, 20, 30);
    const int w = day.width, h = day.height;
    const Image p0 = test::smooth_pattern(w, h, 0), p1 = test::smooth_pattern(w, h, 1),
                dawn = test::smooth_pattern(w, h, kDawnPattern);
    std::vector<Image> frames, noise;
    for (int f = 0; f < int(day.minutes.size()); ++f) {
        Image clean(w, h, 3, 0.0f);
        for (std::size_t i = 0; i < clean.pixels.size(); ++i)
            clean.pixels[i] = f < kDawnFrames ? kDawnLight * (1.0f + 0.1f * f) * dawn.pixels[i]
                                              : (0.3f + 0.005f * f) * p0.pixels[i] +
                                                    0.1f * std::sin(0.3f * f) * p1.pixels[i];
        double mean = 0;
        for (float v : clean.pixels) mean += v;
        mean /= double(clean.pixels.size());
        const float half_sigma = kRelativeNoise * float(mean) * std::sqrt(2.0f);
        std::mt19937 rng(1000u + unsigned(f));
        std::normal_distribution<float> g(0.0f, 1.0f);
        Image frame = clean, n(w, h, 3, 0.0f);
        for (std::size_t i = 0; i < frame.pixels.size(); ++i) {
            const float a = half_sigma * g(rng), b = half_sigma * g(rng);
            frame.pixels[i] += 0.5f * (a + b);
            n.pixels[i] = 0.5f * (a - b);
        }
        frames.push_back(std::move(frame));
        noise.push_back(std::move(n));
    }
    day.indirect = [&](int f) { return frames[std::size_t(f)]; };
    day.direct = [=](int f) {
        return test::sunlit_direct(w, h, f < kDawnFrames ? kDawnDirect : 1.0f);
    };
    day.write_noise = true;  // with noise_sigma 0: zero noise images, replaced below
    const auto dir = test::scratch_dir() / name;
    const Manifest m = test::write_synthetic_bake(dir, day);
    for (std::size_t f = 0; f < m.frames.size(); ++f) write_exr(dir / m.frames[f].noise, noise[f]);
    return dir;
}

TEST(WeightedPca, TheClosedLoopNeedsFewerComponentsForADimDawnWeighted) {
    ImportOptions options;                  // --quality invisible
    options.keyframes = KeyframeMode::All;  // the PCA alone, no interpolation
    options.denoise = DenoiseMode::Off;     // the PCA's weighting alone
    options.components = 1;                 // the loop grows K from 1
    options.weighting = BasisWeighting::None;
    const ImportResult plain = import_bake(write_dim_dawn_bake("plain"), options);
    options.weighting = BasisWeighting::InverseNoise;
    const ImportResult weighted = import_bake(write_dim_dawn_bake("weighted"), options);
    std::printf("dim dawn: plain K %d, %d keyframes; weighted K %d, %d keyframes\n",
                plain.pack.components(), plain.pack.keyframes(), weighted.pack.components(),
                weighted.pack.keyframes());
    EXPECT_TRUE(plain.report.noise_band);
    EXPECT_TRUE(plain.report.all_pass);
    EXPECT_TRUE(weighted.report.all_pass);
    // The day has rank 3 (two bright patterns, the dawn's).
    EXPECT_LE(weighted.pack.components(), 3);
    EXPECT_LT(weighted.pack.components(), plain.pack.components());
}

TEST(WeightedPca, AFailingFrameBetweenKeyframesBecomesAKeyframeBeforeKGrows) {
    // The bisection accepts an interval at up to --max-failing pixels (here 0),
    // so a frame between keyframes can sit at the edge: any change of the
    // keyframes' light by the PCA then tips it over, and growing K does not
    // bring it back until nearly every component is kept.
    ImportOptions options;  // adaptive keyframes, --quality invisible
    options.denoise = DenoiseMode::Off;
    options.components = 1;
    options.weighting = BasisWeighting::InverseNoise;
    options.failing_frames_become_keyframes = false;
    const ImportResult grow_k = import_bake(write_dim_dawn_bake("grow_k"), options);
    options.failing_frames_become_keyframes = true;
    const ImportResult promote = import_bake(write_dim_dawn_bake("promote"), options);
    std::printf(
        "adaptive: K grown first: K %d, %d keyframes; failing frames become keyframes: "
        "K %d, %d keyframes\n",
        grow_k.pack.components(), grow_k.pack.keyframes(), promote.pack.components(),
        promote.pack.keyframes());
    EXPECT_TRUE(grow_k.report.all_pass);
    EXPECT_TRUE(promote.report.all_pass);
    EXPECT_LE(promote.pack.components(), 3);  // the day's rank
    EXPECT_LT(promote.pack.components(), grow_k.pack.components());
    // A keyframe costs K coefficients, a component a whole image.
    EXPECT_GT(promote.pack.keyframes(), grow_k.pack.keyframes());
}

}  // namespace
}  // namespace sunlapse
