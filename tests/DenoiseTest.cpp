// The importer's dual-buffer non-local-means denoiser (denoise.h) on images
// whose truth is known: two independent Gaussian "half renders" of a smooth
// gradient with a sharp step edge and a one-pixel bright line, their mean I
// and noise image n = (a - b) / 2 built exactly as the bake builds them.
#include <gtest/gtest.h>

#include <cmath>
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

}  // namespace
}  // namespace sunlapse
