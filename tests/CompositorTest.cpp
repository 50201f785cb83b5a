// The CPU reference compositor (pure: no GL).
#include <gtest/gtest.h>

#include "sunlapse/compositor.h"
#include "sunlapse/error.h"
#include "sunlapse/weights.h"

namespace sunlapse {
namespace {

// A 2x1 pack, K = 2, with hand-picked values so each pixel's answer is known.
Pack tiny_pack(bool with_mean) {
    Pack p;
    p.width = 2;
    p.height = 1;
    p.keyframe_minutes = {600, 720};
    p.coefficients = {1.0f, 3.0f,    // k = 0 at the two keyframes
                      2.0f, -2.0f};  // k = 1
    p.variance = {1, 1};
    Image b0(2, 1, 3), b1(2, 1, 3);
    b0.pixels = {0.1f, 0.2f, 0.3f, 0.1f, 0.1f, 0.1f};
    b1.pixels = {0.05f, 0.0f, -0.1f, -1.0f, 0.0f, 0.0f};
    p.basis = {b0, b1};
    if (with_mean) {
        Image mean(2, 1, 3);
        mean.pixels = {0.5f, 0.5f, 0.5f, 0.0f, 0.0f, 0.0f};
        p.mean = mean;
    }
    p.sky = Image(2, 1, 3, 0.0f);
    p.sky.pixels = {1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f};
    PackSunSample s;
    s.minute = 600;
    s.sky_scale = 0.5f;
    s.irradiance = {100, 100, 100};
    p.sun = {s};
    s.minute = 720;
    s.sky_scale = 1.5f;
    p.sun.push_back(s);
    return p;
}

TEST(CompositorTest, SumsTheThreeTermsPerPixel) {
    const Pack pack = tiny_pack(true);
    Image direct(2, 1, 3);
    direct.pixels = {10, 20, 30, 40, 50, 60};
    FrameInputs in;
    in.weights = {2.0f, 1.0f};
    in.sky_scale = 0.25f;
    const Image out = composite(pack, direct, in);
    // Pixel 0: indirect = mean + 2 b0 + 1 b1 = (0.5 + 0.2 + 0.05, 0.5 + 0.4, 0.5 + 0.6 - 0.1).
    EXPECT_FLOAT_EQ(out.at(0, 0, 0), 10 + 0.25f * 1 + 0.75f);
    EXPECT_FLOAT_EQ(out.at(0, 0, 1), 20 + 0.25f * 2 + 0.9f);
    EXPECT_FLOAT_EQ(out.at(0, 0, 2), 30 + 0.25f * 3 + 1.0f);
    // Pixel 1, red: 2 * 0.1 - 1 = -0.8 is clamped to 0 and takes nothing from the rest.
    EXPECT_FLOAT_EQ(out.at(1, 0, 0), 40 + 0.25f * 4 + 0.0f);
    EXPECT_FLOAT_EQ(out.at(1, 0, 1), 50 + 0.25f * 5 + 0.2f);
}

TEST(CompositorTest, TermsLeaveOutWhatIsNotAsked) {
    const Pack pack = tiny_pack(false);
    FrameInputs in;
    in.weights = {1.0f, 0.0f};
    in.sky_scale = 2.0f;
    in.terms = kLayerSky;
    const Image sky_only = composite(pack, Image(), in);  // no direct image needed
    EXPECT_FLOAT_EQ(sky_only.at(1, 0, 2), 12.0f);
    in.terms = kLayerIndirect;
    const Image indirect_only = composite(pack, Image(), in);
    EXPECT_FLOAT_EQ(indirect_only.at(0, 0, 2), 0.3f);
    EXPECT_FLOAT_EQ(indirect_only.at(1, 0, 0), 0.1f);
}

TEST(CompositorTest, FrameInputsCarryTheInterpolatedPack) {
    const Pack pack = tiny_pack(true);
    const FrameInputs in = frame_inputs_at(pack, 660.0, kLayerIndirect);
    EXPECT_EQ(in.weights, weights_at(pack, 660.0));
    // Halfway between the keyframes: c_0 = 2, c_1 = 0; s(t) halfway 0.5..1.5.
    EXPECT_FLOAT_EQ(in.weights[0], 2.0f);
    EXPECT_FLOAT_EQ(in.weights[1], 0.0f);
    EXPECT_FLOAT_EQ(in.sky_scale, 1.0f);
    EXPECT_EQ(in.terms, kLayerIndirect);
}

// One exposure for a whole sequence comes from its sunniest minute; a night
// sequence falls back to its brightest sky, and a dark one to its middle.
TEST(CompositorTest, BrightestMinuteIsTheSunniestThenTheSkiest) {
    Pack pack = tiny_pack(false);
    PackSunSample s;
    s.minute = 480;
    s.sky_scale = 0.2f;
    s.irradiance = {10, 300, 10};  // luminance 217: the sunniest
    pack.sun.insert(pack.sun.begin(), s);
    s.minute = 840;
    s.irradiance = {0, 0, 0};
    s.sky_scale = 3.0f;  // the brightest sky, but no sun
    pack.sun.push_back(s);
    EXPECT_EQ(sun_table_minutes(pack), (std::vector<double>{480, 600, 720, 840}));
    EXPECT_DOUBLE_EQ(brightest_minute(pack, sun_table_minutes(pack)), 480.0);
    // Equal sun (100 at 600 and at 720): the brighter sky decides.
    EXPECT_DOUBLE_EQ(brightest_minute(pack, {600, 720}), 720.0);
    for (PackSunSample& sun : pack.sun) sun.irradiance = glm::vec3(0);
    EXPECT_DOUBLE_EQ(brightest_minute(pack, sun_table_minutes(pack)), 840.0);
    for (PackSunSample& sun : pack.sun) sun.sky_scale = 0;
    EXPECT_DOUBLE_EQ(brightest_minute(pack, {480, 600, 720}), 600.0);
}

TEST(CompositorTest, WrongSizesAndCountsAreErrors) {
    const Pack pack = tiny_pack(false);
    FrameInputs in;
    in.weights = {1.0f};  // K is 2
    in.terms = kLayerIndirect;
    try {
        composite(pack, Image(), in);
        FAIL() << "one weight for two components was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("1 weights for a pack of 2"), std::string::npos)
            << e.what();
    }
    in.weights = {1.0f, 1.0f};
    in.terms = kLayerDirect;
    try {
        composite(pack, Image(3, 1, 3), in);
        FAIL() << "a 3x1 direct image for a 2x1 pack was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("direct image is 3x1 with 3 channels"),
                  std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace sunlapse
