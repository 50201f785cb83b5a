// `sunlapse render` end to end on a tiny hand-made scene and pack, and each
// error it promises a clear message for.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "mini_gltf.h"
#include "mode_packs.h"
#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/gl_context.h"
#include "sunlapse/image.h"
#include "sunlapse/pack.h"
#include "sunlapse/pack_writer.h"
#include "sunlapse/weights.h"
#include "test_support.h"
#include "tiny_scene.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

class RenderCliGLTest : public ::testing::Test {
  protected:
    void SetUp() override {
        try {
            gl::HeadlessContext probe;
        } catch (const Error& e) {
            SUNLAPSE_NO_GL(e.what());
        }
        dir = test::scratch_dir();
        scene = dir / "scene.gltf";
        test::write_tiny_scene(scene);
        pack = dir / "scene.pack.exr";
        write_pack(pack, test::tiny_pack(32, 24, 3, scene));
    }
    std::string q(const fs::path& p) const { return "'" + p.string() + "'"; }
    fs::path dir, scene, pack;
};

// run_cli with VAR=value set for the child (to take EGL or GL away from it).
test::RunResult run_cli_env(const std::string& assignment, const std::string& args) {
    const std::string command = assignment + " '" + SUNLAPSE_CLI + "' " + args + " 2>&1";
    test::RunResult result;
    FILE* pipe = ::popen(command.c_str(), "r");
    if (!pipe) return result;
    char buffer[4096];
    while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe))
        result.output.append(buffer, n);
    const int status = ::pclose(pipe);
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return result;
}

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

TEST_F(RenderCliGLTest, RendersExrAndPng) {
    const auto exr = run_cli("render " + q(pack) + " --minute 700 -o " + q(dir / "out.exr"));
    ASSERT_EQ(exr.exit_code, 0) << exr.output;
    // The pack's own scene: its hash matches, so no warning.
    EXPECT_FALSE(contains(exr.output, "warning")) << exr.output;
    const Image linear = read_image(dir / "out.exr");
    EXPECT_EQ(linear.width, 32);
    EXPECT_EQ(linear.height, 24);
    float lo = 1e30f, hi = 0;
    for (float v : linear.pixels) lo = std::min(lo, v), hi = std::max(hi, v);
    EXPECT_GT(lo, 0.0f);    // sky and mean light reach every pixel
    EXPECT_GT(hi, 100.0f);  // the sunlit floor: ~E/pi * 0.7
    const auto png =
        run_cli("render " + q(pack) + " --time 11:40 --size 64x48 -o " + q(dir / "out.png"));
    ASSERT_EQ(png.exit_code, 0) << png.output;
    const Image display = read_image(dir / "out.png");
    EXPECT_EQ(display.width, 64);
    float dlo = 1, dhi = 0;
    for (float v : display.pixels) dlo = std::min(dlo, v), dhi = std::max(dhi, v);
    // Measured 0.16 to 0.91 (2026-12-14), its darkest and brightest values.
    // 0.2 of the display range (51 of 255 steps) is far
    // above a flat or black PNG (< 1/255) and below the measured 0.74.
    EXPECT_GT(dhi - dlo, 0.2f) << "the PNG is flat";
}

// A still on a terminal shows a bar over its direct-light passes (a large,
// heavily supersampled still takes minutes on llvmpipe); in a log it stays
// the one "wrote" line. util-linux's script(1) gives the child a terminal.
// An object added far from the scene changes none of its pixels. From the
// box around all geometry, 100 km below the floor put the near plane 20 m
// out (a black frame), and 600 m away a 2048 shadow map spread over the
// distance washed the box's shadow out. Exactly equal: the object is
// behind the floor and outside the shadow map, so no pixel's inputs change.
TEST_F(RenderCliGLTest, AnObjectAddedFarAwayChangesNothingInTheScene) {
    const std::string teapot = (test::source_root() / "scenes" / "teapot.glb").string();
    const auto render = [&](const std::string& add, const std::string& name) {
        const auto r = run_cli("render " + q(pack) + " --minute 720 --only direct " + add + " -o " +
                               q(dir / name));
        EXPECT_EQ(r.exit_code, 0) << r.output;
        return read_image(dir / name);
    };
    const Image alone = render("", "alone.exr");
    for (const char* where : {"0,-100000,0", "0,0,-600", "0,0,-60000"}) {
        const Image with = render("--add '" + teapot + "@" + where + ",1'", "far.exr");
        ASSERT_TRUE(with.same_size(alone));
        float worst = 0;
        for (std::size_t i = 0; i < alone.pixels.size(); ++i)
            worst = std::max(worst, std::abs(with.pixels[i] - alone.pixels[i]));
        EXPECT_EQ(worst, 0.0f) << "teapot at " << where;
    }
}

