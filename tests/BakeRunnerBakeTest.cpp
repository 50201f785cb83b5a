// `sunlapse bake` with the real renderers at a tiny size (64x48, 16 samples,
// 4 frames of the demo hall): what every bake must deliver, for Blender and
// POV-Ray alike, and resume, failure and --emit-jobs with a real renderer.
// The same logic against a fake renderer, in seconds: BakeRunnerTest.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "bake_fixture.h"
#include "sunlapse/bake.h"
#include "sunlapse/image.h"
#include "sunlapse/process.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using namespace sunlapse::test;

// 02:00 (night), 07:00, 12:00 and 17:00 local summer time.
TinySpec day_with_a_night_frame(const std::string& renderer) {
    TinySpec spec;
    spec.renderer = renderer;
    spec.first_minute = 120;
    spec.last_minute = 1020;
    spec.step_minutes = 300;
    return spec;
}

class EveryRenderer : public ::testing::TestWithParam<std::string> {
  protected:
    void SetUp() override {
        if (!have_program(GetParam()))
            GTEST_SKIP() << GetParam() << " is not on PATH (Debian package " << GetParam() << ")";
    }
};

TEST_P(EveryRenderer, EveryFrameValidGiAtLeastDirectSkyLitNightBlack) {
    const fs::path dir = scratch_dir();
    const TinySpec spec = day_with_a_night_frame(GetParam());
    const fs::path out = dir / "out";
    const RunResult r =
        run_cli("bake " + quoted(write_tiny_spec(dir, spec)) + " -o " + quoted(out) + " --jobs 2");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto manifest = nlohmann::json::parse(read_text(out / "manifest.json"));
    EXPECT_EQ(manifest["renderer"], GetParam());
    EXPECT_EQ(manifest["renderer_version"].get<std::string>().rfind(
                  GetParam() == "blender" ? "Blender " : "POV-Ray ", 0),
              0u)
        << manifest["renderer_version"];
    ASSERT_EQ(manifest["frames"].size(), 4u);
    for (const auto& frame : manifest["frames"]) {
        const int index = frame["index"];
        SCOPED_TRACE("frame " + std::to_string(index) + " minute " +
                     std::to_string(frame["minute"].get<int>()));
        ASSERT_EQ(frame["direct"], direct_image_path(index));
        ASSERT_EQ(frame["gi"], gi_image_path(index));
        const bool sun_up = frame["sun_irradiance"][1].get<double>() > 0;
        // A night frame is written black without rendering: its time may print as 0.00.
        if (sun_up)
            EXPECT_GT(frame["render_seconds"].get<double>(), 0);
        else
            EXPECT_GE(frame["render_seconds"].get<double>(), 0);
        for (const std::string& image :
             {frame["direct"].get<std::string>(), frame["gi"].get<std::string>()})
            EXPECT_EQ(check_exr(out / image, spec.width, spec.height), "")
                << image;  // present, size, finite
        const Image direct = read_image(out / frame["direct"].get<std::string>());
        const Image gi = read_image(out / frame["gi"].get<std::string>());
        if (index == 0) {
            ASSERT_FALSE(sun_up) << "02:00 must be night for this test";
            // No sun and the sky off: nothing at all may be lit.
            EXPECT_EQ(max_of(direct), 0.0f);
            EXPECT_EQ(max_of(gi), 0.0f);
            continue;
        }
        ASSERT_TRUE(sun_up);
        // GI is the direct light plus bounces, so never darker; in a closed
        // hall with pale walls the bounces add a lot, so strictly brighter.
        EXPECT_GT(mean_of(gi), mean_of(direct));
        EXPECT_GT(mean_of(direct), 0.0);
    }
    ASSERT_EQ(manifest["sky"], "sky.exr");
    const Image sky = read_image(out / "sky.exr");
    EXPECT_EQ(check_exr(out / "sky.exr", spec.width, spec.height), "");
    EXPECT_GT(mean_of(sky), 0.0) << "the sky image must see some sky light";
}

// bounces 0: no light arrives by a bounce, so the full light is the direct
// light, for both renderers (POV-Ray's radiosity cannot recurse less than
// once, so its bake renders no GI image then).
TEST_P(EveryRenderer, NoBounceMeansTheGiImageIsTheDirectLight) {
    const fs::path dir = scratch_dir();
    TinySpec spec;
    spec.renderer = GetParam();
    spec.first_minute = spec.last_minute = 720;
    spec.bounces = 0;
    const fs::path out = dir / "out";
    const RunResult r =
        run_cli("bake " + quoted(write_tiny_spec(dir, spec)) + " -o " + quoted(out));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Image direct = read_image(out / direct_image_path(0));
    const Image gi = read_image(out / gi_image_path(0));
    ASSERT_TRUE(direct.same_size(gi));
    double direct_sum = 0, difference = 0;
    for (std::size_t i = 0; i < direct.pixels.size(); ++i) {
        direct_sum += direct.pixels[i];
        difference += std::abs(double(gi.pixels[i]) - double(direct.pixels[i]));
    }
    EXPECT_GT(direct_sum, 0.0) << "the noon sun lights the hall";
    // Equal to float rounding, not to Monte Carlo noise: Cycles takes both
    // from one render's passes (docs/bake-blender.md), POV-Ray copies its
    // direct image. 1e-4 of the light is far below a 16-sample render's noise.
    EXPECT_LE(difference, 1e-4 * direct_sum) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Bake, EveryRenderer, ::testing::Values("blender", "povray"),
                         [](const auto& info) { return info.param; });

