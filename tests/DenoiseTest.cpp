// The importer's dual-buffer non-local-means denoiser (denoise.h) on images
// whose truth is known: two independent Gaussian "half renders" of a smooth
// gradient with a sharp step edge and a one-pixel bright line, their mean I
// and noise image n = (a - b) / 2 built exactly as the bake builds them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "sunlapse/denoise.h"
#include "sunlapse/error.h"
#include "test_support.h"

namespace sunlapse {
namespace {

constexpr int kWidth = 96, kHeight = 64;
constexpr int kEdgeX = kWidth / 2;   // the step: x >= kEdgeX is brighter
constexpr int kLineY = kHeight / 4;  // the bright line: one row

// Smooth gradient + step edge + thin bright line, RGB with different scales.
Image truth_image() {
    Image image(kWidth, kHeight, 3);
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            float v = 0.1f + 0.3f * float(x) / kWidth + 0.1f * float(y) / kHeight;
            if (x >= kEdgeX) v += 0.4f;
            if (y == kLineY) v += 0.8f;
            for (int c = 0; c < 3; ++c) image.at(x, y, c) = v * (1.0f - 0.15f * c);
        }
    return image;
}

// Standard deviation of the mean I at (x, y): it grows down the image, so the
// denoiser must follow a varying variance.
float sigma_at(int, int y) {
    return 0.02f + 0.06f * float(y) / kHeight;
}

struct NoisyFrame {
    Image indirect, noise;
};

// a, b = truth + independent noise of sigma sqrt(2) each (half the samples),
// I = (a + b) / 2 has sigma, n = (a - b) / 2 has sigma and is independent of I's.
NoisyFrame noisy(const Image& truth, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> g(0.0f, 1.0f);
    NoisyFrame f{truth, Image(truth.width, truth.height, truth.channels)};
    for (int y = 0; y < truth.height; ++y)
        for (int x = 0; x < truth.width; ++x)
            for (int c = 0; c < truth.channels; ++c) {
                const float half_sigma = sigma_at(x, y) * std::sqrt(2.0f);
                const float a = truth.at(x, y, c) + half_sigma * g(rng);
                const float b = truth.at(x, y, c) + half_sigma * g(rng);
                f.indirect.at(x, y, c) = 0.5f * (a + b);
                f.noise.at(x, y, c) = 0.5f * (a - b);
            }
    return f;
}

// rms of a - b over the pixels where keep(x, y).
template <typename Keep>
double rms_difference(const Image& a, const Image& b, Keep keep) {
    double sum = 0;
    long count = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            if (!keep(x, y)) continue;
            for (int c = 0; c < a.channels; ++c) {
                const double d = double(a.at(x, y, c)) - double(b.at(x, y, c));
                sum += d * d;
                ++count;
            }
        }
    return std::sqrt(sum / double(count));
}

double rms_difference(const Image& a, const Image& b) {
    return rms_difference(a, b, [](int, int) { return true; });
}

double rms(const Image& a) {
    return rms_difference(a, Image(a.width, a.height, a.channels, 0.0f));
}

TEST(Denoise, RemovesMostOfTheNoise) {
    const Image truth = truth_image();
    const NoisyFrame f = noisy(truth, 11);
    const DenoisedFrame d = denoise_frame(f.indirect, f.noise);
    const double before = rms_difference(f.indirect, truth);
    const double after = rms_difference(d.indirect, truth);
    std::printf("rms error vs truth: noisy %.5f, denoised %.5f (%.1fx smaller)\n", before, after,
                before / after);
    // Measured 6.8x (seeds 21-23: 6.5-6.8x). Averaging M equal-weight
    // independent neighbours divides the rms by sqrt(M); on the smooth
    // parts the 15x15 window has far more than the 9 equal ones 3x needs, and
    // the patch distance rejects the neighbours across the edge and the line.
    // 3x leaves room for the weights' spread while catching a filter that
    // only smooths a 3x3 (sqrt(9) = 3 at best) or rejects most neighbours.
    EXPECT_GT(before / after, 3.0);
}

