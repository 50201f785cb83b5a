// The viewer's camera controls (pure): what keys and mouse do per mode, and
// the scripted-input words with their messages.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "sunlapse/view_controls.h"
#include "test_support.h"

namespace sunlapse {
namespace {

CameraView north_at(glm::vec3 eye) {
    CameraView v;
    v.eye_m = eye;
    v.target_m = eye + glm::vec3(0, 0, -1);
    return v;
}

TEST(ViewControlsTest, AtlasWalksAtItsSpeed) {
    ViewInput w;
    w.forward = true;
    const CameraView v = moved_view(north_at({0, 1, 0}), "atlas", w, 0.5, {});
    // 2 m/s for half a second, north.
    EXPECT_NEAR(v.eye_m.z, -1.0f, 1e-5f);
    EXPECT_NEAR(v.eye_m.x, 0.0f, 1e-5f);
    w.fast = true;
    EXPECT_NEAR(moved_view(north_at({0, 1, 0}), "atlas", w, 0.5, {}).eye_m.z, -4.0f, 1e-4f);
    ViewInput d;
    d.right = true;  // facing north, right is east (+X)
    EXPECT_NEAR(moved_view(north_at({0, 1, 0}), "atlas", d, 1.0, {}).eye_m.x, 2.0f, 1e-5f);
    ViewInput both;
    both.forward = both.right = true;  // diagonal: still 2 m/s, not 2.8
    EXPECT_NEAR(glm::length(moved_view(north_at({0, 0, 0}), "atlas", both, 1.0, {}).eye_m), 2.0f,
                1e-5f);
}

TEST(ViewControlsTest, MouseTurnsCubemapButKeysDoNotMoveIt) {
    ViewInput in;
    in.forward = true;
    in.look_px = {450, 0};  // 0.2 degrees a pixel: 90 degrees, north -> east
    const CameraView v = moved_view(north_at({1, 2, 3}), "cubemap", in, 1.0, {});
    EXPECT_EQ(v.eye_m, glm::vec3(1, 2, 3));
    EXPECT_NEAR(v.target_m.x - v.eye_m.x, 1.0f, 1e-5f);
    ViewInput down;
    down.look_px = {0, 10000};  // far past straight down: stops at -89 degrees
    const CameraView d = moved_view(north_at({0, 0, 0}), "cubemap", down, 1.0, {});
    EXPECT_NEAR(yaw_pitch_of_direction(d.target_m - d.eye_m).y, -89.0f, 1e-3f);
}

// The viewer's first frames, before any input, drew a camera pitched
// beyond 89 degrees at 89 (and with +Y up, its roll lost): no input must
// leave the view exactly as it was.
TEST(ViewControlsTest, NoInputLeavesAnySteepViewAsItIs) {
    CameraView down;
    down.eye_m = {0, 3, 0};
    down.target_m = {0, 0, -0.0262f};  // 89.5 degrees down
    for (const char* mode : {"cubemap", "atlas"}) {
        const CameraView v = moved_view(down, mode, {}, 0.5, {});
        EXPECT_EQ(v.eye_m, down.eye_m) << mode;
        EXPECT_EQ(v.target_m, down.target_m) << mode;
        ViewInput both;  // forward and back at once walk nowhere
        both.forward = both.back = true;
        EXPECT_EQ(moved_view(down, mode, both, 0.5, {}).target_m, down.target_m) << mode;
    }
    ViewInput look;
    look.look_px = {0.0f, 1.0f};
    EXPECT_NE(moved_view(down, "cubemap", look, 0.5, {}).target_m, down.target_m);
}

TEST(ViewControlsTest, ScreenDoesNotMove) {
    ViewInput in;
    in.forward = true;
    in.look_px = {100, 100};
    const CameraView v = moved_view(north_at({1, 2, 3}), "screen", in, 1.0, {});
    EXPECT_EQ(v.eye_m, glm::vec3(1, 2, 3));
    EXPECT_EQ(v.target_m, glm::vec3(1, 2, 2));
}

TEST(ViewControlsTest, Script) {
    const std::vector<ViewInput> s = parse_view_script("w+shift@3,look=40/-2.5@2,d@1");
    ASSERT_EQ(s.size(), 6u);
    EXPECT_TRUE(s[0].forward && s[0].fast && !s[0].back);
    EXPECT_FLOAT_EQ(s[3].look_px.x, 40.0f);
    EXPECT_FLOAT_EQ(s[4].look_px.y, -2.5f);
    EXPECT_TRUE(s[5].right);
    for (const auto& [bad, message] : {std::pair{"w", "no frame count after '@'"},
                                       {"w@0", "no frame count"},
                                       {"w@3x", "no frame count"},
                                       {"q@2", "'q' is not a key"},
                                       {"@2", "no keys"},
                                       {"look=4@2", "look=DX/DY in pixels"},
                                       {"look=4/x@2", "look=DX/DY"}})
        EXPECT_NE(test::error_of([&] { parse_view_script(bad); }).find(message), std::string::npos)
            << bad;
}

}  // namespace
}  // namespace sunlapse