TEST_F(RenderCliGLTest, AStillOnATerminalShowsItsPasses) {
    if (!test::have_program("script"))
        GTEST_SKIP() << "script(1) is not installed (Debian: util-linux)";
    const std::string args =
        "render " + q(pack) + " --minute 700 --jitter-passes 4 -o " + q(dir / "still.exr");
    const test::RunResult tty = test::run_command("script -qfec \"'" + std::string(SUNLAPSE_CLI) +
                                                  "' " + args + "\" /dev/null");
    ASSERT_EQ(tty.exit_code, 0) << tty.output;
    EXPECT_TRUE(contains(tty.output, "render (direct-light passes) [")) << tty.output;
    EXPECT_TRUE(contains(tty.output, "] 4/4")) << tty.output;
    const test::RunResult log = run_cli(args);
    ASSERT_EQ(log.exit_code, 0) << log.output;
    EXPECT_FALSE(contains(log.output, "direct-light passes")) << log.output;
}

TEST_F(RenderCliGLTest, OnlySelectsTerms) {
    ASSERT_EQ(run_cli("render " + q(pack) + " --minute 700 --only sky -o " + q(dir / "sky.exr"))
                  .exit_code,
              0);
    const Image sky = read_image(dir / "sky.exr");
    // The pack's sky is 1.5 everywhere (tiny_pack), so --only sky is 1.5 s(700)
    // at every pixel and channel, s(t) from its sun table. 1e-3: the sky is
    // stored in half (1.5 is exact) and s(t) interpolated in float; a dropped
    // s(t) is 0.008 off (1.5 x (1 - 0.9948)), a missing sky 1.5.
    const float expected = 1.5f * sun_at(test::tiny_pack(32, 24, 3, scene), 700).sky_scale;
    EXPECT_NEAR(sky.at(5, 5, 0), expected, 1e-3);
    EXPECT_NEAR(sky.at(20, 15, 2), expected, 1e-3);
    const auto bad =
        run_cli("render " + q(pack) + " --minute 700 --only sun -o " + q(dir / "x.exr"));
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_TRUE(contains(bad.output, "'sun' is not a term")) << bad.output;
}

