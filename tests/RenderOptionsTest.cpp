// Parsing `render`'s and `view`'s words (pure): each bad value's message.
#include <gtest/gtest.h>

#include "sunlapse/clock.h"
#include "sunlapse/error.h"
#include "sunlapse/render_options.h"
#include "sunlapse/uniforms.h"
#include "test_support.h"

namespace sunlapse {
namespace {

using test::error_of;

TEST(RenderOptionsTest, ClockTime) {
    EXPECT_EQ(parse_clock_time("00:00"), 0);
    EXPECT_EQ(parse_clock_time("13:05"), 785);
    EXPECT_EQ(parse_clock_time("23:59"), 1439);
    EXPECT_EQ(parse_clock_time("9:05"), 545);
    // sscanf skips spaces and takes signs: each of these was read as a time.
    for (const char* bad : {"24:00", "12:60", "12", "12:5", "ab:cd", "12:05x", "-1:00", " 9:05",
                            "+9:05", "12: 5", "12:-0", "123:05", ":05"})
        EXPECT_NE(error_of([&] { parse_clock_time(bad); }).find("expected HH:MM"),
                  std::string::npos)
            << bad;
    // clock_text, the other way: the minute that has begun, the day's end
    // as 24:00, beyond the day onto the clock.
    EXPECT_EQ(clock_text(785.0), "13:05");
    EXPECT_EQ(clock_text(785.7), "13:05");
    EXPECT_EQ(clock_text(599.5), "09:59");
    EXPECT_EQ(clock_text(0.0), "00:00");
    EXPECT_EQ(clock_text(1439.0), "23:59");
    EXPECT_EQ(clock_text(1440.0), "24:00");
    EXPECT_EQ(clock_text(1450.0), "00:10");
    EXPECT_EQ(clock_text(-5.0), "23:55");
    for (int m = 0; m < 1440; m += 7) EXPECT_EQ(parse_clock_time(clock_text(m)), m) << m;
}

TEST(RenderOptionsTest, MinuteRange) {
    EXPECT_EQ(check_minute(1439, "--minute"), 1439);
    EXPECT_EQ(check_minute(0.5, "--minute"), 0.5);
    EXPECT_NE(
        error_of([] { check_minute(1440, "--minute"); }).find("--minute 1440 is outside the day"),
        std::string::npos);
    EXPECT_NE(error_of([] { check_minute(-3, "--minute"); }).find("outside the day"),
              std::string::npos);
}

TEST(RenderOptionsTest, Size) {
    const PixelSize s = parse_size("1280x720");
    EXPECT_EQ(s.width, 1280);
    EXPECT_EQ(s.height, 720);
    for (const char* bad : {"1280", "0x720", "1280x", "x720", "1280x720p", "99999x10"})
        EXPECT_NE(error_of([&] { parse_size(bad); }).find("expected WxH"), std::string::npos)
            << bad;
}

TEST(RenderOptionsTest, Terms) {
    EXPECT_EQ(parse_terms("direct,indirect,sky"), kLayerAll);
    EXPECT_EQ(parse_terms("sky,direct"), kLayerSky | kLayerDirect);
    EXPECT_NE(error_of([] { parse_terms("direct,sun"); }).find("'sun' is not a term"),
              std::string::npos);
    EXPECT_NE(error_of([] { parse_terms("direct,"); }).find("'' is not a term"), std::string::npos);
}

TEST(RenderOptionsTest, Add) {
    const AddSpec a = parse_add("scenes/teapot.glb@1.5,0,-2");
    EXPECT_EQ(a.object, "scenes/teapot.glb");
    EXPECT_FLOAT_EQ(a.position_m.x, 1.5f);
    EXPECT_FLOAT_EQ(a.position_m.z, -2.0f);
    EXPECT_FLOAT_EQ(a.scale, 1.0f);
    EXPECT_FLOAT_EQ(parse_add("t@me.glb@0,0,0,0.25").scale, 0.25f);  // the last '@' splits
    EXPECT_NE(error_of([] { parse_add("teapot.glb"); }).find("no object before '@'"),
              std::string::npos);
    EXPECT_NE(error_of([] { parse_add("teapot.glb@1,2"); }).find("2 numbers after '@'"),
              std::string::npos);
    EXPECT_EQ(error_of([] { parse_add("teapot.glb@1e39,0,0"); }),
              "--add 'teapot.glb@1e39,0,0': '1e39' is beyond 1e+06 metres");
    EXPECT_NE(error_of([] { parse_add("teapot.glb@1,x,2"); }).find("'x' is not a number"),
              std::string::npos);
    EXPECT_NE(error_of([] { parse_add("teapot.glb@1,2,3,-1"); }).find("scale must be positive"),
              std::string::npos);
    // Above 0 as a double, 0 as the float the renderer scales by.
    EXPECT_EQ(error_of([] { parse_add("teapot.glb@1,2,3,1e-300"); }),
              "--add 'teapot.glb@1,2,3,1e-300': the scale must be positive");
}

TEST(RenderOptionsTest, Timelapse) {
    const Timelapse t = parse_timelapse("360:400:20");
    EXPECT_EQ(t.minutes(), (std::vector<double>{360, 380, 400}));
    EXPECT_EQ(parse_timelapse("360:390:20").minutes(), (std::vector<double>{360, 380}));
    EXPECT_NE(error_of([] { parse_timelapse("400:360:5"); }).find("TO is before FROM"),
              std::string::npos);
    EXPECT_NE(error_of([] { parse_timelapse("360:400:0"); }).find("STEP must be positive"),
              std::string::npos);
    EXPECT_NE(error_of([] { parse_timelapse("06:00"); }).find("expected FROM:TO:STEP"),
              std::string::npos);
    for (const char* decimal_only : {"0x168:400:20", " 360:400:20", "360:400:inf"})
        EXPECT_NE(error_of([&] { parse_timelapse(decimal_only); }).find("expected FROM:TO:STEP"),
                  std::string::npos)
            << decimal_only;
    EXPECT_NE(error_of([] { parse_timelapse("360:2000:10"); }).find("outside the day"),
              std::string::npos);
    EXPECT_EQ(timelapse_frame_path("out/day.png", 7), std::filesystem::path("out/day_0007.png"));
    // By count: a whole day at one second is allowed, a step at which
    // FROM + i STEP stops moving is not (it never ended).
    EXPECT_EQ(parse_timelapse("0:1439:0.02").minutes().size(), 71951u);
    EXPECT_EQ(error_of([] { parse_timelapse("360:1200:1e-4"); }),
              "--timelapse '360:1200:1e-4': 8.4e+06 frames, more than 100000; STEP must be at "
              "least 0.00840008 minutes");
    EXPECT_NE(error_of([] { parse_timelapse("360:1200:1e-300"); }).find("more than 100000"),
              std::string::npos);
}

TEST(RenderOptionsTest, Point) {
    const glm::vec3 p = parse_point("1.5,-2,3e-1", "--eye");
    EXPECT_FLOAT_EQ(p.x, 1.5f);
    EXPECT_FLOAT_EQ(p.y, -2.0f);
    EXPECT_FLOAT_EQ(p.z, 0.3f);
    EXPECT_EQ(error_of([] { parse_point("1,1e39,0", "--eye"); }),
              "--eye '1,1e39,0': '1e39' is beyond 1e+06 metres");
    for (const char* bad : {"1,2", "1,2,3,4", "1,,3", "a,b,c", "1,2,inf", ""})
        EXPECT_NE(error_of([&] {
                      parse_point(bad, "--target");
                  }).find("--target '" + std::string(bad) + "': expected X,Y,Z"),
                  std::string::npos)
            << bad;
}

// The camera words against a named camera at (1, 2, 3) looking north (-Z).
TEST(RenderOptionsTest, ViewRequest) {
    CameraView named;
    named.eye_m = {1, 2, 3};
    named.target_m = {1, 2, 2};
    named.yfov_deg = 40;
    EXPECT_TRUE(ViewRequest{}.empty());
    const CameraView same = resolve_view({}, named);
    EXPECT_EQ(same.target_m, named.target_m);

    ViewRequest moved;
    moved.eye_m = glm::vec3(5, 1, 0);  // moved, same direction
    const CameraView m = resolve_view(moved, named);
    EXPECT_EQ(m.eye_m, glm::vec3(5, 1, 0));
    EXPECT_NEAR(m.target_m.z, -1.0f, 1e-6f);

    ViewRequest turned;
    turned.yaw_deg = 90;  // east; pitch kept (0)
    const CameraView t = resolve_view(turned, named);
    EXPECT_NEAR(t.target_m.x - t.eye_m.x, 1.0f, 1e-5f);
    EXPECT_NEAR(t.target_m.y - t.eye_m.y, 0.0f, 1e-5f);
    turned.pitch_deg = -90;  // straight down
    EXPECT_NEAR(resolve_view(turned, named).target_m.y, 1.0f, 1e-5f);

    ViewRequest zoom;
    zoom.yfov_deg = 20;
    EXPECT_FLOAT_EQ(resolve_view(zoom, named).yfov_deg, 20.0f);

    ViewRequest both;
    both.target_m = glm::vec3(0);
    both.pitch_deg = 10;
    EXPECT_NE(error_of([&] { resolve_view(both, named); }).find("give --target or --yaw/--pitch"),
              std::string::npos);
    ViewRequest steep;
    steep.pitch_deg = -91;
    EXPECT_NE(error_of([&] { resolve_view(steep, named); }).find("--pitch -91: expected -90 to 90"),
              std::string::npos);
    ViewRequest wide;
    wide.yfov_deg = 180;
    EXPECT_NE(error_of([&] { resolve_view(wide, named); }).find("--yfov 180: expected more than 0"),
              std::string::npos);
    ViewRequest at_eye;
    at_eye.target_m = named.eye_m;
    EXPECT_NE(error_of([&] { resolve_view(at_eye, named); }).find("--target is the eye"),
              std::string::npos);
}

}  // namespace
}  // namespace sunlapse