// POV-Ray for the real-renderer resume and failure tests: each frame is two
// POV-Ray runs of about a second, slow enough to kill a bake between frames
// (Blender renders a tiny frame in a fraction of a second after its start-up).
class PovrayBake : public ::testing::Test {
  protected:
    void SetUp() override {
        if (!have_program("povray"))
            GTEST_SKIP() << "povray is not on PATH (Debian package povray)";
        dir_ = scratch_dir();
        spec_ = write_tiny_spec(dir_, day_with_a_night_frame("povray"));
        out_ = dir_ / "out";
    }
    RunResult bake(const std::string& extra = "") {
        return run_cli("bake " + quoted(spec_) + " -o " + quoted(out_) + " " + extra);
    }
    fs::path dir_, spec_, out_;
};

TEST_F(PovrayBake, KilledWithSigkillMidRenderAndRerunEndsComplete) {
    const pid_t pid = start_cli({"bake", spec_.string(), "-o", out_.string()}, dir_ / "first.log");
    ASSERT_TRUE(wait_until([&] { return fs::exists(out_ / "gi" / "0000.exr"); }, 120))
        << read_text(dir_ / "first.log");
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    ASSERT_FALSE(fs::exists(out_ / "gi" / "0003.exr")) << "killed too late to test resuming";
    const auto frame0_direct = mtime(out_ / "direct" / "0000.exr");
    const auto frame0_gi = mtime(out_ / "gi" / "0000.exr");

    const RunResult r = bake();
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_CONTAINS(r.output, "complete");
    EXPECT_EQ(mtime(out_ / "direct" / "0000.exr"), frame0_direct) << "frame 0 was rendered again";
    EXPECT_EQ(mtime(out_ / "gi" / "0000.exr"), frame0_gi) << "frame 0 was rendered again";
    const auto manifest = nlohmann::json::parse(read_text(out_ / "manifest.json"));
    ASSERT_EQ(manifest["frames"].size(), 4u);  // the spec's, each checked below
    for (const auto& frame : manifest["frames"]) {
        const int index = frame["index"];
        EXPECT_EQ(check_exr(out_ / direct_image_path(index), 64, 48), "") << "frame " << index;
        EXPECT_EQ(check_exr(out_ / gi_image_path(index), 64, 48), "") << "frame " << index;
        EXPECT_EQ(frame["gi"], gi_image_path(index));
    }
    EXPECT_EQ(manifest["sky"], "sky.exr");
}

TEST_F(PovrayBake, FailingPovrayNamesTheFrameAndShowsItsLog) {
    // A povray that starts (it answers --version) but fails every render.
    fs::create_directories(dir_ / "bin");
    std::ofstream(dir_ / "bin" / "povray")
        << "#!/bin/sh\n"
           "case \"$1\" in --version) echo 'POV-Ray 0.0 (broken)'; exit 0;; esac\n"
           "echo 'Parse Error: this povray is broken on purpose'\n"
           "exit 1\n";
    fs::permissions(dir_ / "bin" / "povray", fs::perms::owner_all);
    const ScopedEnv path("PATH", (dir_ / "bin").string() + ":" + std::getenv("PATH"));
    const RunResult r = bake();
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output,
                    "sunlapse: error: frame 0 failed: povray exited with status 1 "
                    "(direct/0000.exr: missing); log " +
                        (out_ / "logs").string());
    EXPECT_CONTAINS(r.output, "Parse Error: this povray is broken on purpose");
    EXPECT_CONTAINS(r.output, "povray_render: error: povray failed on direct.pov (exit status 1)");
    EXPECT_TRUE(fs::exists(out_ / "logs" / "frames-0000-0003-sky.log"));
}

TEST_F(PovrayBake, EmittedJobsThenBakeOnlyVerifies) {
    const fs::path jobs = dir_ / "jobs.txt";
    RunResult r = bake("--emit-jobs " + quoted(jobs));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::vector<std::string> lines;
    {
        std::ifstream in(jobs);
        for (std::string line; std::getline(in, line);) lines.push_back(line);
    }
    ASSERT_EQ(lines.size(), 4u);  // one per frame; the sky rides with frame 0
    for (const std::string& line : lines)
        ASSERT_EQ(std::system(("/bin/sh -c " + shell_quote(line)).c_str()), 0) << line;
    const auto frame2_time = mtime(out_ / "gi" / "0002.exr");

    r = bake();
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_CONTAINS(r.output, "4 of 4 frames done and the sky; complete");
    EXPECT_EQ(r.output.find("rendering"), std::string::npos)
        << "verifying must not render: " << r.output;
    EXPECT_EQ(mtime(out_ / "gi" / "0002.exr"), frame2_time);
    const auto manifest = nlohmann::json::parse(read_text(out_ / "manifest.json"));
    ASSERT_EQ(manifest["frames"].size(), 4u);  // "4 of 4 frames", each checked below
    for (const auto& frame : manifest["frames"]) {
        EXPECT_EQ(frame["direct"], direct_image_path(frame["index"]));
        EXPECT_GT(frame["render_seconds"].get<double>(), 0) << "from the jobs' logs";
    }
}

}  // namespace
}  // namespace sunlapse
