// weights_at and sun_at: the interpolation every consumer of a pack shares.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "sunlapse/frame_inputs.h"
#include "sunlapse/reconstruct.h"
#include "sunlapse/weights.h"

namespace sunlapse {
namespace {

// Two components over three unevenly spaced keyframes (minutes 360, 420, 600).
Pack three_keyframe_pack() {
    Pack pack;
    pack.width = pack.height = 1;
    pack.keyframe_minutes = {360, 420, 600};
    pack.coefficients = {1.0f, 3.0f, -3.0f,  // k = 0
                         0.5f, 0.0f, 2.0f};  // k = 1
    pack.basis = {Image(1, 1, 3, 1.0f), Image(1, 1, 3, 1.0f)};
    return pack;
}

TEST(Weights, EqualTheCoefficientsAtKeyframes) {
    const Pack pack = three_keyframe_pack();
    for (int t = 0; t < 3; ++t) {
        const std::vector<float> w = weights_at(pack, pack.keyframe_minutes[t]);
        ASSERT_EQ(w.size(), 2u);
        EXPECT_FLOAT_EQ(w[0], pack.coefficients[t]);
        EXPECT_FLOAT_EQ(w[1], pack.coefficients[3 + t]);
    }
}

TEST(Weights, InterpolateLinearlyOverUnevenSpacing) {
    const Pack pack = three_keyframe_pack();
    // A quarter of the way from 420 to 600 is minute 465.
    const std::vector<float> w = weights_at(pack, 465.0);
    EXPECT_FLOAT_EQ(w[0], 0.75f * 3.0f + 0.25f * -3.0f);
    EXPECT_FLOAT_EQ(w[1], 0.75f * 0.0f + 0.25f * 2.0f);
    // Fractional minutes: halfway through the first interval.
    const std::vector<float> h = weights_at(pack, 390.0);
    EXPECT_FLOAT_EQ(h[0], 2.0f);
    EXPECT_FLOAT_EQ(h[1], 0.25f);
}

TEST(Weights, AreZeroOutsideTheKeyframeSpan) {
    const Pack pack = three_keyframe_pack();
    for (double minute : {0.0, 359.99, 600.01, 1439.0}) {
        const std::vector<float> w = weights_at(pack, minute);
        ASSERT_EQ(w.size(), 2u);
        EXPECT_EQ(w[0], 0.0f) << minute;
        EXPECT_EQ(w[1], 0.0f) << minute;
    }
}

// The pack's sun table at every 5 minutes from `first` to `last`, the sun
// down (zero irradiance) before `rise` and after `set`.
std::vector<PackSunSample> sun_table(int first, int last, int rise, int set) {
    std::vector<PackSunSample> table;
    for (int m = first; m <= last; m += 5) {
        PackSunSample s;
        s.minute = m;
        if (m >= rise && m <= set) s.irradiance = glm::vec3(100.0f);
        table.push_back(s);
    }
    return table;
}

TEST(Weights, FadeInFromTheNightBeforeTheFirstKeyframeAndOutAfterTheLast) {
    // The sun is up from 360 to 600; the table's last dark sample before the
    // first keyframe is 355, its first after the last keyframe 605. There the
    // indirect light has no keyframe but is known: zero.
    Pack pack = three_keyframe_pack();
    pack.sun = sun_table(300, 700, 360, 600);
    const std::vector<float> rising = weights_at(pack, 357.5);
    EXPECT_FLOAT_EQ(rising[0], 0.5f * 1.0f);
    EXPECT_FLOAT_EQ(rising[1], 0.5f * 0.5f);
    const std::vector<float> setting = weights_at(pack, 601.0);
    EXPECT_FLOAT_EQ(setting[0], 0.8f * -3.0f);
    EXPECT_FLOAT_EQ(setting[1], 0.8f * 2.0f);
    // The keyframes and the interpolation between them are as without a table.
    EXPECT_FLOAT_EQ(weights_at(pack, 360.0)[0], 1.0f);
    EXPECT_FLOAT_EQ(weights_at(pack, 465.0)[0], 0.75f * 3.0f + 0.25f * -3.0f);
    // At and beyond the dark samples: nothing, as before.
    for (double minute : {300.0, 352.0, 355.0, 605.0, 650.0, 700.0, 1000.0}) {
        const std::vector<float> w = weights_at(pack, minute);
        EXPECT_EQ(w[0], 0.0f) << minute;
        EXPECT_EQ(w[1], 0.0f) << minute;
    }
}

TEST(Weights, ANightBetweenTwoSunlitRunsHoldsNoLight) {
    // A day with the sun down from 430 to 590 (a polar summer's dip, or any
    // two runs): keyframes 360, 420 | 600. Without the dark samples the
    // interpolation from 420 to 600 would light the night.
    Pack pack = three_keyframe_pack();
    pack.sun = sun_table(360, 600, 360, 600);
    for (PackSunSample& s : pack.sun)
        if (s.minute > 420 && s.minute < 600) s.irradiance = glm::vec3(0.0f);
    EXPECT_FLOAT_EQ(weights_at(pack, 510.0)[0], 0.0f);
    EXPECT_FLOAT_EQ(weights_at(pack, 425.0)[0], 0.0f);  // the first dark sample
    EXPECT_FLOAT_EQ(weights_at(pack, 422.5)[0], 0.5f * 3.0f);
    EXPECT_FLOAT_EQ(weights_at(pack, 597.5)[0], 0.5f * -3.0f);
}

TEST(Weights, NoFadeWhereTheTableHasNoNightBesideTheKeyframes) {
    // The bake began and ended with the sun up: before its first minute and
    // after its last the light is not known, and stays zero.
    Pack pack = three_keyframe_pack();
    pack.sun = sun_table(360, 600, 0, 1440);
    EXPECT_EQ(weights_at(pack, 359.0)[0], 0.0f);
    EXPECT_EQ(weights_at(pack, 601.0)[0], 0.0f);
    EXPECT_FLOAT_EQ(weights_at(pack, 390.0)[0], 2.0f);
}

// The ends weights_at() blends, which the two-frame path blends as images:
// a keyframe, or -1 for a dark sample (no light) or where the bake did not reach.
TEST(KeyframeBlend, NamesTheEndsAndTheFraction) {
    Pack pack = three_keyframe_pack();
    pack.sun = sun_table(300, 700, 360, 600);
    const KeyframeBlend inside = keyframe_blend_at(pack.keyframe_minutes, pack.sun, 465.0);
    EXPECT_EQ(inside.before, 1);
    EXPECT_EQ(inside.after, 2);
    EXPECT_DOUBLE_EQ(inside.a, 0.25);
    EXPECT_DOUBLE_EQ(inside.keyframe_share(), 1.0);
    const KeyframeBlend at = keyframe_blend_at(pack.keyframe_minutes, pack.sun, 420.0);
    EXPECT_EQ(at.before, 1);
    EXPECT_DOUBLE_EQ(at.a, 0.0);
    // Between the dawn's last dark sample (355) and the first keyframe.
    const KeyframeBlend rising = keyframe_blend_at(pack.keyframe_minutes, pack.sun, 357.5);
    EXPECT_EQ(rising.before, -1);
    EXPECT_EQ(rising.after, 0);
    EXPECT_DOUBLE_EQ(rising.a, 0.5);
    EXPECT_DOUBLE_EQ(rising.keyframe_share(), 0.5);  // the mean's weight
    // Between the last keyframe and the dusk's first dark sample (605).
    const KeyframeBlend setting = keyframe_blend_at(pack.keyframe_minutes, pack.sun, 601.0);
    EXPECT_EQ(setting.before, 2);
    EXPECT_EQ(setting.after, -1);
    EXPECT_DOUBLE_EQ(setting.a, 0.2);
    EXPECT_DOUBLE_EQ(setting.keyframe_share(), 0.8);
    // Deep in the night, and beyond a table that has no night: no ends.
    const KeyframeBlend night = keyframe_blend_at(pack.keyframe_minutes, pack.sun, 1000.0);
    EXPECT_EQ(night.before, -1);
    EXPECT_EQ(night.after, -1);
    EXPECT_DOUBLE_EQ(night.keyframe_share(), 0.0);
    const KeyframeBlend unknown =
        keyframe_blend_at(pack.keyframe_minutes, sun_table(360, 600, 0, 1440), 359.0);
    EXPECT_EQ(unknown.before, -1);
    EXPECT_EQ(unknown.after, -1);
}

// A mean-centred pack is the interpolation of its keyframes too: beside a
// night its mean fades with the coefficients, and in the night it is dark.
TEST(KeyframeBlend, AMeanCentredPacksNightIsDark) {
    Pack pack = three_keyframe_pack();
    pack.sun = sun_table(300, 700, 360, 600);
    pack.mean = Image(1, 1, 3, 10.0f);  // keyframe 0's light: 10 + 1 + 0.5 = 11.5
    EXPECT_FLOAT_EQ(indirect_at(pack, 360.0).pixels[0], 11.5f);
    EXPECT_FLOAT_EQ(indirect_at(pack, 357.5).pixels[0], 0.5f * 11.5f);  // halfway from 355
    for (const double night : {300.0, 355.0, 1000.0})
        EXPECT_EQ(indirect_at(pack, night).pixels[0], 0.0f) << night;
    EXPECT_FLOAT_EQ(frame_inputs_at(pack, 357.5).mean_weight, 0.5f);
    EXPECT_FLOAT_EQ(frame_inputs_at(pack, 465.0).mean_weight, 1.0f);
}

TEST(Weights, SingleKeyframeOnlyAtItsMinute) {
    Pack pack;
    pack.keyframe_minutes = {720};
    pack.coefficients = {2.0f};
    pack.basis = {Image(1, 1, 3, 1.0f)};
    EXPECT_FLOAT_EQ(weights_at(pack, 720.0)[0], 2.0f);
    EXPECT_EQ(weights_at(pack, 721.0)[0], 0.0f);
}

TEST(Weights, NightPackHasNoWeights) {
    Pack pack;  // no components, no keyframes
    EXPECT_TRUE(weights_at(pack, 720.0).empty());
}

TEST(SunAt, NormalisedInterpolationOfDirection) {
    Pack pack;
    pack.sun = {{600, glm::vec3(1, 0, 0), glm::vec3(100, 90, 80), 0.2f},
                {610, glm::vec3(0, 1, 0), glm::vec3(300, 290, 280), 0.4f}};
    const PackSunSample mid = sun_at(pack, 605.0);
    EXPECT_NEAR(glm::length(mid.direction), 1.0f, 1e-6f);
    EXPECT_NEAR(mid.direction.x, std::sqrt(0.5f), 1e-6f);
    EXPECT_NEAR(mid.direction.y, std::sqrt(0.5f), 1e-6f);
    EXPECT_FLOAT_EQ(mid.irradiance.x, 200.0f);
    EXPECT_FLOAT_EQ(mid.irradiance.z, 180.0f);
    EXPECT_FLOAT_EQ(mid.sky_scale, 0.3f);
    EXPECT_EQ(mid.minute, 605);
    // At a sample, exactly the sample.
    const PackSunSample end = sun_at(pack, 610.0);
    EXPECT_FLOAT_EQ(end.direction.y, 1.0f);
    EXPECT_FLOAT_EQ(end.irradiance.y, 290.0f);
}

TEST(SunAt, NoSunOutsideTheTable) {
    Pack pack;
    pack.sun = {{600, glm::vec3(1, 0, 0), glm::vec3(100), 0.2f},
                {610, glm::vec3(0, 1, 0), glm::vec3(300), 0.4f}};
    const PackSunSample before = sun_at(pack, 500.0);
    EXPECT_EQ(before.irradiance, glm::vec3(0.0f));
    EXPECT_EQ(before.sky_scale, 0.0f);
    EXPECT_EQ(before.direction, glm::vec3(1, 0, 0));
    const PackSunSample after = sun_at(pack, 700.0);
    EXPECT_EQ(after.irradiance, glm::vec3(0.0f));
    EXPECT_EQ(after.direction, glm::vec3(0, 1, 0));
    EXPECT_EQ(sun_at(Pack{}, 12.0).irradiance, glm::vec3(0.0f));
}

TEST(SunAt, MinutesOutsideTheTableAreNamedInOneWarning) {
    Pack pack;
    pack.sun = {{600, glm::vec3(1, 0, 0), glm::vec3(100), 0.2f},
                {610, glm::vec3(0, 1, 0), glm::vec3(300), 0.4f}};
    EXPECT_EQ(minutes_outside_warning(pack, {600, 605, 610}), "");
    EXPECT_EQ(minutes_outside_warning(pack, {599.5}),
              "minute 09:59 lies outside the pack's frames, 10:00 to 10:10: no sun, sky or "
              "indirect light there, drawn black");
    EXPECT_EQ(minutes_outside_warning(pack, {590, 600, 620}),
              "2 of the 3 minutes (first 09:50) lie outside the pack's frames, 10:00 to 10:10: "
              "no sun, sky or indirect light there, drawn black");
    // No table lights nothing: render said nothing and drew black.
    EXPECT_EQ(minutes_outside_warning(Pack{}, {12}),
              "the pack's sun table is empty: no frame to light, so every minute is drawn black");
    EXPECT_EQ(minutes_outside_warning(Pack{}, {}), "");
}

}  // namespace
}  // namespace sunlapse
