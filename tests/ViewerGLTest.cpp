// `sunlapse view` in a virtual X display (Xvfb): a scripted screenshot at two
// minutes is not blank and changes with the minute; scripted keys walk an
// atlas pack's free camera and mouse motion turns a cubemap pack's, by the
// distance and angle the controls say, and the screenshot changes.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <glm/geometric.hpp>

#include "mini_gltf.h"
#include "mode_packs.h"
#include "sunlapse/image.h"
#include "sunlapse/pack_writer.h"
#include "test_support.h"
#include "tiny_scene.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;

std::string q(const fs::path& p) {
    return "'" + p.string() + "'";
}

TEST(ViewerGLTest, ScreenshotsAreNotBlankAndFollowTheMinute) {
    if (!test::have_program("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed (Debian: xvfb)";
    const fs::path dir = test::scratch_dir();
    test::write_tiny_scene(dir / "scene.gltf");
    write_pack(dir / "scene.pack.exr", test::tiny_pack(32, 24, 3, dir / "scene.gltf"));
    Image shots[2];
    const int minutes[2] = {610, 830};
    for (int i = 0; i < 2; ++i) {
        const fs::path shot = dir / ("view_" + std::to_string(minutes[i]) + ".png");
        // One exposure for both, so the difference is the light's, not auto exposure's.
        const std::string command =
            "xvfb-run -a -s '-screen 0 1280x1024x24' '" + std::string(SUNLAPSE_CLI) + "' view " +
            q(dir / "scene.pack.exr") + " --minute " + std::to_string(minutes[i]) +
            " --exposure 0.004 --screenshot-after 3 --screenshot " + q(shot) + " 2>&1";
        ASSERT_EQ(std::system(command.c_str()), 0) << command;
        ASSERT_TRUE(fs::exists(shot)) << command;
        shots[i] = read_image(shot);
    }
    for (const Image& s : shots) {
        float lo = 1, hi = 0;
        for (float v : s.pixels) lo = std::min(lo, v), hi = std::max(hi, v);
        // Not blank: the lit floor and the box's shadow are far apart on screen
        // (a tone-mapped value 0.1 is 25 of 255 steps).
        EXPECT_GT(hi - lo, 0.1f);
        // And lit: a blank or black window reads < 1/255 everywhere; 0.2 (51
        // steps) is a lit surface at the day's exposure, whichever minute.
        EXPECT_GT(hi, 0.2f);
    }
    ASSERT_TRUE(shots[0].same_size(shots[1]));
    double change = 0;
    for (std::size_t i = 0; i < shots[0].pixels.size(); ++i)
        change += std::abs(shots[0].pixels[i] - shots[1].pixels[i]);
    change /= double(shots[0].pixels.size());
    // The sun moves from one side to the other and weakens: the shadow jumps
    // and the floor's brightness changes by tens of percent; more than 1/255
    // on average, i.e. more than 8-bit noise could make.
    EXPECT_GT(change, 1.0 / 255.0);
}

// Without --exposure the viewer exposes for the day's brightest minute, as
// a time-lapse does: opened at dusk it does not brighten dusk to noon's level,
// so the exposure it prints is the same whatever minute it opens at.
TEST(ViewerGLTest, TheAutomaticExposureIsTheDaysNotTheStartMinutes) {
    if (!test::have_program("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed (Debian: xvfb)";
    const fs::path dir = test::scratch_dir();
    test::write_tiny_scene(dir / "scene.gltf");
    write_pack(dir / "scene.pack.exr", test::tiny_pack(32, 24, 3, dir / "scene.gltf"));
    std::string printed[2];
    const int minutes[2] = {610, 830};
    for (int i = 0; i < 2; ++i) {
        const std::string command =
            "xvfb-run -a -s '-screen 0 1280x1024x24' '" + std::string(SUNLAPSE_CLI) + "' view " +
            q(dir / "scene.pack.exr") + " --minute " + std::to_string(minutes[i]) +
            " --screenshot-after 2 --screenshot " + q(dir / "shot.png");
        const test::RunResult r = test::run_command(command);
        ASSERT_EQ(r.exit_code, 0) << command << "\n" << r.output;
        const std::size_t at = r.output.find("exposure ");
        ASSERT_NE(at, std::string::npos) << r.output;
        printed[i] = r.output.substr(at, r.output.find('\n', at) - at);
    }
    EXPECT_EQ(printed[0], printed[1]);
    EXPECT_NE(printed[0].find("for the day's brightest minute"), std::string::npos) << printed[0];
}

struct ViewRun {
    Image shot;
    glm::vec3 eye{0.0f};
    float yaw = 0, pitch = 0;
};

// Runs the viewer for `frames` frames with `words`, returns its screenshot
// and the camera it printed on closing.
ViewRun run_view(const fs::path& pack, const std::string& words, const fs::path& shot, int frames) {
    const std::string command = "xvfb-run -a -s '-screen 0 1280x1024x24' '" +
                                std::string(SUNLAPSE_CLI) + "' view " + q(pack) +
                                " --minute 700 --exposure 0.3 --screenshot-after " +
                                std::to_string(frames) + " --screenshot " + q(shot) + " " + words;
    const test::RunResult r = test::run_command(command);
    EXPECT_EQ(r.exit_code, 0) << command << "\n" << r.output;
    ViewRun run;
    const auto at = r.output.find("camera eye ");
    EXPECT_NE(at, std::string::npos) << r.output;
    if (at != std::string::npos)
        std::sscanf(r.output.c_str() + at, "camera eye %f,%f,%f yaw %f pitch %f", &run.eye.x,
                    &run.eye.y, &run.eye.z, &run.yaw, &run.pitch);
    if (fs::exists(shot)) run.shot = read_image(shot);
    return run;
}

double mean_change(const Image& a, const Image& b) {
    if (!a.same_size(b) || a.pixels.empty()) return 0;
    double change = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) change += std::abs(a.pixels[i] - b.pixels[i]);
    return change / double(a.pixels.size());
}

TEST(ViewerGLTest, ScriptedInputWalksAndTurnsTheCamera) {
    if (!test::have_program("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed (Debian: xvfb)";
    const fs::path dir = test::scratch_dir();
    const glm::vec3 eye(0, 1.5f, 4), target(0, 0.5f, 0);
    test::write_atlas_gltf(dir / "atlas.gltf", test::atlas_test_quads(), "Camera", eye, target);
    write_pack(dir / "atlas.pack.exr", test::banded_mode_pack("atlas", 16, 8, dir / "atlas.gltf"));
    write_pack(dir / "cube.pack.exr", test::banded_mode_pack("cubemap", 8, 48, dir / "atlas.gltf"));

    // Atlas: 15 frames of W at 2 m/s, 1/30 s each, walk 1 m along the view.
    const ViewRun still = run_view(dir / "atlas.pack.exr", "", dir / "still.png", 3);
    const ViewRun walked =
        run_view(dir / "atlas.pack.exr", "--scripted-input w@15", dir / "walked.png", 18);
    const glm::vec3 expected = eye + glm::normalize(target - eye) * 1.0f;
    // Printed to 4 decimals; float steps of 1/15 m add up to ~1e-6.
    EXPECT_NEAR(glm::length(still.eye - eye), 0.0f, 1e-3f);
    EXPECT_NEAR(glm::length(walked.eye - expected), 0.0f, 1e-3f);
    // 1 m closer to the charts they fill more of the view: far more than
    // 8-bit noise (1/255) changes on average.
    EXPECT_GT(mean_change(still.shot, walked.shot), 1.0 / 255.0);

    // Cubemap: 10 frames of 30 px to the right at 0.2 degrees a pixel: yaw +60.
    const ViewRun ahead = run_view(dir / "cube.pack.exr", "", dir / "ahead.png", 3);
    const ViewRun turned =
        run_view(dir / "cube.pack.exr", "--scripted-input look=30/0@10", dir / "turned.png", 13);
    EXPECT_NEAR(ahead.yaw, 0.0f, 1e-2f);
    EXPECT_NEAR(turned.yaw, 60.0f, 1e-2f);
    EXPECT_NEAR(glm::length(turned.eye - eye), 0.0f, 1e-3f);  // turned, not moved
    // From the north face (light 6) to mostly the east face (light 1).
    EXPECT_GT(mean_change(ahead.shot, turned.shot), 1.0 / 255.0);

    // A screen pack's camera does not move: one line, not a silent no-op.
    test::write_tiny_scene(dir / "scene.gltf");
    write_pack(dir / "scene.pack.exr", test::tiny_pack(32, 24, 3, dir / "scene.gltf"));
    const test::RunResult refused = test::run_command(
        "xvfb-run -a -s '-screen 0 1280x1024x24' '" + std::string(SUNLAPSE_CLI) + "' view " +
        q(dir / "scene.pack.exr") + " --screenshot-after 5 --screenshot " + q(dir / "x.png") +
        " --scripted-input w@2");
    EXPECT_EQ(refused.exit_code, 2) << refused.output;
    EXPECT_NE(refused.output.find("a screen-mode pack's camera is fixed"), std::string::npos)
        << refused.output;
}

// Until the user turns or walks, the viewer draws the pack's named camera
// as `render` does. It rebuilt the view from yaw and pitch at its first
// frame, with pitch clamped to 89 degrees and +Y up: a camera looking down
// past 89 degrees was turned, with no input at all.
TEST(ViewerGLTest, AViewNobodyMovedIsTheNamedCamerasOwn) {
    if (!test::have_program("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed (Debian: xvfb)";
    const fs::path dir = test::scratch_dir();
    const glm::vec3 eye(0, 3, 0), target(0, 0, -0.0262f);  // 89.5 degrees down
    test::write_atlas_gltf(dir / "down.gltf", test::atlas_test_quads(), "Camera", eye, target);
    write_pack(dir / "cube.pack.exr", test::banded_mode_pack("cubemap", 8, 48, dir / "down.gltf"));
    const ViewRun still = run_view(dir / "cube.pack.exr", "", dir / "still.png", 3);
    // Printed to 3 decimals.
    EXPECT_NEAR(still.pitch, -89.5f, 2e-3f);
    EXPECT_NEAR(glm::length(still.eye - eye), 0.0f, 1e-3f);
    // The same frame as `render` draws of the camera at the screenshot's size.
    ASSERT_FALSE(still.shot.pixels.empty());
    const std::string size =
        std::to_string(still.shot.width) + "x" + std::to_string(still.shot.height);
    const test::RunResult r = test::run_cli("render " + q(dir / "cube.pack.exr") +
                                            " --minute 700 --exposure 0.3 --size " + size + " -o " +
                                            q(dir / "render.png"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Image drawn = read_image(dir / "render.png");
    ASSERT_TRUE(drawn.same_size(still.shot));
    double worst = 0;
    for (std::size_t i = 0; i < drawn.pixels.size(); ++i)
        worst = std::max(worst, double(std::abs(drawn.pixels[i] - still.shot.pixels[i])));
    // Exactly: one renderer, one size, one set of settings, the same view.
    EXPECT_EQ(worst, 0.0);
}

}  // namespace
}  // namespace sunlapse