TEST(Denoise, KeepsTheStepEdgeAndTheLineSharp) {
    const Image truth = truth_image();
    const NoisyFrame f = noisy(truth, 12);
    const DenoisedFrame d = denoise_frame(f.indirect, f.noise);
    // The two columns either side of the step, away from the line's row.
    const auto edge = [](int x, int y) { return (x == kEdgeX - 1 || x == kEdgeX) && y != kLineY; };
    const auto line = [](int x, int y) { return y == kLineY && x != kEdgeX - 1 && x != kEdgeX; };
    const double edge_before = rms_difference(f.indirect, truth, edge);
    const double edge_after = rms_difference(d.indirect, truth, edge);
    const double line_before = rms_difference(f.indirect, truth, line);
    const double line_after = rms_difference(d.indirect, truth, line);
    std::printf("edge rms %.5f -> %.5f, line rms %.5f -> %.5f\n", edge_before, edge_after,
                line_before, line_after);
    // A blurred edge (0.4 high) or line (0.8) leaves errors of a sizeable
    // part of the step, several times the noise (0.02-0.08): no worse than
    // the noisy input on exactly those pixels means not blurred. Measured
    // edge 0.057 -> 0.019, line 0.036 -> 0.010 (seed 12; seeds
    // 21-23 alike).
    EXPECT_LE(edge_after, edge_before);
    EXPECT_LE(line_after, line_before);
}

TEST(Denoise, ItsNoiseImagePredictsItsError) {
    const Image truth = truth_image();
    const NoisyFrame f = noisy(truth, 13);
    const DenoisedFrame d = denoise_frame(f.indirect, f.noise);
    const double predicted = rms(d.noise);
    const double real = rms_difference(d.indirect, truth);
    std::printf("denoised noise image rms %.5f, real error rms %.5f (ratio %.2f)\n", predicted,
                real, predicted / real);
    // F(A) and F(B) average independent noise with weights that do not
    // follow it, so (F(A) - F(B)) / 2 has the variance of (F(A) + F(B)) / 2's
    // noise; what it cannot see is the filter's bias (the little light the
    // weights mix in), which is why the ratio is below 1. Measured 0.90
    // (seeds 21-23: 0.85-0.89); within a factor 1.5 either way says the judge's noise
    // band, which reads this image, is sized for the denoised frame's noise,
    // not for the 6x larger noise of the frame as baked.
    EXPECT_GT(predicted / real, 1.0 / 1.5);
    EXPECT_LT(predicted / real, 1.5);
}

TEST(Denoise, NoiseFreeInputComesBackUnchanged) {
    const Image truth = truth_image();
    const Image no_noise(kWidth, kHeight, 3, 0.0f);
    const DenoisedFrame d = denoise_frame(truth, no_noise);
    // Without noise every neighbour whose patch differs at all has weight
    // exp(-huge) = 0; identical patches average identical values. Float
    // rounding of that average is the only change: 1e-6 relative.
    for (std::size_t i = 0; i < truth.pixels.size(); ++i) {
        ASSERT_NEAR(d.indirect.pixels[i], truth.pixels[i], 1e-6f * std::abs(truth.pixels[i]))
            << "value " << i;
        ASSERT_EQ(d.noise.pixels[i], 0.0f) << "value " << i;
    }
}

TEST(Denoise, KeepsNegativesAndAddsNoBiasToDimLight) {
    // Dim light of 0.01 under noise of 0.05: about 40 % of the noisy values
    // are negative. The importer keeps negatives (docs/import.md), so the
    // denoiser must neither clamp them nor lift the mean.
    const int w = 64, h = 48;
    Image dim(w, h, 3, 0.01f);
    std::mt19937 rng(3);
    std::normal_distribution<float> g(0.0f, 1.0f);
    Image indirect(w, h, 3), noise(w, h, 3);
    for (std::size_t i = 0; i < dim.pixels.size(); ++i) {
        const float s = 0.05f * std::sqrt(2.0f);
        const float a = dim.pixels[i] + s * g(rng), b = dim.pixels[i] + s * g(rng);
        indirect.pixels[i] = 0.5f * (a + b);
        noise.pixels[i] = 0.5f * (a - b);
    }
    const DenoisedFrame d = denoise_frame(indirect, noise);
    double mean = 0;
    for (float v : d.indirect.pixels) mean += v;
    mean /= double(d.indirect.pixels.size());
    // The noisy mean's standard error is 0.05 / sqrt(9216) = 0.0005; the
    // filter's weights sum to one, so it adds no bias of its own, and 0.004
    // (8 standard errors) catches clamping the half buffers or the input at
    // zero before filtering, which lifts the mean by 0.015 (E max(0, X) for
    // X ~ N(0.01, 0.05)). Measured 0.01003.
    EXPECT_NEAR(mean, 0.01, 0.004);
    std::printf("dim light 0.01: denoised mean %.5f\n", mean);
}

