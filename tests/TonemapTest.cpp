// The one tone map (core/include/sunlapse/tonemap.h): the ACES fit at known
// points, the 1/2.2 encoding that the metric's default gamma undoes, and the
// automatic exposure's percentile rule.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "sunlapse/error.h"
#include "sunlapse/tonemap.h"

namespace sunlapse {
namespace {

TEST(Tonemap, AcesCurveAtKnownPoints) {
    EXPECT_FLOAT_EQ(aces_tone(0.0f), 0.0f);
    // tone(1) = 2.54 / 3.16, worked by hand from Narkowicz's coefficients.
    EXPECT_NEAR(aces_tone(1.0f), 2.54f / 3.16f, 1e-6f);
    // tone(0.5) = 0.5 * 1.285 / (0.5 * 1.805 + 0.14) = 0.6425 / 1.0425.
    EXPECT_NEAR(aces_tone(0.5f), 0.6425f / 1.0425f, 1e-6f);
    // The fit tends to 2.51 / 2.43 > 1 for large x: the display clamps to white.
    EXPECT_NEAR(aces_tone(1e6f), 2.51f / 2.43f, 1e-4f);
}

TEST(Tonemap, InverseUndoesTheCurve) {
    for (float level : {0.0f, 0.01f, 0.2f, 0.5f, 0.8f, 0.95f}) {
        // 1e-5: float rounding of the forward curve near its steep start.
        EXPECT_NEAR(aces_tone(aces_tone_inverse(level)), level, 1e-5f) << level;
    }
}

TEST(Tonemap, DisplayGammaDecodesBackToTheToneCurve) {
    Image linear(3, 1, 3);
    linear.pixels = {0.0f, 0.25f, 1.0f, 2.0f, 4.0f, 0.125f, 0.5f, 0.5f, 0.5f};
    const float exposure = 1.5f;
    const Image display = display_from_linear(linear, exposure);
    ASSERT_EQ(display.channels, 3);
    for (std::size_t i = 0; i < linear.pixels.size(); ++i) {
        const float expected = std::min(1.0f, aces_tone(exposure * linear.pixels[i]));
        // 1e-5: a float pow round trip (x^(1/2.2))^2.2.
        EXPECT_NEAR(std::pow(display.pixels[i], kDisplayGamma), expected, 1e-5f) << i;
    }
}

TEST(Tonemap, AlphaIsCopiedAndBadValuesAreBlackOrWhite) {
    Image linear(4, 1, 4);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    linear.pixels = {-1.0f, nan,  inf,  0.25f, 1e9f, 0.0f, 0.0f, 1.5f,
                     1.0f,  1.0f, 1.0f, nan,   0.0f, 0.0f, 0.0f, -2.0f};
    const Image display = display_from_linear(linear, 1.0f);
    EXPECT_EQ(display.at(0, 0, 0), 0.0f);  // negative (MC noise) is black
    EXPECT_EQ(display.at(0, 0, 1), 0.0f);  // NaN is black
    EXPECT_EQ(display.at(0, 0, 2), 1.0f);  // +inf is white
    EXPECT_EQ(display.at(0, 0, 3), 0.25f);
    EXPECT_EQ(display.at(1, 0, 0), 1.0f);  // past the curve's top: clamped
    EXPECT_EQ(display.at(1, 0, 3), 1.0f);  // alpha clamped to [0, 1]
    EXPECT_EQ(display.at(2, 0, 3), 0.0f);
    EXPECT_EQ(display.at(3, 0, 3), 0.0f);
}

TEST(Tonemap, AutoExposureBringsAConstantImageToTheDocumentedLevel) {
    Image linear(8, 8, 3, 0.0f);
    for (std::size_t i = 0; i < linear.pixel_count(); ++i) {
        linear.pixels[i * 3 + 0] = 2.0f;
        linear.pixels[i * 3 + 1] = 3.0f;
        linear.pixels[i * 3 + 2] = 4.0f;
    }
    const float y = 0.2126f * 2.0f + 0.7152f * 3.0f + 0.0722f * 4.0f;
    const float exposure = auto_exposure(linear);
    // 1e-5: float rounding through the quadratic inverse.
    EXPECT_NEAR(aces_tone(exposure * y), kAutoExposureToneLevel, 1e-5f);
}

TEST(Tonemap, AutoExposureUsesTheNearestRankPercentile) {
    // Grey image, luminance 1..100: the 95th percentile by nearest rank is 95.
    Image linear(100, 1, 1);
    for (int x = 0; x < 100; ++x) linear.at(x, 0, 0) = float(100 - x);
    EXPECT_NEAR(auto_exposure(linear, 0.95), aces_tone_inverse(kAutoExposureToneLevel) / 95.0f,
                1e-7f);
    EXPECT_NEAR(auto_exposure(linear, 0.5), aces_tone_inverse(kAutoExposureToneLevel) / 50.0f,
                1e-7f);
    EXPECT_NEAR(auto_exposure(linear, 1.0), aces_tone_inverse(kAutoExposureToneLevel) / 100.0f,
                1e-7f);
}

TEST(Tonemap, AutoExposureOfABlackImageIsOne) {
    Image linear(4, 4, 3, 0.0f);
    linear.at(1, 1, 0) = -5.0f;  // negatives count as black
    EXPECT_EQ(auto_exposure(linear), 1.0f);
}

TEST(Tonemap, AutoExposureRejectsBadArguments) {
    Image linear(2, 2, 3, 1.0f);
    EXPECT_THROW(
        {
            try {
                auto_exposure(linear, 0.0);
            } catch (const Error& e) {
                EXPECT_STREQ(e.what(), "auto exposure: percentile 0 is outside (0, 1]");
                throw;
            }
        },
        Error);
    EXPECT_THROW(auto_exposure(linear, 1.5), Error);
    EXPECT_THROW(
        {
            try {
                auto_exposure(Image(), 0.95);
            } catch (const Error& e) {
                EXPECT_STREQ(e.what(), "auto exposure: the image is empty");
                throw;
            }
        },
        Error);
}

}  // namespace
}  // namespace sunlapse
