// bake_scripts/blender_reference.py: one Cycles render of a manifest frame's
// sun + sky at s(t), full GI, through the manifest's camera or a given one,
// optionally with --add objects (docs/runtime.md, "Reference renders").
// Tiny: the demo hall at 32x24, 4 samples; every render takes under a second
// after Blender's start-up.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "bake_fixture.h"
#include "sunlapse/image.h"
#include "sunlapse/manifest.h"

namespace sunlapse {
namespace {

using test::quoted;

// Mean absolute difference over pixels and RGB.
double mean_abs_difference(const Image& a, const Image& b) {
    double sum = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            for (int c = 0; c < 3; ++c) sum += std::abs(a.at(x, y, c) - b.at(x, y, c));
    return sum / (3.0 * a.width * a.height);
}

double mean_of(const Image& a) {
    double sum = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            for (int c = 0; c < 3; ++c) sum += a.at(x, y, c);
    return sum / (3.0 * a.width * a.height);
}

class ReferenceRender : public ::testing::Test {
  protected:
    void SetUp() override {
        if (!test::have_program("blender"))
            GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
        dir_ = test::scratch_dir();
        test::TinySpec spec;
        spec.first_minute = spec.last_minute = 600;  // one frame, 10:00, sun up
        spec.width = 32, spec.height = 24, spec.samples = 4, spec.bounces = 2;
        const auto path = test::write_tiny_spec(dir_, spec);
        const test::RunResult plan = test::run_cli("plan " + quoted(path) + " -o " + quoted(dir_));
        ASSERT_EQ(plan.exit_code, 0) << plan.output;
        manifest_ = dir_ / "manifest.json";
    }
    test::RunResult reference(const std::string& args, const std::filesystem::path& out) {
        return test::run_command(
            "blender -b --factory-startup -noaudio -P " +
            quoted(test::source_root() / "bake_scripts" / "blender_reference.py") +
            " -- --manifest " + quoted(manifest_) + " --out " + quoted(out) + " --threads 2 " +
            args);
    }
    // The one error line, or "" when there is none.
    static std::string error_line(const std::string& output) {
        const std::string tag = "blender_reference: error: ";
        const auto at = output.find(tag);
        if (at == std::string::npos) return "";
        return output.substr(at, output.find('\n', at) - at);
    }
    std::filesystem::path dir_, manifest_;
};

TEST_F(ReferenceRender, RendersTheFrameAtItsSizeAndAGivenCameraMovesIt) {
    const auto base = dir_ / "base.exr", same = dir_ / "same.exr", turned = dir_ / "turned.exr",
               big = dir_ / "big.exr";
    const test::RunResult r0 = reference("--frame 0", base);
    ASSERT_EQ(r0.exit_code, 0) << r0.output;
    // The manifest's ViewCamera (scenes/hall.glb: at (0, 3, -5.6), looking
    // along (0, -sin 20 deg, cos 20 deg)) given as --eye/--target: the same view.
    const test::RunResult r1 =
        reference("--frame 0 --eye 0,3,-5.6 --target 0,2.657980,-4.660308", same);
    ASSERT_EQ(r1.exit_code, 0) << r1.output;
    // Turned 17 deg to the east (target 0.3 m to +X at 1 m).
    const test::RunResult r2 =
        reference("--frame 0 --eye 0,3,-5.6 --target 0.3,2.657980,-4.660308", turned);
    ASSERT_EQ(r2.exit_code, 0) << r2.output;
    const test::RunResult r3 = reference("--frame 0 --size 40x20 --samples 2", big);
    ASSERT_EQ(r3.exit_code, 0) << r3.output;

    const Image a = read_image(base), b = read_image(same), c = read_image(turned);
    EXPECT_EQ(a.width, 32);
    EXPECT_EQ(a.height, 24);
    EXPECT_EQ(read_image(big).width, 40);
    EXPECT_EQ(read_image(big).height, 20);
    ASSERT_GT(mean_of(a), 0.0) << "the sunlit hall rendered black";
    // Same camera, same seed, same samples: the same pixels up to the float
    // rounding of a camera matrix built another way (1e-3 of the image mean
    // allows a sample landing a hair apart in a few pixels).
    EXPECT_LE(mean_abs_difference(a, b), 1e-3 * mean_of(a));
    // A view turned by 17 deg moves every edge by ~9 pixels at this size:
    // far more than 10 % of the mean changes.
    EXPECT_GT(mean_abs_difference(a, c), 0.1 * mean_of(a));
}

TEST_F(ReferenceRender, SkyIsAddedAtTheFramesScale) {
    // The same frame as the bake renders it: its gi + s(t) sky, compared in
    // the image mean, where 4-sample noise averages out over 768 pixels.
    const test::RunResult bake = test::run_command(
        "blender -b --factory-startup -noaudio -P " +
        quoted(test::source_root() / "bake_scripts" / "blender_render.py") + " -- --manifest " +
        quoted(manifest_) + " --out " + quoted(dir_) + " --frames 0 --sky --threads 2");
    ASSERT_EQ(bake.exit_code, 0) << bake.output;
    const test::RunResult r = reference("--frame 0 --samples 64", dir_ / "ref.exr");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Manifest m = read_manifest(manifest_);
    const double gi = mean_of(read_image(dir_ / "gi" / "0000.exr"));
    const double sky = mean_of(read_image(dir_ / "sky.exr"));
    const double ref = mean_of(read_image(dir_ / "ref.exr"));
    const double expected = gi + m.frames.at(0).sky_scale * sky;
    ASSERT_GT(m.frames.at(0).sky_scale * sky, 0.05 * expected) << "the sky must matter here";
    // The bake's images are 4-sample renders and the reference 64: their
    // means differ by noise of a few percent at 768 pixels; a missing sky,
    // the sky at scale 1 or a sky counted twice is off by its share (>= 5 %
    // above, and the sky scale at 10:00 is far from 1).
    EXPECT_NEAR(ref, expected, 0.03 * expected) << "gi " << gi << " sky " << sky;
}

TEST_F(ReferenceRender, AddedObjectShowsUpWhereItIsPut) {
    const auto base = dir_ / "base.exr", added = dir_ / "added.exr", mask = dir_ / "mask.exr";
    ASSERT_EQ(reference("--frame 0", base).exit_code, 0);
    // The teapot (0.6 m wide, red: albedo green 0.08, where the floor's is
    // far higher) three times its size, on the hall floor 3.6 m in front of
    // the camera.
    const std::string teapot = (test::source_root() / "scenes" / "teapot.glb").string();
    const test::RunResult r =
        reference("--frame 0 --add " + test::quoted(std::filesystem::path(teapot + "@0,0,-2,3")) +
                      " --object-mask " + test::quoted(mask),
                  added);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Image a = read_image(base), b = read_image(added);
    // Both renders use seed 0, so pixels away from the object keep their
    // noise and change only by the object's shadow and bounced light.
    int changed = 0, changed_in_lower_half = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            if (std::abs(a.at(x, y, 1) - b.at(x, y, 1)) > 0.2 * (a.at(x, y, 1) + 0.01)) {
                ++changed;
                changed_in_lower_half += y >= a.height / 2;
            }
    // Its image is ~5 x 3 pixels of 32x24 plus its shadow (measured 13
    // pixels changed by more than 20 % in green); without it, none.
    EXPECT_GE(changed, 8);
    // 60 (8 % of the 768 pixels, 4-5 times the measured 13): more would mean
    // the object is placed or scaled wrong.
    EXPECT_LE(changed, 60) << "the object changed too much of the image";
    // The floor 3.6 m ahead is below the image's middle (the camera looks
    // 20 deg down; the object's bottom is 40 deg below the horizon).
    EXPECT_GE(changed_in_lower_half, changed * 3 / 4) << changed << " changed";

    // The object's mask: 1 on it, 0 elsewhere (fractions at its edges), and
    // where it is, the image changed (its own pixels, not its shadow).
    const Image m = read_image(mask);
    ASSERT_TRUE(m.same_size(a));
    int on = 0, on_and_changed = 0;
    float largest = 0;
    for (int y = 0; y < m.height; ++y)
        for (int x = 0; x < m.width; ++x) {
            largest = std::max(largest, m.at(x, y, 0));
            if (m.at(x, y, 0) <= 0.5f) continue;
            ++on;
            on_and_changed +=
                std::abs(a.at(x, y, 1) - b.at(x, y, 1)) > 0.2 * (a.at(x, y, 1) + 0.01);
        }
    EXPECT_NEAR(largest, 1.0f, 1e-3f) << "a pixel fully on the object is 1";
    EXPECT_GE(on, 3);
    EXPECT_LE(on, changed) << "the mask is larger than all that the object changed";
    // Most of its pixels changed by over 20 % in green: not all, since its
    // lit side against floor that its own shadow darkens keeps a similar
    // green (measured 7 of 12). Without the object in the mask's place, a
    // mask elsewhere would overlap the changed pixels by chance only.
    EXPECT_GE(on_and_changed, on / 2);
}

TEST_F(ReferenceRender, BadInputIsRefusedWithOneLine) {
    const auto out = dir_ / "never.exr";
    const std::string teapot = (test::source_root() / "scenes" / "teapot.glb").string();
    struct Case {
        std::string args, message;
    };
    const std::vector<Case> cases = {
        {"--frame 0 --add " + test::quoted(std::filesystem::path(teapot + "@1,2")),
         "blender_reference: error: --add '" + teapot +
             "@1,2': 2 numbers after '@'; expected OBJ.glb@X,Y,Z or OBJ.glb@X,Y,Z,SCALE (metres)"},
        {"--frame 0 --add " + test::quoted(std::filesystem::path(teapot + "@1,2,3,0")),
         "blender_reference: error: --add '" + teapot + "@1,2,3,0': the scale must be positive"},
        {"--frame 7",
         "blender_reference: error: " + manifest_.string() + ": no frame with index 7"},
        {"--frame 0 --eye 0,1,2", "blender_reference: error: --eye and --target go together"},
        {"--frame 0 --object-mask m.exr",
         "blender_reference: error: --object-mask needs --add: there is no added object to mask"},
    };
    for (const Case& c : cases) {
        const test::RunResult r = reference(c.args, out);
        EXPECT_NE(r.exit_code, 0) << c.args;
        EXPECT_EQ(error_line(r.output).rfind(c.message, 0), 0u)
            << c.args << "\n  got: " << error_line(r.output) << "\n  want: " << c.message;
        EXPECT_FALSE(std::filesystem::exists(out)) << c.args;
    }
}

}  // namespace
}  // namespace sunlapse