TEST(Denoise, TileHeightKeepsBandsApart) {
    // Two cubemap faces stacked: the upper all 1 without noise, the lower
    // black but so noisy (sigma 2) that 1 is well inside its noise.
    const int w = 32, face = 16;
    Image indirect(w, 2 * face, 3, 0.0f), noise(w, 2 * face, 3, 0.0f);
    std::mt19937 rng(5);
    std::normal_distribution<float> g(0.0f, 1.0f);
    for (int y = 0; y < 2 * face; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) {
                if (y < face) {
                    indirect.at(x, y, c) = 1.0f;
                    continue;
                }
                const float s = 2.0f * std::sqrt(2.0f);
                const float a = s * g(rng), b = s * g(rng);
                indirect.at(x, y, c) = 0.5f * (a + b);
                noise.at(x, y, c) = 0.5f * (a - b);
            }
    DenoiseOptions options;
    options.tile_height = face;
    const DenoisedFrame tiled = denoise_frame(indirect, noise, options);
    // Every neighbour of an upper pixel is then an exact 1 with weight
    // exp(0) = 1: their mean is exactly 1, and its noise image exactly 0.
    for (int y = 0; y < face; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) {
                ASSERT_EQ(tiled.indirect.at(x, y, c), 1.0f) << x << "," << y;
                ASSERT_EQ(tiled.noise.at(x, y, c), 0.0f) << x << "," << y;
            }
    // The control: one band, and the noisy face leaks into the clean one
    // (so the check above can fail).
    const DenoisedFrame untiled = denoise_frame(indirect, noise);
    double leak = 0;
    for (int x = 0; x < w; ++x) leak += std::abs(untiled.indirect.at(x, face - 1, 0) - 1.0f);
    // The tiled check above is exact (== 1), so any leak shows the control
    // works; 0.01 a pixel on average is far above float rounding of 1 (1e-7).
    EXPECT_GT(leak / w, 0.01) << "without tiles the lower face should leak into the upper";
}

TEST(Denoise, RefusesImagesOfDifferentSizes) {
    const Image indirect(64, 48, 3, 0.0f), noise(32, 24, 3, 0.0f);
    const std::string message = test::error_of([&] { denoise_frame(indirect, noise); });
    EXPECT_NE(message.find("64x48"), std::string::npos) << message;
    EXPECT_NE(message.find("32x24"), std::string::npos) << message;
    EXPECT_NE(message.find("noise"), std::string::npos) << message;
}

TEST(Denoise, RefusesImpossibleOptions) {
    const Image image(8, 8, 3, 0.0f);
    DenoiseOptions options;
    options.strength = 0;
    EXPECT_NE(test::error_of([&] { denoise_frame(image, image, options); }).find("strength"),
              std::string::npos);
    options = {};
    options.tile_height = 3;
    const std::string message = test::error_of([&] { denoise_frame(image, image, options); });
    EXPECT_NE(message.find("tile_height 3"), std::string::npos) << message;
}

// ---- Guides (DenoiseGuide): features and regions ----

// A weak step (0.04) under noise of 0.05: the patch distance alone cannot
// tell the two sides apart, so the filter blurs it; a normal image with an
// edge at the same column can.
struct WeakEdge {
    Image truth{kWidth, kHeight, 3};
    Image normal{kWidth, kHeight, 3, 0.0f};
    NoisyFrame frame;
};

WeakEdge weak_edge(unsigned seed) {
    WeakEdge e;
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            for (int c = 0; c < 3; ++c) e.truth.at(x, y, c) = x >= kEdgeX ? 0.54f : 0.5f;
            e.normal.at(x, y, x >= kEdgeX ? 2 : 0) = 1.0f;  // a wall meets the floor
        }
    std::mt19937 rng(seed);
    std::normal_distribution<float> g(0.0f, 1.0f);
    e.frame = {e.truth, Image(kWidth, kHeight, 3)};
    for (std::size_t i = 0; i < e.truth.pixels.size(); ++i) {
        const float half_sigma = 0.05f * std::sqrt(2.0f);
        const float a = e.truth.pixels[i] + half_sigma * g(rng);
        const float b = e.truth.pixels[i] + half_sigma * g(rng);
        e.frame.indirect.pixels[i] = 0.5f * (a + b);
        e.frame.noise.pixels[i] = 0.5f * (a - b);
    }
    return e;
}