TEST_F(RenderCliGLTest, TimelapseWritesNumberedFramesAndVideo) {
    // Into a folder that does not exist yet, as scripts/demo.sh does.
    const fs::path lapse = dir / "lapse";
    const auto r =
        run_cli("render " + q(pack) + " --timelapse 600:700:50 -o " + q(lapse / "day.png"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    for (int i = 0; i < 3; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "day_%04d.png", i);
        EXPECT_TRUE(fs::exists(lapse / name)) << name;
    }
    EXPECT_FALSE(fs::exists(lapse / "day_0003.png"));
    // Progress as the frames are written (plain lines: not a terminal), then
    // one line naming the first and last, not one per frame.
    EXPECT_TRUE(contains(r.output, "render: 1/3, ")) << r.output;
    EXPECT_TRUE(contains(r.output, "render: 3/3, ")) << r.output;
    EXPECT_TRUE(contains(r.output, "wrote 3 frames: " + (lapse / "day_0000.png").string() +
                                       " ... " + (lapse / "day_0002.png").string()))
        << r.output;
    EXPECT_FALSE(contains(r.output, "wrote " + (lapse / "day_0001.png").string())) << r.output;
    if (test::have_program("ffmpeg")) {
        EXPECT_TRUE(fs::exists(lapse / "day.mp4")) << r.output;
        EXPECT_GT(fs::file_size(lapse / "day.mp4"), 100u);
    }
}

// ffmpeg reads every numbered frame there is: a shorter time-lapse into the
// folder of a longer one put the longer one's last frames into its video.
TEST_F(RenderCliGLTest, ATimelapsesVideoHoldsOnlyItsOwnFrames) {
    if (!test::have_program("ffmpeg") || !test::have_program("ffprobe"))
        GTEST_SKIP() << "ffmpeg is not on PATH (Debian package ffmpeg)";
    const fs::path lapse = dir / "lapse";
    auto r = run_cli("render " + q(pack) + " --timelapse 600:750:50 -o " + q(lapse / "day.png"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = run_cli("render " + q(pack) + " --timelapse 600:650:50 -o " + q(lapse / "day.png"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    ASSERT_TRUE(fs::exists(lapse / "day_0003.png"));  // the first run's, left as they were
    const auto frames = test::run_command(
        "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
        "stream=nb_read_frames -of csv=p=0 " +
        q(lapse / "day.mp4"));
    ASSERT_EQ(frames.exit_code, 0) << frames.output;
    EXPECT_EQ(frames.output, "2\n");
}

// ffmpeg's complaint, however many lines, is told in one.
TEST_F(RenderCliGLTest, AnFfmpegThatFailsIsOneLine) {
    const fs::path bin = dir / "bin";
    fs::create_directories(bin);
    std::ofstream(bin / "ffmpeg") << "#!/bin/sh\necho 'Unknown encoder libx264'\necho 'second "
                                     "line'\necho\nexit 1\n";
    fs::permissions(bin / "ffmpeg", fs::perms::owner_all);
    const fs::path lapse = dir / "lapse";
    const auto r =
        run_cli_env("PATH='" + bin.string() + ":'\"$PATH\"",
                    "render " + q(pack) + " --timelapse 600:650:50 -o " + q(lapse / "day.png"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.output, "sunlapse: error: ffmpeg could not encode " +
                                       (lapse / "day.mp4").string() +
                                       ": Unknown encoder libx264 | second line\n"))
        << r.output;
    EXPECT_TRUE(fs::exists(lapse / "day_0001.png"));  // the frames are kept
    EXPECT_FALSE(fs::exists(lapse / "day.mp4"));
}

// The video's place is checked before any frame is drawn.
TEST_F(RenderCliGLTest, ATimelapseWhoseVideoCannotBeWrittenDrawsNothing) {
    const fs::path lapse = dir / "lapse";
    fs::create_directories(lapse / "day.mp4");
    const auto r =
        run_cli("render " + q(pack) + " --timelapse 600:700:50 -o " + q(lapse / "day.png"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.output, "sunlapse: error: -o (its video) " + (lapse / "day.mp4").string() +
                            ": is a folder, not a file\n");
    EXPECT_FALSE(fs::exists(lapse / "day_0000.png"));
}

// 12000 x 3 supersampling is past any GL's largest texture (16384 on
// llvmpipe, 32768 on NVIDIA's), refused before anything is allocated.
TEST_F(RenderCliGLTest, AFrameLargerThanTheGlTakesIsNamedWithWhatWouldFit) {
    const auto r =
        run_cli("render " + q(pack) + " --minute 700 --size 12000x9000 -o " + q(dir / "huge.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.output,
                         "sunlapse: error: the frame 12000x9000 at supersampling 3 (36000x27000) "
                         "is larger than this GL's largest texture"))
        << r.output;
    EXPECT_TRUE(contains(r.output, "lower --size or --supersampling")) << r.output;
    EXPECT_FALSE(fs::exists(dir / "huge.exr"));
}

// A time-lapse is exposed for its brightest minute, whichever lies in its
// middle: here 05:00 and 08:40 lie before the pack's frames (09:00 to 15:00,
// black), and 12:20 sets the exposure as it does when rendered alone. The
// still (its own brightest minute, drawn once for its exposure and its
// pixels) is the time-lapse's frame of that minute exactly; its .PNG in
// capitals is a PNG all the same.
TEST_F(RenderCliGLTest, ATimelapseIsExposedForItsBrightestMinuteAndNamesTheBlackOnes) {
    const auto exposure_of = [](const std::string& output) {
        const auto at = output.find("exposure ");
        return at == std::string::npos ? std::string("(none)")
                                       : output.substr(at, output.find(',', at) - at);
    };
    const auto alone = run_cli("render " + q(pack) + " --minute 740 -o " + q(dir / "alone.PNG"));
    ASSERT_EQ(alone.exit_code, 0) << alone.output;
    const auto lapse =
        run_cli("render " + q(pack) + " --timelapse 300:740:220 -o " + q(dir / "l" / "d.png"));
    ASSERT_EQ(lapse.exit_code, 0) << lapse.output;
    EXPECT_EQ(exposure_of(lapse.output), exposure_of(alone.output)) << lapse.output;
    EXPECT_NE(exposure_of(alone.output), "exposure 1") << alone.output;
    EXPECT_EQ(read_image(dir / "alone.PNG").pixels, read_image(dir / "l" / "d_0002.png").pixels);
    EXPECT_TRUE(contains(lapse.output,
                         "sunlapse: warning: 2 of the 3 minutes (first 05:00) lie outside the "
                         "pack's frames, 09:00 to 15:00: no sun, sky or indirect light there, "
                         "drawn black"))
        << lapse.output;
}

TEST_F(RenderCliGLTest, MissingPack) {
    const auto r =
        run_cli("render " + q(dir / "nope.pack.exr") + " --minute 700 -o " + q(dir / "o.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.output, "nope.pack.exr")) << r.output;
    EXPECT_FALSE(fs::exists(dir / "o.exr"));
}

// The scene is the pack's when --scene is not given: moved away, or never
// named, the message says what to pass.
TEST_F(RenderCliGLTest, APackWhoseSceneIsGoneOrUnnamedAsksForScene) {
    fs::rename(scene, dir / "moved.gltf");
    auto r = run_cli("render " + q(pack) + " --minute 700 -o " + q(dir / "o.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.output, "sunlapse: error: " + pack.string() + ": its scene " + scene.string() +
                            " is missing; pass --scene S.glb\n");
    r = run_cli("render " + q(pack) + " --scene " + q(dir / "moved.gltf") + " --minute 700 -o " +
                q(dir / "o.exr"));
    EXPECT_EQ(r.exit_code, 0) << r.output;

    Pack unnamed = read_pack(pack);
    unnamed.scene.clear();
    unnamed.scene_hash.clear();
    const fs::path unnamed_path = dir / "unnamed.pack.exr";
    write_pack(unnamed_path, unnamed);
    r = run_cli("render " + q(unnamed_path) + " --minute 700 -o " + q(dir / "u.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.output, "sunlapse: error: " + unnamed_path.string() +
                            ": the pack names no scene; pass --scene S.glb\n");
    EXPECT_FALSE(fs::exists(dir / "u.exr"));
}

// view's own option checks, before any window (so no display is needed).
TEST_F(RenderCliGLTest, TheViewersOptionsAreOneLineEachBeforeAnyWindow) {
    const std::string shot = " --screenshot " + q(dir / "s.png");
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"--minute 700 --time 12:00", "give --minute or --time, not both"},
        {"--screenshot-after -1" + shot, "--screenshot-after must be 0 or more frames"},
        {"--screenshot-after 3", "--screenshot-after needs --screenshot FILE.png"},
        {"--speed 0", "--speed must be positive (m/s)"},
        {"--scripted-input w@5 --screenshot-after 3" + shot,
         "--scripted-input has 5 frames: --screenshot-after must be more, or the script is cut "
         "short"},
        {"--minute 1440",
         "--minute: must be a number from 0 to 1439, got '1440' (see 'sunlapse "
         "view --help')"},
    };
    for (const auto& [args, expected] : cases) {
        SCOPED_TRACE(args);
        const auto r = run_cli("view " + q(pack) + " " + args);
        EXPECT_EQ(r.exit_code, 2);
        EXPECT_EQ(r.output, "sunlapse: error: " + expected + "\n");
    }
    EXPECT_FALSE(fs::exists(dir / "s.png"));
}

TEST_F(RenderCliGLTest, CorruptPack) {
    std::ofstream(dir / "bad.pack.exr") << "not an exr at all";
    const auto r =
        run_cli("render " + q(dir / "bad.pack.exr") + " --minute 700 -o " + q(dir / "o.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.output, "bad.pack.exr")) << r.output;
    EXPECT_FALSE(contains(r.output, "internal error")) << r.output;
}

TEST_F(RenderCliGLTest, SceneWithoutThePacksCamera) {
    test::TinySceneOptions other;
    other.camera_name = "Overview";
    test::write_tiny_scene(dir / "other.gltf", other);
    const auto r = run_cli("render " + q(pack) + " --scene " + q(dir / "other.gltf") +
                           " --minute 700 -o " + q(dir / "o.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.output, "has no camera 'Camera'")) << r.output;
    EXPECT_TRUE(contains(r.output, "'Overview'")) << r.output;
}

TEST_F(RenderCliGLTest, ChangedSceneRendersWithAWarning) {
    test::TinySceneOptions no_box;
    no_box.with_box = false;
    test::write_tiny_scene(dir / "changed.gltf", no_box);
    const auto r = run_cli("render " + q(pack) + " --scene " + q(dir / "changed.gltf") +
                           " --minute 700 -o " + q(dir / "o.exr"));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(contains(r.output, "warning: scene")) << r.output;
    EXPECT_TRUE(contains(r.output, "not the file the pack was baked from")) << r.output;
}

TEST_F(RenderCliGLTest, SizeOfAnotherAspect) {
    const auto r =
        run_cli("render " + q(pack) + " --minute 700 --size 64x64 -o " + q(dir / "o.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.output, "does not keep the pack's aspect (32x24)")) << r.output;
    const auto bad =
        run_cli("render " + q(pack) + " --minute 700 --size 64by48 -o " + q(dir / "o.exr"));
    EXPECT_TRUE(contains(bad.output, "expected WxH")) << bad.output;
}

TEST_F(RenderCliGLTest, MinuteOutsideTheDay) {
    const auto r = run_cli("render " + q(pack) + " --minute 1440 -o " + q(dir / "o.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.output, "--minute: must be a number from 0 to 1439, got '1440'"))
        << r.output;
    const auto t = run_cli("render " + q(pack) + " --time 24:10 -o " + q(dir / "o.exr"));
    EXPECT_EQ(t.exit_code, 2);
    EXPECT_TRUE(contains(t.output, "--time '24:10': expected HH:MM")) << t.output;
    const auto neither = run_cli("render " + q(pack) + " -o " + q(dir / "o.exr"));
    EXPECT_TRUE(contains(neither.output, "exactly one of --minute")) << neither.output;
}

// Anti-aliasing outside what the renderer draws: CLI11's usage line, naming
// the option, before any GL, and no output.
TEST_F(RenderCliGLTest, SupersamplingAndJitterPassesOutsideTheirValues) {
    for (const char* extra :
         {"--supersampling 0", "--supersampling 9", "--jitter-passes 3", "--jitter-passes 16"}) {
        const auto r =
            run_cli("render " + q(pack) + " --minute 700 " + extra + " -o " + q(dir / "aa.exr"));
        EXPECT_EQ(r.exit_code, 2) << extra << ": " << r.output;
        const std::string option = std::string(extra).substr(0, std::string(extra).find(' '));
        EXPECT_TRUE(contains(r.output, option)) << extra << ": " << r.output;
        EXPECT_FALSE(fs::exists(dir / "aa.exr")) << extra;
    }
}

TEST_F(RenderCliGLTest, BadAddSyntax) {
    const auto r = run_cli("render " + q(pack) + " --minute 700 --add " +
                           q(scene.string() + "@1,2") + " -o " + q(dir / "o.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.output, "2 numbers after '@'")) << r.output;
    const auto missing =
        run_cli("render " + q(pack) + " --minute 700 --add " +
                q((dir / "nothing.glb").string() + "@0,0,0") + " -o " + q(dir / "o.exr"));
    EXPECT_EQ(missing.exit_code, 2);
    EXPECT_TRUE(contains(missing.output, "nothing.glb")) << missing.output;
}

TEST_F(RenderCliGLTest, AddedObjectShowsUp) {
    test::TinySceneOptions box_only;
    box_only.floor_half_m = 0.01f;  // a negligible floor: the object is the box
    test::write_tiny_scene(dir / "object.gltf", box_only);
    ASSERT_EQ(run_cli("render " + q(pack) + " --minute 720 --only direct -o " + q(dir / "a.exr"))
                  .exit_code,
              0);
    const auto r =
        run_cli("render " + q(pack) + " --minute 720 --only direct --add " +
                q((dir / "object.gltf").string() + "@3,0,0") + " -o " + q(dir / "b.exr"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Image a = read_image(dir / "a.exr"), b = read_image(dir / "b.exr");
    int changed = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i)
        changed += std::abs(a.pixels[i] - b.pixels[i]) > 1.0f;
    // The added box's light and shadow: measured 72 of the 2304 channel
    // values change by more than 1 W/m^2/sr (up to 144; 2026-12-14), where
    // float rounding moves none by 1e-3 and a box not drawn moves none. 10 is
    // what a box a few pixels across changes at the least.
    EXPECT_GT(changed, 10);
}

TEST_F(RenderCliGLTest, OutputMustBeExrOrPng) {
    const auto r = run_cli("render " + q(pack) + " --minute 700 -o " + q(dir / "o.jpg"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.output, "expected a .exr (linear) or .png")) << r.output;
}

TEST_F(RenderCliGLTest, OutputNeverReplacesThePackOrTheScene) {
    const std::string before = read_text_file(scene);
    const auto over_pack = run_cli("render " + q(pack) + " --minute 700 -o " + q(pack));
    EXPECT_EQ(over_pack.exit_code, 2);
    EXPECT_EQ(over_pack.output, "sunlapse: error: -o " + pack.string() +
                                    ": is the input pack; write the output elsewhere\n");
    EXPECT_NO_THROW(read_pack(pack));
    const auto over_scene =
        run_cli("render " + q(pack) + " --scene " + q(scene) + " --minute 700 -o " + q(scene));
    EXPECT_EQ(over_scene.exit_code, 2);
    EXPECT_TRUE(contains(over_scene.output, "is the scene; write the output elsewhere"))
        << over_scene.output;
    EXPECT_EQ(read_text_file(scene), before);
}

TEST_F(RenderCliGLTest, ExposureMustBeFinite) {
    // 0 is no exposure at all (a black image); it was refused only after
    // the GL started, in other words than these.
    for (const std::string exposure : {"inf", "0"}) {
        const auto r = run_cli("render " + q(pack) + " --minute 700 --exposure " + exposure +
                               " -o " + q(dir / "o.png"));
        EXPECT_EQ(r.exit_code, 2) << exposure;
        EXPECT_TRUE(contains(r.output,
                             "--exposure: must be a number above 0 and at most 1e+30, "
                             "got '" +
                                 exposure + "'"))
            << r.output;
        EXPECT_FALSE(fs::exists(dir / "o.png"));
    }
}

// Each of these used to reach the GL, or past it: one line naming the
// option, before any folder or frame is made.
TEST_F(RenderCliGLTest, OptionValuesAreRefusedBeforeTheGl) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        // strtod and CLI11 read hexadecimal: minute 16.
        {"--minute 0x10", "--minute: must be a number from 0 to 1439, got '0x10'"},
        {"--minute ' 5'", "--minute: must be a number from 0 to 1439, got ' 5'"},
        {"--time '12: 5'", "--time '12: 5': expected HH:MM between 00:00 and 23:59"},
        {"--time +9:05", "--time '+9:05': expected HH:MM between 00:00 and 23:59"},
        {"--minute 700 --shadow-map 0",
         "--shadow-map: must be a whole number from 16 to 16384, got '0'"},
        {"--minute 700 --shadow-filter soft",
         "--shadow-filter 'soft': expected hardware, pcf or pcss"},
        {"--minute 700 --yaw nan", "--yaw: must be a finite number, got 'nan'"},
        // FROM + i STEP never passes TO: it looped until memory ran out.
        {"--timelapse 360:1200:1e-300",
         "--timelapse '360:1200:1e-300': 8.4e+302 frames, more than 100000; STEP must be at "
         "least 0.00840008 minutes"},
    };
    for (const auto& [args, expected] : cases) {
        SCOPED_TRACE(args);
        const fs::path out = dir / "refused" / "o.png";
        const auto r = run_cli("render " + q(pack) + " " + args + " -o " + q(out));
        EXPECT_EQ(r.exit_code, 2);
        EXPECT_TRUE(contains(r.output, "sunlapse: error: " + expected)) << r.output;
        EXPECT_FALSE(fs::exists(dir / "refused"));
    }
}

// A time-lapse's numbered frames are outputs too: a pack named like one of
// them was overwritten by that frame.
TEST_F(RenderCliGLTest, ATimelapseFrameNeverReplacesThePack) {
    const fs::path named_like_a_frame = dir / "d_0001.exr";
    fs::copy_file(pack, named_like_a_frame);
    const auto r = run_cli("render " + q(named_like_a_frame) + " --timelapse 600:700:50 -o " +
                           q(dir / "d.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.output, "sunlapse: error: -o (its frame 1) " + named_like_a_frame.string() +
                            ": is the input pack; write the output elsewhere\n");
    EXPECT_NO_THROW(read_pack(named_like_a_frame));
    EXPECT_FALSE(fs::exists(dir / "d_0000.exr"));
}

// The view's screenshot is an output like render's -o: it wrote a PNG over
// the pack it was viewing. Checked before any window opens, so no display
// is needed here.
TEST_F(RenderCliGLTest, TheViewersScreenshotNeverReplacesThePackAndIsAPng) {
    const auto over_pack =
        run_cli("view " + q(pack) + " --screenshot-after 2 --screenshot " + q(pack));
    EXPECT_EQ(over_pack.exit_code, 2);
    EXPECT_EQ(over_pack.output,
              "sunlapse: error: --screenshot " + pack.string() + ": must be a .png file\n");
    EXPECT_NO_THROW(read_pack(pack));
    // A pack under a .png name passes that, and is still the input.
    const fs::path png_pack = dir / "pack.png";
    fs::copy_file(pack, png_pack);
    const auto over_png_pack =
        run_cli("view " + q(png_pack) + " --screenshot-after 2 --screenshot " + q(png_pack));
    EXPECT_EQ(over_png_pack.exit_code, 2);
    EXPECT_EQ(over_png_pack.output, "sunlapse: error: --screenshot " + png_pack.string() +
                                        ": is the input pack; write the output elsewhere\n");
    EXPECT_NO_THROW(read_pack(png_pack));
    // It wrote PNG bytes under any name.
    const auto jpeg =
        run_cli("view " + q(pack) + " --screenshot-after 2 --screenshot " + q(dir / "s.jpg"));
    EXPECT_EQ(jpeg.exit_code, 2);
    EXPECT_EQ(jpeg.output, "sunlapse: error: --screenshot " + (dir / "s.jpg").string() +
                               ": must be a .png file\n");
    const auto black = run_cli("view " + q(pack) + " --exposure 0");
    EXPECT_EQ(black.exit_code, 2);
    EXPECT_TRUE(
        contains(black.output, "--exposure: must be a number above 0 and at most 1e+30, got '0'"))
        << black.output;
}

TEST_F(RenderCliGLTest, NoEglSaysSo) {
    // glvnd finds no vendor library: EGL exists but offers no display.
    const auto r = run_cli("render " + q(pack) + " --minute 700 -o " + q(dir / "o.exr"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    // Into folders that do not exist yet: made before the GL starts, and
    // removed again when it cannot (they were left empty).
    const fs::path out = dir / "new" / "deeper" / "n.exr";
    const auto none = run_cli_env("__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json",
                                  "render " + q(pack) + " --minute 700 -o " + q(out));
    EXPECT_EQ(none.exit_code, 2);
    EXPECT_TRUE(contains(none.output, "error: no EGL")) << none.output;
    EXPECT_FALSE(fs::exists(dir / "new"));
}

TEST_F(RenderCliGLTest, NoGl45SaysWhatWasFound) {
    const auto old = run_cli_env("MESA_GL_VERSION_OVERRIDE=3.3",
                                 "render " + q(pack) + " --minute 700 -o " + q(dir / "n.exr"));
    EXPECT_EQ(old.exit_code, 2);
    EXPECT_TRUE(contains(old.output, "OpenGL 4.5 core")) << old.output;
    EXPECT_TRUE(contains(old.output, "3.3")) << old.output;
}

// ---- Cubemap and atlas packs: the camera words (docs/runtime-modes.md) ----

class RenderModesCliGLTest : public RenderCliGLTest {
  protected:
    void SetUp() override {
        RenderCliGLTest::SetUp();
        if (IsSkipped()) return;
        // The tiny scene's camera is 10 m above the origin looking down.
        cube = dir / "cube.pack.exr";
        write_pack(cube, test::banded_mode_pack("cubemap", 8, 48, scene));
        atlas_scene = dir / "atlas.gltf";
        test::write_atlas_gltf(atlas_scene, test::atlas_test_quads(), "Camera", {0, 1.5f, 4},
                               {0, 0.5f, 0});
        atlas = dir / "atlas.pack.exr";
        write_pack(atlas, test::banded_mode_pack("atlas", 16, 8, atlas_scene));
    }
    test::RunResult render(const fs::path& p, const std::string& words, const std::string& out) {
        return run_cli("render " + q(p) + " --minute 700 --only indirect " + words + " -o " +
                       q(dir / out));
    }
    fs::path cube, atlas, atlas_scene;
};

TEST_F(RenderModesCliGLTest, CubemapTurnsWithYawAndPitch) {
    // Down is the -Y face (mean 1 + 3 = 4), up +Y (3), east +X (1): the
    // strip's faces are 8 rows each of the pack's 6 bands.
    struct Look {
        std::string words;
        float expected;
    };
    for (const Look& l : {Look{"--pitch -90", 4.0f}, Look{"--pitch 90", 3.0f},
                          Look{"--yaw 90 --pitch 0 --yfov 40", 1.0f},
                          Look{"--yaw 180 --pitch 0 --size 20x10", 5.0f}}) {
        const auto r = render(cube, l.words, "cube.exr");
        ASSERT_EQ(r.exit_code, 0) << l.words << "\n" << r.output;
        const Image img = read_image(dir / "cube.exr");
        // The face values are integers, exact in half, and the face centre's
        // lookup is one texel: float rounding only (~1e-6); the wrong face
        // is at least 1 off.
        EXPECT_NEAR(img.at(img.width / 2, img.height / 2, 0), l.expected, 1e-3) << l.words;
    }
    // Default: the named camera's view (straight down) at one face's size.
    ASSERT_EQ(render(cube, "", "default.exr").exit_code, 0);
    const Image d = read_image(dir / "default.exr");
    EXPECT_EQ(d.width, 8);
    EXPECT_EQ(d.height, 8);
    EXPECT_NEAR(d.at(4, 4, 0), 4.0f, 1e-3);
}

TEST_F(RenderModesCliGLTest, CubemapRefusesToMove) {
    const auto moved = render(cube, "--eye 0,10,1", "o.exr");
    EXPECT_EQ(moved.exit_code, 2);
    EXPECT_TRUE(contains(moved.output, "may turn there but not move")) << moved.output;
    const auto turned = render(cube, "--eye 0,10,0 --target 5,10,0", "o.exr");
    EXPECT_EQ(turned.exit_code, 0) << turned.output;
}

TEST_F(RenderModesCliGLTest, AtlasMovesFreely) {
    ASSERT_EQ(render(atlas, "--size 40x30", "a.exr").exit_code, 0);
    const auto r =
        render(atlas, "--eye 1.5,0.5,1.5 --target -1,0.5,-2 --yfov 70 --size 40x30", "b.exr");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Image a = read_image(dir / "a.exr"), b = read_image(dir / "b.exr");
    EXPECT_EQ(a.width, 40);
    int changed = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i)
        changed += std::abs(a.pixels[i] - b.pixels[i]) > 0.05f;
    // Another eye sees the charts elsewhere on screen: most values change
    // (measured 2698 of 3600 by more than 0.05, 1854 by more than 0.5;
    // 2026-12-14). A band differs from the next by 1 (mode_packs.h), so 0.05
    // counts only what moved; a quarter is far above an eye that was ignored
    // (none) and below the measured three quarters with room.
    EXPECT_GT(changed, int(a.pixels.size()) / 4);
}

TEST_F(RenderModesCliGLTest, AtlasSceneWithoutLightmapUvsIsRefused) {
    std::vector<test::AtlasQuad> quads = test::atlas_test_quads();
    quads[0].has_uv1 = false;
    test::write_atlas_gltf(dir / "plain.gltf", quads, "Camera", {0, 1.5f, 4}, {0, 0.5f, 0});
    const auto r = render(atlas, "--scene " + q(dir / "plain.gltf"), "o.exr");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.output, "plain.gltf: mesh 'Floor' has no TEXCOORD_1")) << r.output;
}

TEST_F(RenderModesCliGLTest, BadCameraWordsAreOneLineEach) {
    struct Bad {
        fs::path pack;
        std::string words, message;
    };
    const std::vector<Bad> cases = {
        {pack, "--yaw 10", "need a cubemap or atlas pack"},
        {pack, "--eye 0,10,0", "is a screen-mode pack"},
        {atlas, "--eye 1,2", "--eye '1,2': expected X,Y,Z"},
        {atlas, "--target 1,x,2", "--target '1,x,2': expected X,Y,Z"},
        {atlas, "--eye 0,1,2 --target 0,1,2", "--target is the eye"},
        {atlas, "--target 0,0,0 --yaw 10", "give --target or --yaw/--pitch"},
        {atlas, "--pitch 95", "--pitch 95: expected -90 to 90"},
        {atlas, "--yfov 180", "--yfov 180: expected more than 0 and less than 180"},
        {atlas, "--yfov 0", "--yfov 0: expected more than 0"},
        {cube, "--size 16x0", "expected WxH"},
    };
    for (const Bad& b : cases) {
        const auto r = render(b.pack, b.words, "bad.exr");
        EXPECT_EQ(r.exit_code, 2) << b.words << "\n" << r.output;
        EXPECT_TRUE(contains(r.output, b.message)) << b.words << "\n" << r.output;
        EXPECT_FALSE(fs::exists(dir / "bad.exr")) << b.words;
    }
    // A value CLI11 cannot read is its own one-line usage error.
    const auto nan = render(atlas, "--yaw north", "bad.exr");
    EXPECT_NE(nan.exit_code, 0);
    EXPECT_TRUE(contains(nan.output, "--yaw")) << nan.output;
}

}  // namespace
}  // namespace sunlapse
