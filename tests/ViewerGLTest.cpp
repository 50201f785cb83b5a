// `sunlapse view` in a virtual X display (Xvfb): a scripted screenshot at two
// minutes is not blank and changes with the minute.
#include <gtest/gtest.h>

#include <filesystem>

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

}  // namespace
}  // namespace sunlapse