TEST(DenoiseGuide, AFeatureEdgeKeepsTheLightsEdgeSharp) {
    const WeakEdge e = weak_edge(31);
    DenoiseGuide guide;
    // Unit normals 90 degrees apart differ by sqrt(2): exp(-2 / (2 * 0.25^2)) = e^-16.
    guide.features.push_back({e.normal, 0.25});
    const DenoisedFrame plain = denoise_frame(e.frame.indirect, e.frame.noise);
    const DenoisedFrame guided = denoise_frame(e.frame.indirect, e.frame.noise, {}, guide);
    // The three columns either side of the step, and the flat parts well away from it.
    const auto edge = [](int x, int) { return x >= kEdgeX - 3 && x < kEdgeX + 3; };
    const auto flat = [](int x, int) { return std::abs(x - kEdgeX) > 10; };
    const double plain_edge = rms_difference(plain.indirect, e.truth, edge);
    const double guided_edge = rms_difference(guided.indirect, e.truth, edge);
    const double guided_flat = rms_difference(guided.indirect, e.truth, flat);
    std::printf("edge rms vs truth: unguided %.5f, guided %.5f; guided flat parts %.5f\n",
                plain_edge, guided_edge, guided_flat);
    // Next to the edge the guided filter keeps only its own side's 8 of the
    // window's 15 columns (noise up to sqrt(15/8) = 1.4 x the flat parts'),
    // and the patches of its neighbours reach across the edge, which makes
    // their weights noisier: 2 x the flat residual is "no blur, only the
    // noise of fewer neighbours". Measured guided 1.5 x, unguided 4.5 x (seed
    // 31): the unguided filter must exceed the same bound (its blur is a
    // sizeable part of the 0.04 step), else the test could not tell them apart.
    EXPECT_LT(guided_edge, 2.0 * guided_flat);
    EXPECT_GT(plain_edge, 2.0 * guided_flat);
}

TEST(DenoiseGuide, AConstantFeatureChangesNothing) {
    const WeakEdge e = weak_edge(32);
    DenoiseGuide guide;
    guide.features.push_back({Image(kWidth, kHeight, 1, 0.3f), 0.01});
    const DenoisedFrame plain = denoise_frame(e.frame.indirect, e.frame.noise);
    const DenoisedFrame guided = denoise_frame(e.frame.indirect, e.frame.noise, {}, guide);
    // Equal features give a factor exp(-0) = 1 on every pair: bit for bit.
    EXPECT_EQ(guided.indirect.pixels, plain.indirect.pixels);
    EXPECT_EQ(guided.noise.pixels, plain.noise.pixels);
}

TEST(DenoiseGuide, OneRegionIsTheUnguidedFilter) {
    const Image truth = truth_image();
    const NoisyFrame f = noisy(truth, 33);
    DenoiseGuide guide;
    guide.regions.assign(truth.pixel_count(), 7u);
    const DenoisedFrame plain = denoise_frame(f.indirect, f.noise);
    const DenoisedFrame region = denoise_frame(f.indirect, f.noise, {}, guide);
    // The same weights, summed in another order (each window on its own
    // instead of running sums): float rounding, ~1e-7 of the values.
    for (std::size_t i = 0; i < truth.pixels.size(); ++i) {
        ASSERT_NEAR(region.indirect.pixels[i], plain.indirect.pixels[i], 1e-5f) << "value " << i;
        ASSERT_NEAR(region.noise.pixels[i], plain.noise.pixels[i], 1e-5f) << "value " << i;
    }
}

// Region 1 left of a slanted boundary, region 2 right of it, and a strip of
// id 0 (no surface) through both.
std::vector<std::uint32_t> two_regions(int w, int h) {
    std::vector<std::uint32_t> id(std::size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            id[std::size_t(y) * w + x] = (y >= 20 && y < 24) ? 0u : (x < w / 3 + y / 2 ? 1u : 2u);
    return id;
}

TEST(DenoiseGuide, RegionsNeverMix) {
    const Image truth = truth_image();
    const NoisyFrame f = noisy(truth, 34);
    DenoiseGuide guide;
    guide.regions = two_regions(kWidth, kHeight);
    const DenoisedFrame d = denoise_frame(f.indirect, f.noise, {}, guide);
    // Other light (and noise) in region 2 and in the id 0 strip.
    NoisyFrame other = noisy(truth, 35);
    NoisyFrame changed = f;
    for (std::size_t p = 0; p < truth.pixel_count(); ++p)
        if (guide.regions[p] != 1)
            for (int c = 0; c < 3; ++c) {
                changed.indirect.pixels[p * 3 + c] = 3.0f * other.indirect.pixels[p * 3 + c];
                changed.noise.pixels[p * 3 + c] = 2.0f * other.noise.pixels[p * 3 + c];
            }
    const DenoisedFrame e = denoise_frame(changed.indirect, changed.noise, {}, guide);
    for (std::size_t p = 0; p < truth.pixel_count(); ++p)
        for (int c = 0; c < 3; ++c) {
            const std::size_t i = p * 3 + c;
            if (guide.regions[p] == 1) {
                ASSERT_EQ(e.indirect.pixels[i], d.indirect.pixels[i]) << "pixel " << p;
                ASSERT_EQ(e.noise.pixels[i], d.noise.pixels[i]) << "pixel " << p;
            }
            if (guide.regions[p] == 0) {  // as it came
                ASSERT_EQ(d.indirect.pixels[i], f.indirect.pixels[i]) << "pixel " << p;
                ASSERT_EQ(d.noise.pixels[i], f.noise.pixels[i]) << "pixel " << p;
                ASSERT_EQ(e.indirect.pixels[i], changed.indirect.pixels[i]) << "pixel " << p;
            }
        }
    // The control: without regions the change reaches region 1 (so the check
    // above can fail).
    const DenoisedFrame plain_d = denoise_frame(f.indirect, f.noise);
    const DenoisedFrame plain_e = denoise_frame(changed.indirect, changed.noise);
    int moved = 0;
    for (std::size_t p = 0; p < truth.pixel_count(); ++p)
        if (guide.regions[p] == 1 &&
            plain_e.indirect.pixels[p * 3] != plain_d.indirect.pixels[p * 3])
            ++moved;
    // The guided check above is exact (no value moves); 100 pixels is a
    // stretch of region 1 reached, not a stray neighbour at its border.
    EXPECT_GT(moved, 100) << "without regions region 2's light should reach region 1";
}

TEST(DenoiseGuide, ARegionIsStillDenoised) {
    const Image truth = truth_image();
    const NoisyFrame f = noisy(truth, 36);
    DenoiseGuide guide;
    guide.regions = two_regions(kWidth, kHeight);
    const DenoisedFrame d = denoise_frame(f.indirect, f.noise, {}, guide);
    const auto in_regions = [&](int x, int y) {
        return guide.regions[std::size_t(y) * kWidth + x] != 0;
    };
    const double before = rms_difference(f.indirect, truth, in_regions);
    const double after = rms_difference(d.indirect, truth, in_regions);
    std::printf("rms error in the regions: noisy %.5f, denoised %.5f (%.1fx)\n", before, after,
                before / after);
    // The same 3x as RemovesMostOfTheNoise: the regions cut few neighbours.
    EXPECT_GT(before / after, 3.0);
}

TEST(DenoiseGuide, RefusesBadGuides) {
    const Image image(8, 6, 3, 0.0f);
    DenoiseGuide guide;
    guide.features.push_back({Image(4, 6, 3, 0.0f), 0.1});
    std::string message = test::error_of([&] { denoise_frame(image, image, {}, guide); });
    EXPECT_NE(message.find("feature 0 is 4x6"), std::string::npos) << message;
    EXPECT_NE(message.find("frame is 8x6"), std::string::npos) << message;
    guide.features = {{Image(8, 6, 3, 0.0f), 0.1}, {Image(8, 6, 2, 0.0f), 0.1}};
    message = test::error_of([&] { denoise_frame(image, image, {}, guide); });
    EXPECT_NE(message.find("feature 1 has 2 channels"), std::string::npos) << message;
    for (const double sigma : {0.0, -1.0}) {
        guide.features = {{Image(8, 6, 1, 0.0f), sigma}};
        message = test::error_of([&] { denoise_frame(image, image, {}, guide); });
        EXPECT_NE(message.find("feature 0: sigma must be > 0"), std::string::npos) << message;
    }
    guide.features.clear();
    guide.regions.assign(47, 1u);
    message = test::error_of([&] { denoise_frame(image, image, {}, guide); });
    EXPECT_NE(message.find("regions has 47 ids"), std::string::npos) << message;
    EXPECT_NE(message.find("48 pixels"), std::string::npos) << message;
}

}  // namespace
}  // namespace sunlapse
