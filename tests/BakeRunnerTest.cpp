// The bake runner's logic without a real renderer: frame ranges, batching,
// command lines, the process door, progress, and `sunlapse bake` end to end
// against a fake `blender` (a Python script that copies a small valid EXR and
// prints the real script's progress lines), so resume, refusal, failures and
// --emit-jobs are tested in seconds. The real renderers: BakeRunnerBakeTest.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "atlas_scene.h"
#include "bake_fixture.h"
#include "sunlapse/bake.h"
#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/image.h"
#include "sunlapse/process.h"
#include "sunlapse/progress.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using namespace sunlapse::test;

// --- frame ranges, batches, commands -------------------------------------

TEST(FrameRange, InclusiveWithOpenEnds) {
    EXPECT_EQ(parse_frame_range("1:3", 10), (std::vector<int>{1, 2, 3}));
    EXPECT_EQ(parse_frame_range("7:", 10), (std::vector<int>{7, 8, 9}));
    EXPECT_EQ(parse_frame_range(":1", 10), (std::vector<int>{0, 1}));
    EXPECT_EQ(parse_frame_range("4", 10), (std::vector<int>{4}));
    EXPECT_EQ(parse_frame_range(":", 3), (std::vector<int>{0, 1, 2}));
}

TEST(FrameRange, BadTextNamesTheOption) {
    for (const char* text : {"", "a:b", "1:2:3", "-1:2", "1.5", "1:x"}) {
        const std::string message = error_of([&] { parse_frame_range(text, 10); });
        EXPECT_CONTAINS(message, "--frames \"" + std::string(text) + "\"") << text;
        EXPECT_CONTAINS(message, "expected A:B") << text;
    }
    EXPECT_CONTAINS(error_of([] { parse_frame_range("5:2", 10); }),
                    "first frame 5 is after the last 2");
    EXPECT_CONTAINS(error_of([] { parse_frame_range("3:10", 10); }),
                    "frame 10 is past the plan's last frame (9)");
}

TEST(Batches, SharedEvenlyCappedAndSkyFirst) {
    std::vector<int> ten(10);
    for (int i = 0; i < 10; ++i) ten[std::size_t(i)] = 9 - i;  // unsorted on purpose
    auto batches = plan_batches(ten, true, 3, 8);
    ASSERT_EQ(batches.size(), 3u);  // ceil(10 / 3) = 4 per process
    EXPECT_EQ(batches[0].frames, (std::vector<int>{0, 1, 2, 3}));
    EXPECT_EQ(batches[2].frames, (std::vector<int>{8, 9}));
    EXPECT_TRUE(batches[0].sky);
    EXPECT_FALSE(batches[1].sky);
    // One process, but no batch longer than the cap.
    batches = plan_batches(ten, false, 1, 4);
    ASSERT_EQ(batches.size(), 3u);
    EXPECT_EQ(batches[0].frames.size(), 4u);
    EXPECT_EQ(batches[2].frames.size(), 2u);
    // Only the sky missing: a batch of its own.
    batches = plan_batches({}, true, 4, 8);
    ASSERT_EQ(batches.size(), 1u);
    EXPECT_TRUE(batches[0].frames.empty());
    EXPECT_TRUE(batches[0].sky);
    EXPECT_TRUE(plan_batches({}, false, 4, 8).empty());
    // Duplicates render once.
    batches = plan_batches({2, 2, 3}, false, 1, 8);
    EXPECT_EQ(batches[0].frames, (std::vector<int>{2, 3}));
}

TEST(Batches, LabelsAndLogNames) {
    RenderBatch b;
    b.frames = {4};
    EXPECT_EQ(b.label(), "frame 4");
    EXPECT_EQ(b.log_name(), "frame-0004.log");
    b.frames = {0, 1, 2, 3};
    b.sky = true;
    EXPECT_EQ(b.label(), "frames 0-3 and the sky");
    EXPECT_EQ(b.log_name(), "frames-0000-0003-sky.log");
    b.frames.clear();
    EXPECT_EQ(b.label(), "the sky");
    EXPECT_EQ(b.log_name(), "sky.log");
}

TEST(Batches, ThreadsShareTheTotal) {
    EXPECT_EQ(threads_per_process(8, 3), 2);
    EXPECT_EQ(threads_per_process(2, 4), 1);  // never zero
    EXPECT_GE(threads_per_process(0, 1), 1);  // every core
}

TEST(RenderCommand, BlenderAndPovrayTakeTheSameArguments) {
    BakeJob job;
    job.bake_dir = "/farm/bake dir";
    job.scripts_dir = "/src/bake_scripts";
    RenderBatch batch;
    batch.frames = {0, 1};
    batch.sky = true;
    const RenderCommand blender = render_command(job, batch, 2);
    const std::vector<std::string> expected_blender = {"blender",
                                                       "-b",
                                                       "--factory-startup",
                                                       "-noaudio",
                                                       "-P",
                                                       "/src/bake_scripts/blender_render.py",
                                                       "--",
                                                       "--manifest",
                                                       "/farm/bake dir/manifest.json",
                                                       "--out",
                                                       "/farm/bake dir",
                                                       "--frames",
                                                       "0,1",
                                                       "--sky",
                                                       "--threads",
                                                       "2"};
    EXPECT_EQ(blender.argv, expected_blender);
    EXPECT_EQ(blender.log_path, fs::path("/farm/bake dir/logs/frames-0000-0001-sky.log"));
    // Self-contained: cd there, run, append to the log; the space is quoted.
    EXPECT_EQ(blender.shell_line().rfind("cd '/farm/bake dir' && blender -b", 0), 0u)
        << blender.shell_line();
    EXPECT_CONTAINS(blender.shell_line(),
                    " >> '/farm/bake dir/logs/frames-0000-0001-sky.log' 2>&1");

    job.renderer = Renderer::povray;
    batch.sky = false;
    const RenderCommand povray = render_command(job, batch, 0);
    const std::vector<std::string> expected_povray = {
        "python3",    "/src/bake_scripts/povray_render.py",
        "--manifest", "/farm/bake dir/manifest.json",
        "--out",      "/farm/bake dir",
        "--frames",   "0,1"};  // threads 0: the renderer's default
    EXPECT_EQ(povray.argv, expected_povray);
}

TEST(DoneLine, ParsedWhereverItStands) {
    auto done = parse_done_line("sunlapse: done frame 12 direct+gi 3.25");
    ASSERT_TRUE(done);
    EXPECT_EQ(done->frame_index, 12);
    EXPECT_DOUBLE_EQ(done->seconds, 3.25);
    done = parse_done_line("Info: sunlapse: done frame 0 direct+gi 0.5\r");
    ASSERT_TRUE(done);
    EXPECT_EQ(done->frame_index, 0);
    EXPECT_FALSE(parse_done_line("sunlapse: done sky 0.70"));
    EXPECT_FALSE(parse_done_line("sunlapse: done frame x direct+gi 1"));
    EXPECT_FALSE(parse_done_line("Saved: direct/0001.exr"));
}

// --- the process door -----------------------------------------------------

TEST(Process, MissingProgramNamesTheDebianPackage) {
    ScopedEnv path("PATH", "/nonexistent");
    EXPECT_EQ(error_of([] { find_program("blender"); }),
              "blender: not found on PATH; install the Debian package 'blender' (apt-get install "
              "blender)");
    EXPECT_CONTAINS(error_of([] { find_program("povray"); }), "apt-get install povray");
    EXPECT_EQ(error_of([] { find_program("no-such-tool"); }), "no-such-tool: not found on PATH");
}

TEST(Process, ExitStatusAndLog) {
    const fs::path dir = scratch_dir();
    ChildProcess child({"/bin/sh", "-c", "echo to-out; echo to-err >&2; exit 3"},
                       dir / "logs" / "a.log");
    child.wait();
    EXPECT_FALSE(child.succeeded());
    EXPECT_EQ(child.describe_exit(), "exited with status 3");
    EXPECT_EQ(log_tail(dir / "logs" / "a.log", 5), (std::vector<std::string>{"to-out", "to-err"}));
    EXPECT_EQ(log_tail(dir / "logs" / "a.log", 1), (std::vector<std::string>{"to-err"}));

    ChildProcess ok({"/bin/sh", "-c", "pwd"}, dir / "b.log", dir / "logs");
    ok.wait();
    EXPECT_TRUE(ok.succeeded());
    EXPECT_EQ(log_tail(dir / "b.log", 1).at(0), fs::canonical(dir / "logs").string());
}

TEST(Process, KillStopsTheWholeGroup) {
    const fs::path dir = scratch_dir();
    // The shell starts a grandchild; killing the group must stop both.
    ChildProcess child({"/bin/sh", "-c", "sleep 30 & echo $! > grandchild.pid; wait"},
                       dir / "k.log", dir);
    ASSERT_TRUE(wait_until(
        [&] {
            return fs::exists(dir / "grandchild.pid") && fs::file_size(dir / "grandchild.pid") > 0;
        },
        10));
    const auto start = std::chrono::steady_clock::now();
    child.kill(0.5);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
    EXPECT_FALSE(child.running());
    EXPECT_CONTAINS(child.describe_exit(), "killed by signal");
    const int grandchild = std::stoi(read_text(dir / "grandchild.pid"));
    // Reaped by init once killed; kill(pid, 0) fails for a dead process.
    EXPECT_TRUE(wait_until([&] { return ::kill(grandchild, 0) != 0; }, 5));
}

TEST(Process, CaptureAndQuoting) {
    const CapturedRun run = run_and_capture({"/bin/sh", "-c", "echo hello; exit 4"});
    EXPECT_EQ(run.output, "hello\n");
    EXPECT_EQ(run.exit_code, 4);
    EXPECT_EQ(shell_quote("plain/path-1.exr"), "plain/path-1.exr");
    EXPECT_EQ(shell_quote("it's here"), "'it'\\''s here'");
    EXPECT_EQ(shell_quote(""), "''");
    // What shell_command writes, sh reads back as the same arguments.
    const std::vector<std::string> argv = {"/bin/sh", "-c",   "printf '%s|' \"$@\"", "x", "a b",
                                           "it's",    "$HOME"};
    EXPECT_EQ(run_and_capture({"/bin/sh", "-c", shell_command(argv)}).output, "a b|it's|$HOME|");
}

// SIGCHLD ignored, as a parent can hand it down through exec: the kernel
// then reaps the child unseen, and waitpid() reports no status. Before,
// run_and_capture() read that as exit status 0, so a failing `--version`
// query passed for a working one.
TEST(Process, CaptureSeesTheExitStatusWithSigchldIgnored) {
    ::signal(SIGCHLD, SIG_IGN);
    const CapturedRun run = run_and_capture({"/bin/sh", "-c", "echo hello; exit 4"});
    struct sigaction after {};
    ::sigaction(SIGCHLD, nullptr, &after);
    ::signal(SIGCHLD, SIG_DFL);
    EXPECT_EQ(run.exit_code, 4);
    EXPECT_EQ(run.output, "hello\n");
    EXPECT_EQ(after.sa_handler, SIG_DFL) << "the disposition was not restored";
}

// --- progress -----------------------------------------------------------

TEST(Progress, PlainLinesWhenNotATerminal) {
    std::ostringstream out;
    {
        Progress progress("bake", 4, out, false, /*plain_interval_seconds=*/0);
        progress.advance();
        progress.advance(2);
        EXPECT_EQ(progress.done(), 3);
        EXPECT_GT(progress.items_per_minute(), 0);
        EXPECT_GE(progress.eta_seconds(), 0);
        progress.note("a message");
    }
    const std::string text = out.str();
    EXPECT_EQ(text.find('\r'), std::string::npos);
    EXPECT_CONTAINS(text, "bake: 1/4, ");
    EXPECT_CONTAINS(text, "bake: 3/4, ");
    EXPECT_CONTAINS(text, " per second, ETA ");  // steps microseconds apart
    EXPECT_CONTAINS(text, "a message\n");
}

// Steps quicker than the interval (the import verifies ~80 frames a second)
// give the first line and the last, not one line each.
TEST(Progress, PlainLinesAreThinnedToOneAnInterval) {
    std::ostringstream out;
    {
        Progress progress("import: verify", 200, out, false, /*plain_interval_seconds=*/3600);
        for (int i = 0; i < 200; ++i) progress.advance();
    }
    const std::string text = out.str();
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2) << text;
    EXPECT_CONTAINS(text, "import: verify: 1/200, ");
    EXPECT_CONTAINS(text, "import: verify: 200/200, ");
    // So many steps in far less than a second read per second.
    EXPECT_CONTAINS(text, " per second\n");
}

TEST(Progress, RatesReadWithoutExponents) {
    EXPECT_EQ(format_rate(2.5), "2.5 per minute");
    EXPECT_EQ(format_rate(66.46), "66.5 per minute");
    EXPECT_EQ(format_rate(599), "599 per minute");
    EXPECT_EQ(format_rate(4650), "77.5 per second");
    EXPECT_EQ(format_rate(75000), "1250 per second");
    EXPECT_EQ(format_rate(59980), "1000 per second");  // not "1e+03"
    EXPECT_EQ(format_rate(599.9), "600 per minute");
}

TEST(Progress, RedrawnBarOnATerminal) {
    std::ostringstream out;
    Progress progress("import", 2, out, true);
    progress.advance();
    progress.advance();
    progress.advance();  // never past the total
    progress.finish();
    const std::string text = out.str();
    EXPECT_CONTAINS(text, "\rimport [##############--------------] 1/2");
    EXPECT_CONTAINS(text, "\rimport [############################] 2/2");
    EXPECT_EQ(text.back(), '\n');
    EXPECT_EQ(text.find("3/2"), std::string::npos);
    EXPECT_EQ(format_duration(42), "42s");
    EXPECT_EQ(format_duration(185), "3m 05s");
    EXPECT_EQ(format_duration(7800), "2h 10m");
}

// What killed writers leave in a bake folder, by name: the scripts'
// `.tmp-HOST-PID-...` (bake_scripts/temporaries.py), temporary_sibling()'s,
// and the two work folders. Images, logs and look-alikes stay, and a link
// is neither followed nor removed.
TEST(LeftoverTemporaries, OnlyTemporariesGoAndLinksAreNotFollowed) {
    EXPECT_TRUE(is_temporary_sibling_name(temporary_sibling("bake/sky.exr").filename().string()));
    EXPECT_TRUE(is_temporary_sibling_name("manifest.tmp-12-3.json"));
    EXPECT_TRUE(is_temporary_sibling_name("README.tmp-12-0"));
    EXPECT_FALSE(is_temporary_sibling_name("sky.tmp-12.exr"));
    EXPECT_FALSE(is_temporary_sibling_name("sky.tmp-12-x.exr"));
    EXPECT_FALSE(is_temporary_sibling_name("sky.tmp--3.exr"));
    EXPECT_FALSE(is_temporary_sibling_name("0001.exr"));

    const fs::path dir = scratch_dir() / "bake";
    const fs::path outside = scratch_dir() / "outside";
    fs::create_directories(outside / ".cubemap-faces-elsewhere-1");
    std::ofstream(outside / ".tmp-host-1-write.exr") << "not the bake's";
    const std::vector<fs::path> leftovers = {
        dir / "direct/.tmp-node-12-345-direct-0001.exr",
        dir / "gi/.tmp-node-12-345-gi-0001.exr",
        dir / "noise/.tmp-99-write.exr",  // an older script's, PID alone
        dir / ".tmp-node-3-4-atlas.glb",
        dir / "sky.tmp-77-0.exr",
        dir / "manifest.tmp-77-1.json",
        dir / "povray/work-node-5-6/scene.inc",
        dir / ".cubemap-faces-node-7-8/direct/x.exr",
    };
    const std::vector<fs::path> kept = {
        dir / "direct/0001.exr",         dir / "gi/0001.exr",   dir / "sky.exr",
        dir / "logs/frame-0001.log",     dir / "notes.tmp.txt", dir / "direct/0001.tmp-x.exr",
        dir / "work-node-5-6/scene.inc",  // a work folder only below povray/
    };
    for (const auto& paths : {leftovers, kept})
        for (const fs::path& p : paths) {
            fs::create_directories(p.parent_path());
            std::ofstream(p) << "x";
        }
    fs::create_directory_symlink(outside, dir / "linked");
    fs::create_symlink(outside / ".tmp-host-1-write.exr", dir / ".tmp-link-2-write.exr");

    std::ostringstream said;
    std::streambuf* const old = std::cerr.rdbuf(said.rdbuf());
    const std::size_t removed = remove_leftover_temporaries(dir);
    std::cerr.rdbuf(old);
    // Six files and two work folders, each folder one temporary.
    EXPECT_EQ(removed, 8u);
    EXPECT_CONTAINS(said.str(), "bake: " + dir.string() +
                                    ": removed 8 temporaries that interrupted renders left");
    for (const fs::path& p : leftovers) EXPECT_FALSE(fs::exists(p)) << p;
    EXPECT_FALSE(fs::exists(dir / "povray/work-node-5-6"));
    EXPECT_FALSE(fs::exists(dir / ".cubemap-faces-node-7-8"));
    for (const fs::path& p : kept) EXPECT_TRUE(fs::exists(p)) << p;
    EXPECT_TRUE(fs::is_symlink(dir / ".tmp-link-2-write.exr")) << "a link is not removed";
    EXPECT_TRUE(fs::exists(outside / ".tmp-host-1-write.exr")) << "a link is not followed";
    EXPECT_TRUE(fs::exists(outside / ".cubemap-faces-elsewhere-1"));

    said.str("");
    std::cerr.rdbuf(said.rdbuf());
    EXPECT_EQ(remove_leftover_temporaries(dir), 0u);
    std::cerr.rdbuf(old);
    EXPECT_EQ(said.str(), "") << "nothing removed, nothing said";
}

// --- `sunlapse bake` against a fake Blender -------------------------------

// Copies $FAKE_TEMPLATE into each frame's images the way the real script
// does (temporary + rename), logs which frames it rendered, and fails on
// request: FAKE_FAIL_FRAME exits 1 there, FAKE_SKIP_FRAME exits 0 without it,
// FAKE_NO_SKY writes no sky, FAKE_EXIT exits with that status after writing all,
// FAKE_ATLAS_FAIL fails --prepare-atlas as blender_atlas.py does. The light
// can change: from frame $FAKE_STEP_FRAME on, the GI image is
// $FAKE_STEP_TEMPLATE; $FAKE_NOISE_TEMPLATE, when set, is every noise image.
constexpr const char* kFakeBlender = R"PY(#!/usr/bin/env python3
import os, shutil, sys, time
if "--version" in sys.argv:
    print("Blender 0.0 (fake)")
    sys.exit(0)
a = sys.argv[sys.argv.index("--") + 1:]
opt = lambda name, default="": a[a.index(name) + 1] if name in a else default
out = opt("--out")
frames = [int(f) for f in opt("--frames").split(",") if f]
template = os.environ["FAKE_TEMPLATE"]
if "--prepare-atlas" in a and os.environ.get("FAKE_ATLAS_FAIL"):
    print("blender_render: error: atlas.texels_per_meter: the charts do not fit (fake)", flush=True)
    sys.exit(1)
def put(relative, source=None):
    final = os.path.join(out, relative)
    os.makedirs(os.path.dirname(final), exist_ok=True)
    temp = final + ".tmp-%d.exr" % os.getpid()
    shutil.copy(source or template, temp)
    os.replace(temp, final)
step = int(os.environ.get("FAKE_STEP_FRAME", "-1"))
if "--sky" in a and not os.environ.get("FAKE_NO_SKY"):
    put("sky.exr")
for f in frames:
    if str(f) == os.environ.get("FAKE_FAIL_FRAME"):
        print("fake: exploding on frame %d" % f, flush=True)
        sys.exit(1)
    time.sleep(float(os.environ.get("FAKE_DELAY", "0")))
    if str(f) == os.environ.get("FAKE_SKIP_FRAME"):
        continue
    put("direct/%04d.exr" % f)
    put("gi/%04d.exr" % f, os.environ["FAKE_STEP_TEMPLATE"] if 0 <= step <= f else None)
    put("noise/%04d.exr" % f, os.environ.get("FAKE_NOISE_TEMPLATE"))
    with open(os.path.join(out, "fake-rendered.txt"), "a") as log:
        log.write("%d\n" % f)
    print("sunlapse: done frame %d direct+gi 0.5" % f, flush=True)
sys.exit(int(os.environ.get("FAKE_EXIT", "0")))
)PY";

class FakeBlenderBake : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = scratch_dir();
        fs::create_directories(dir_ / "bin");
        std::ofstream(dir_ / "bin" / "blender") << kFakeBlender;
        fs::permissions(dir_ / "bin" / "blender", fs::perms::owner_all);
        write_exr(dir_ / "template.exr", Image(64, 48, 3, 0.25f));
        path_.emplace("PATH", (dir_ / "bin").string() + ":" + std::getenv("PATH"));
        template_.emplace("FAKE_TEMPLATE", (dir_ / "template.exr").string());
        for (const char* name :
             {"FAKE_FAIL_FRAME", "FAKE_SKIP_FRAME", "FAKE_DELAY", "FAKE_NO_SKY", "FAKE_EXIT",
              "FAKE_ATLAS_FAIL", "FAKE_STEP_FRAME", "FAKE_STEP_TEMPLATE", "FAKE_NOISE_TEMPLATE"})
            ::unsetenv(name);
        spec_ = write_tiny_spec(dir_, TinySpec{});
        out_ = dir_ / "out";
    }
    void TearDown() override {
        for (const char* name :
             {"FAKE_FAIL_FRAME", "FAKE_SKIP_FRAME", "FAKE_DELAY", "FAKE_NO_SKY", "FAKE_EXIT",
              "FAKE_ATLAS_FAIL", "FAKE_STEP_FRAME", "FAKE_STEP_TEMPLATE", "FAKE_NOISE_TEMPLATE"})
            ::unsetenv(name);
    }

    RunResult bake(const std::string& extra = "") {
        return run_cli("bake " + quoted(spec_) + " -o " + quoted(out_) + " " + extra);
    }
    std::vector<int> rendered() const {
        std::vector<int> frames;
        std::ifstream in(out_ / "fake-rendered.txt");
        for (int f; in >> f;) frames.push_back(f);
        return frames;
    }
    nlohmann::json manifest() const {
        return nlohmann::json::parse(read_text(out_ / "manifest.json"));
    }

    fs::path dir_, spec_, out_;
    std::optional<ScopedEnv> path_, template_;
};

TEST_F(FakeBlenderBake, RendersEveryFrameAndCompletesTheManifest) {
    const RunResult r = bake("--jobs 2");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_CONTAINS(r.output,
                    "rendering 4 and the sky with Blender 0.0 (fake) (2 processes at once");
    EXPECT_CONTAINS(r.output, "4 of 4 frames done and the sky; complete");
    auto sorted = rendered();
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(sorted, (std::vector<int>{0, 1, 2, 3}));
    const auto m = manifest();
    EXPECT_EQ(m["renderer"], "blender");
    EXPECT_EQ(m["renderer_version"], "Blender 0.0 (fake)");
    EXPECT_EQ(m["sky"], "sky.exr");
    ASSERT_EQ(m["frames"].size(), 4u);
    for (int i = 0; i < 4; ++i) {
        EXPECT_EQ(m["frames"][i]["direct"], direct_image_path(i));
        EXPECT_EQ(m["frames"][i]["gi"], gi_image_path(i));
        EXPECT_EQ(m["frames"][i]["render_seconds"], 0.5);  // the fake's own figure
    }
    // Two processes, two logs, each with our header and the renderer's lines.
    EXPECT_TRUE(fs::exists(out_ / "logs" / "frames-0000-0001-sky.log"));
    EXPECT_CONTAINS(read_text(out_ / "logs" / "frames-0002-0003.log"), "sunlapse: done frame 3");
}

// A light patch that appears at frame 1 and stays: the middle frame 1 fails
// against the interpolation of 0 and 3, and the half [1, 3], whose ends
// agree where it failed, is accepted without rendering frame 2
// (docs/adaptive.md "Quiet halves"), recorded, and said.
TEST_F(FakeBlenderBake, AnAdaptiveBakeAcceptsAQuietHalfWithoutRenderingItsMiddle) {
    // Every image a sunlit rectangle on the left and shade (the fake writes
    // it as direct, GI and sky, so no indirect light at all), and from frame
    // 1 on a patch of indirect light in the shade on the right.
    Image shade(64, 48, 3, 0.1f);
    for (int y = 12; y < 36; ++y)
        for (int x = 4; x < 28; ++x)
            for (int c = 0; c < 3; ++c) shade.at(x, y, c) = 1.0f;
    write_exr(dir_ / "template.exr", shade);
    Image lit = shade;
    for (int y = 10; y < 30; ++y)
        for (int x = 36; x < 56; ++x)
            for (int c = 0; c < 3; ++c) lit.at(x, y, c) += 0.3f;
    write_exr(dir_ / "lit.exr", lit);
    write_exr(dir_ / "quiet.exr", Image(64, 48, 3, 0.0f));  // no noise: nothing forgiven
    const ScopedEnv step("FAKE_STEP_FRAME", "1");
    const ScopedEnv step_template("FAKE_STEP_TEMPLATE", (dir_ / "lit.exr").string());
    const ScopedEnv noise("FAKE_NOISE_TEMPLATE", (dir_ / "quiet.exr").string());
    RunResult r = bake("--adaptive --denoise off");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    auto frames = rendered();
    std::sort(frames.begin(), frames.end());
    EXPECT_EQ(frames, (std::vector<int>{0, 1, 3}));
    EXPECT_EQ(manifest()["frames"][2]["gi"], "");
    const auto record = nlohmann::json::parse(read_text(out_ / "adaptive.json"));
    ASSERT_EQ(record["intervals"].size(), 1u) << record.dump(2);
    EXPECT_FALSE(record["intervals"][0]["accepted"].get<bool>());
    ASSERT_EQ(record["halves"].size(), 1u) << record.dump(2);  // [0, 1] is one step
    const auto& half = record["halves"][0];
    EXPECT_EQ(half["first"], 1);
    EXPECT_EQ(half["last"], 3);
    EXPECT_EQ(half["interval"], (std::vector<int>{0, 1, 3}));
    EXPECT_EQ(half["unvouched_pixels"], 0);
    EXPECT_TRUE(half["accepted"].get<bool>());
    EXPECT_CONTAINS(r.output, "1 half judged by their ends, 1 accepted");
    EXPECT_CONTAINS(read_text(out_ / "adaptive.svg"), "half accepted by its ends");

    // Without quiet halves the same folder's bisection asks for frame 2 too
    // (0, 1 and 3 are already valid), and records no halves.
    r = bake("--adaptive --denoise off --quiet-halves off");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    ASSERT_EQ(rendered().size(), 4u) << r.output;
    EXPECT_EQ(rendered().back(), 2);
    EXPECT_TRUE(nlohmann::json::parse(read_text(out_ / "adaptive.json"))["halves"].empty());
    // And the option is --adaptive's, on or off, each refusal one line naming it.
    r = bake("--quiet-halves off");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_CONTAINS(r.output, "--quiet-halves requires --adaptive");
    r = bake("--adaptive --quiet-halves maybe");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_CONTAINS(r.output, "--quiet-halves: maybe not in {on,off}");
}

TEST_F(FakeBlenderBake, RerunRendersOnlyWhatIsMissingOrBroken) {
    ASSERT_EQ(bake().exit_code, 0);
    const auto frame0_time = mtime(out_ / "gi" / "0000.exr");
    RunResult r = bake();
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(rendered().size(), 4u) << "a complete folder renders nothing";
    // Break frame 2 (truncated), remove frame 1's direct image and the sky.
    fs::resize_file(out_ / "gi" / "0002.exr", 100);
    fs::remove(out_ / "direct" / "0001.exr");
    fs::remove(out_ / "sky.exr");
    r = bake();
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_CONTAINS(r.output, "2 of 4 frames already done; rendering 2 and the sky");
    EXPECT_EQ(rendered(), (std::vector<int>{0, 1, 2, 3, 1, 2}));
    EXPECT_EQ(mtime(out_ / "gi" / "0000.exr"), frame0_time);
    EXPECT_EQ(manifest()["sky"], "sky.exr");
}

// --adaptive resumes as the uniform bake does: of the frames its bisection
// asks for, those already valid are not rendered again.
TEST_F(FakeBlenderBake, AnAdaptiveRerunRendersOnlyWhatIsMissing) {
    RunResult r = bake("--adaptive");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    // Every frame is the same image, so the middle frame 1 passes from the
    // ends 0 and 3 and frame 2 is never rendered.
    auto frames = rendered();
    std::sort(frames.begin(), frames.end());
    ASSERT_EQ(frames, (std::vector<int>{0, 1, 3}));
    EXPECT_EQ(manifest()["frames"][2]["gi"], "");
    const auto frame0_time = mtime(out_ / "gi" / "0000.exr");
    // What it decided is kept beside the manifest: one interval, 0-3, judged
    // at its middle frame 1 and accepted, and a picture of it.
    const auto record = nlohmann::json::parse(read_text(out_ / "adaptive.json"));
    EXPECT_EQ(record["rendered"], (std::vector<int>{0, 1, 3}));
    EXPECT_EQ(record["frames"], 4);
    ASSERT_EQ(record["intervals"].size(), 1u) << record.dump(2);
    const auto& interval = record["intervals"][0];
    EXPECT_EQ(interval["first"], 0);
    EXPECT_EQ(interval["middle"], 1);
    EXPECT_EQ(interval["last"], 3);
    EXPECT_EQ(interval["minutes"][1], manifest()["frames"][1]["minute"]);
    EXPECT_EQ(interval["failing_pixels"], 0);
    EXPECT_TRUE(interval["accepted"].get<bool>());
    EXPECT_GT(interval["exposure"].get<double>(), 0.0);
    const std::string picture = read_text(out_ / "adaptive.svg");
    EXPECT_CONTAINS(picture, "Middle frames judged by bake --adaptive");
    EXPECT_CONTAINS(picture, "Frames rendered per hour");
    EXPECT_CONTAINS(r.output, "its decisions are in");

    r = bake("--adaptive");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(rendered().size(), 3u) << "a finished adaptive bake renders nothing again";

    fs::remove(out_ / "gi" / "0001.exr");
    r = bake("--adaptive");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    ASSERT_EQ(rendered().size(), 4u) << r.output;
    EXPECT_EQ(rendered().back(), 1);
    EXPECT_EQ(mtime(out_ / "gi" / "0000.exr"), frame0_time);
    EXPECT_EQ(manifest()["frames"][1]["gi"], gi_image_path(1));
    EXPECT_EQ(manifest()["frames"][2]["gi"], "");
    // The rerun decided the same and wrote its record again.
    EXPECT_EQ(nlohmann::json::parse(read_text(out_ / "adaptive.json"))["rendered"],
              (std::vector<int>{0, 1, 3}));

    // A plain bake of the same folder renders the frame the bisection
    // skipped; the adaptive record no longer tells of the folder, and goes.
    r = bake();
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(rendered().back(), 2);
    EXPECT_FALSE(fs::exists(out_ / "adaptive.json"));
    EXPECT_FALSE(fs::exists(out_ / "adaptive.svg"));
}

// A run remembers the images it found valid (so that its three checks
// decode each once, docs/bake.md "Resume"), but an image replaced since,
// as any writer replaces one (a rename), is checked again: here a frame
// rewritten at the wrong size, and another truncated in place.
TEST_F(FakeBlenderBake, AnImageReplacedAfterItsCheckIsCheckedAgain) {
    ASSERT_EQ(bake().exit_code, 0);
    BakeOptions options;
    options.spec_path = spec_;
    options.out_dir = out_;
    BakeJob job = prepare_bake(options, /*with_programs=*/false);
    EXPECT_TRUE(frames_to_render(job, {}).empty());
    write_exr(out_ / "gi" / "0001.exr", Image(32, 24, 3, 0.25f));
    const std::uintmax_t size = fs::file_size(out_ / "direct" / "0002.exr");
    fs::resize_file(out_ / "direct" / "0002.exr", size / 2);
    EXPECT_EQ(frames_to_render(job, {}), (std::vector<int>{1, 2}));
    EXPECT_EQ(job.manifest.frames[1].gi, "");
    EXPECT_EQ(frame_problem(job, 1), "gi/0001.exr: size 32x24, expected 64x48");
}

// A renderer killed mid-write leaves a temporary that no later run of the
// same script may remove when another machine wrote it (a farm's shared
// folder). The bake removes them once it is complete, and not before: an
// incomplete folder may still have renderers writing into it.
TEST_F(FakeBlenderBake, LeftoverTemporariesGoOnceTheBakeIsComplete) {
    ScopedEnv skip("FAKE_SKIP_FRAME", "2");
    RunResult r = bake();
    ASSERT_NE(r.exit_code, 0) << "frame 2 was never written: " << r.output;
    const std::vector<fs::path> leftovers = {out_ / "direct/.tmp-othernode-41-direct-0002.exr",
                                             out_ / "sky.tmp-41-0.exr",
                                             out_ / "povray/work-othernode-41/scene.inc"};
    for (const fs::path& p : leftovers) {
        fs::create_directories(p.parent_path());
        std::ofstream(p) << "partial";
    }
    r = bake("--frames 0:1");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    for (const fs::path& p : leftovers)
        EXPECT_TRUE(fs::exists(p)) << "removed while incomplete: " << p;

    ::unsetenv("FAKE_SKIP_FRAME");
    r = bake();
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_CONTAINS(r.output, "removed 3 temporaries that interrupted renders left");
    EXPECT_CONTAINS(r.output, "4 of 4 frames done and the sky; complete");
    for (const fs::path& p : leftovers) EXPECT_FALSE(fs::exists(p)) << p;
    EXPECT_FALSE(fs::exists(out_ / "povray/work-othernode-41"));
    EXPECT_TRUE(fs::exists(out_ / "gi/0002.exr"));
}

TEST_F(FakeBlenderBake, KilledWithSigkillAndRerunEndsComplete) {
    ScopedEnv delay("FAKE_DELAY", "1");  // a second per frame: time to kill mid-bake
    const pid_t pid = start_cli({"bake", spec_.string(), "-o", out_.string()}, dir_ / "first.log");
    ASSERT_TRUE(wait_until([&] { return fs::exists(out_ / "gi" / "0000.exr"); }, 60))
        << read_text(dir_ / "first.log");
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    const auto frame0_time = mtime(out_ / "gi" / "0000.exr");
    // The fake renderer died with its parent: nothing writes any more.
    const std::size_t rendered_at_kill = rendered().size();
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    EXPECT_EQ(rendered().size(), rendered_at_kill) << "the renderer outlived a SIGKILLed bake";
    ASSERT_LT(rendered_at_kill, 4u) << "killed too late to test resuming";

    ::unsetenv("FAKE_DELAY");
    const RunResult r = bake();
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_CONTAINS(r.output, "complete");
    EXPECT_EQ(mtime(out_ / "gi" / "0000.exr"), frame0_time) << "frame 0 was rendered again";
    auto frames = rendered();
    EXPECT_EQ(std::count(frames.begin(), frames.end(), 0), 1);
    std::sort(frames.begin(), frames.end());
    frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
    EXPECT_EQ(frames, (std::vector<int>{0, 1, 2, 3}));
    ASSERT_EQ(manifest()["frames"].size(), 4u);
    for (const auto& f : manifest()["frames"]) EXPECT_FALSE(f["gi"].get<std::string>().empty());
}

TEST_F(FakeBlenderBake, InterruptStopsTheRenderersAndKeepsFinishedFrames) {
    ScopedEnv delay("FAKE_DELAY", "1");
    const pid_t pid = start_cli({"bake", spec_.string(), "-o", out_.string()}, dir_ / "first.log");
    ASSERT_TRUE(wait_until([&] { return fs::exists(out_ / "gi" / "0000.exr"); }, 60))
        << read_text(dir_ / "first.log");
    ::kill(pid, SIGINT);
    int status = 0;
    ASSERT_TRUE(wait_until([&] { return ::waitpid(pid, &status, WNOHANG) == pid; }, 30))
        << "the bake ignored SIGINT";
    EXPECT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 2);
    EXPECT_CONTAINS(read_text(dir_ / "first.log"),
                    "sunlapse: error: interrupted: finished frames are kept in " + out_.string() +
                        "; rerun the same command to render the rest");
    const std::size_t rendered_at_stop = rendered().size();
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    EXPECT_EQ(rendered().size(), rendered_at_stop) << "a renderer outlived the interrupted bake";
    EXPECT_EQ(manifest()["frames"][0]["gi"], "gi/0000.exr")
        << "the finished frame is in the manifest";
}

TEST_F(FakeBlenderBake, ChangedSpecIsRefusedUnlessForced) {
    ASSERT_EQ(bake().exit_code, 0);
    const std::string old_hash = manifest()["spec_hash"];
    TinySpec changed;
    changed.samples = 32;
    write_tiny_spec(dir_, changed);
    RunResult r = bake();
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output,
                    "was planned from a different spec (spec hash " + old_hash + " there");
    EXPECT_CONTAINS(r.output, "--force");
    EXPECT_EQ(manifest()["spec_hash"], old_hash) << "a refused bake must not touch the folder";

    r = bake("--force");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(manifest()["spec_hash"], old_hash);
    EXPECT_EQ(rendered(), (std::vector<int>{0, 1, 2, 3, 0, 1, 2, 3}))
        << "--force re-bakes every frame";
}

TEST_F(FakeBlenderBake, ChangedRendererIsRefused) {
    ASSERT_EQ(bake().exit_code, 0);
    const RunResult r = bake("--renderer povray");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output, "was baked with blender, not povray");
    EXPECT_CONTAINS(r.output, "--force");
}

// The spec refuses a renderer that cannot bake it; a renderer named on the
// command line is held to the same rules, before the folder is made. Before,
// POV-Ray baked a cubemap spec as one stretched camera view and said
// "complete", and a spec with probes failed only after every frame.
TEST_F(FakeBlenderBake, ARendererNamedOnTheCommandLineMustBeAbleToBakeTheSpec) {
    const auto spec_with = [&](const std::function<void(nlohmann::json&)>& change) {
        nlohmann::json spec = nlohmann::json::parse(read_text(spec_));
        change(spec);
        std::ofstream(spec_) << spec.dump(1);
    };
    const std::string prefix = "sunlapse: error: --renderer povray: " + spec_.string() + ": ";
    spec_with([](nlohmann::json& s) {
        s["mode"] = "cubemap";
        s["image"] = {{"width", 16}, {"height", 16}};
    });
    RunResult r = bake("--renderer povray");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output, prefix +
                                  "render.renderer: mode \"cubemap\" is baked by "
                                  "\"blender\" only, got \"povray\"\n");
    spec_with([](nlohmann::json& s) {
        s["mode"] = "screen";
        s["probes"] = {{"spacing_m", 2.0}};
    });
    r = bake("--renderer povray");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(
        r.output, prefix + "probes: only the \"blender\" renderer bakes probes, got \"povray\"\n");
    spec_with([](nlohmann::json& s) {
        s.erase("probes");
        s["render"]["bounces"] = 20;
    });
    r = bake("--renderer povray");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output, prefix +
                                  "render.bounces: POV-Ray's radiosity follows at most 19 "
                                  "bounces of the sky, got 20\n");
    spec_with([](nlohmann::json& s) {
        s["render"] = {{"renderer", "povray"}, {"samples", 16}, {"bounces", 3}};
        s["image"] = {{"width", 3}, {"height", 2}};
    });
    r = bake("--renderer blender");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output, "sunlapse: error: --renderer blender: " + spec_.string() +
                                  ": image: Blender renders at least 4 x 4 pixels, got 3x2\n");
    EXPECT_FALSE(fs::exists(out_)) << "a refused renderer touches no folder";
}

TEST_F(FakeBlenderBake, FailingRendererNamesTheFrameAndTheLogTail) {
    ScopedEnv fail("FAKE_FAIL_FRAME", "2");
    const RunResult r = bake("--jobs 2");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output,
                    "sunlapse: error: frame 2 failed: blender exited with status 1 "
                    "(direct/0002.exr: missing); log " +
                        (out_ / "logs" / "frames-0002-0003.log").string() + " ends: ");
    EXPECT_CONTAINS(r.output, "fake: exploding on frame 2");
    // One line: the error is the last line and holds the whole tail.
    EXPECT_EQ(std::count(r.output.begin() + std::ptrdiff_t(r.output.find("sunlapse: error:")),
                         r.output.end(), '\n'),
              1);
    // The other process's frames finished and are in the manifest.
    const auto m = manifest();
    EXPECT_EQ(m["frames"][0]["gi"], "gi/0000.exr");
    EXPECT_EQ(m["frames"][1]["gi"], "gi/0001.exr");
    EXPECT_EQ(m["frames"][2]["gi"], "");
    EXPECT_EQ(m["frames"][3]["gi"], "")
        << "frames of a failed process after the failure are not done";
}

TEST_F(FakeBlenderBake, ExitZeroWithoutOutputIsAFailure) {
    ScopedEnv skip("FAKE_SKIP_FRAME", "1");
    const RunResult r = bake();
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output,
                    "frame 1 failed: blender exited with status 0 (direct/0001.exr: missing)");
}

// The sky and a whole batch fail in their own words: the sky by name, and a
// renderer that wrote every image but exited non-zero by its batch (its
// images are kept: they are valid).
TEST_F(FakeBlenderBake, ASkyOrABatchThatFailsIsNamed) {
    {
        ScopedEnv no_sky("FAKE_NO_SKY", "1");
        const RunResult r = bake();
        EXPECT_EQ(r.exit_code, 2);
        EXPECT_CONTAINS(r.output,
                        "sunlapse: error: the sky image failed: blender exited with status 0 "
                        "(sky.exr: missing); log " +
                            (out_ / "logs" / "frames-0000-0003-sky.log").string() + " ends: ");
    }
    ScopedEnv exit_1("FAKE_EXIT", "1");
    fs::remove_all(out_);
    const RunResult r = bake();
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output,
                    "sunlapse: error: frames 0-3 and the sky failed: blender exited "
                    "with status 1; log " +
                        (out_ / "logs" / "frames-0000-0003-sky.log").string() + " ends: ");
    EXPECT_EQ(manifest()["frames"][3]["gi"], "gi/0003.exr");
}

// A folder whose manifest does not read cannot be resumed: bake refuses it
// and changes nothing, and with --force says what it discards.
TEST_F(FakeBlenderBake, AManifestThatDoesNotReadIsRefusedUnlessForced) {
    fs::create_directories(out_ / "gi");
    write_text_file(out_ / "manifest.json", "{ torn");
    write_exr(out_ / "gi" / "0000.exr", Image(64, 48, 3, 0.5f));
    RunResult r = bake();
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output,
                    "sunlapse: error: " + (out_ / "manifest.json").string() + ": line 1, column ");
    EXPECT_CONTAINS(r.output,
                    "(cannot resume from it); bake into another folder, or pass "
                    "--force to discard its frames and re-bake");
    EXPECT_EQ(read_text(out_ / "manifest.json"), "{ torn");
    EXPECT_TRUE(fs::exists(out_ / "gi" / "0000.exr"));

    r = bake("--force");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_CONTAINS(r.output,
                    "bake: --force: " + (out_ / "manifest.json").string() + ": line 1, column ");
    EXPECT_CONTAINS(r.output, "; discarding its images and logs");
    EXPECT_EQ(rendered().size(), 4u);
}

// An atlas bake makes its lightmap UVs first, in one process; when that
// fails, the bake stops before any frame with the script's own reason.
TEST_F(FakeBlenderBake, AnAtlasSceneThatCannotBeMadeStopsTheBakeInOneLine) {
    write_atlas_scene(dir_ / "court.glb");
    spec_ = write_atlas_spec(dir_, dir_ / "court.glb", AtlasSpec{});
    ScopedEnv fail("FAKE_ATLAS_FAIL", "1");
    const RunResult r = bake();
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output, "sunlapse: error: the atlas scene " +
                                  (out_ / "scene_atlas.glb").string() +
                                  " failed: blender exited with status 1: "
                                  "atlas.texels_per_meter: the charts do not fit (fake); log " +
                                  (out_ / "logs" / "atlas-scene.log").string() + "\n");
    EXPECT_TRUE(rendered().empty()) << "a frame was rendered without its lightmap UVs";
}

TEST_F(FakeBlenderBake, AFolderThatCannotBeMadeIsNamed) {
    std::ofstream(dir_ / "a-file") << "x";
    const RunResult r = run_cli("bake " + quoted(spec_) + " -o " + quoted(dir_ / "a-file" / "out"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.output, "sunlapse: error: " + (dir_ / "a-file" / "out").string() +
                            ": cannot create the bake folder: Not a directory\n");
}

// A batch's log gathers every run's; a failure is told in the latest run's
// words only. Before, a renderer that failed without a word was blamed with
// the previous run's last lines.
TEST_F(FakeBlenderBake, AFailureQuotesOnlyTheLatestRunsLog) {
    {
        // Twice: the first run also renders the sky, into a log of its own.
        ScopedEnv fail("FAKE_FAIL_FRAME", "0");
        for (int run = 0; run < 2; ++run) {
            const RunResult r = bake();
            ASSERT_EQ(r.exit_code, 2);
            ASSERT_NE(r.output.find("fake: exploding on frame 0"), std::string::npos) << r.output;
        }
    }
    ScopedEnv skip("FAKE_SKIP_FRAME", "0");
    const RunResult r = bake();
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output,
                    "frame 0 failed: blender exited with status 0 "
                    "(direct/0000.exr: missing); log ");
    EXPECT_EQ(r.output.find("exploding"), std::string::npos) << r.output;
}

// A parent can hand SIGCHLD = SIG_IGN down through exec; the kernel then
// reaps the renderers unseen. Before, the bake rendered every frame and then
// waited for its renderer forever (here: until timeout's 30 s).
TEST_F(FakeBlenderBake, ABakeStartedWithSigchldIgnoredSeesItsRenderersEnd) {
    const RunResult r = run_command(
        "timeout 30 python3 -c 'import os, signal, sys; "
        "signal.signal(signal.SIGCHLD, signal.SIG_IGN); os.execv(sys.argv[1], sys.argv[1:])' "
        "'" SUNLAPSE_CLI "' bake " +
        quoted(spec_) + " -o " + quoted(out_));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_CONTAINS(r.output, "4 of 4 frames done and the sky");
}

TEST_F(FakeBlenderBake, MissingBlenderNamesThePackage) {
    ScopedEnv path("PATH", "/nonexistent");
    const RunResult r = bake();
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output, "blender: not found on PATH; install the Debian package 'blender'");
}

TEST_F(FakeBlenderBake, FramesSelectsARange) {
    const RunResult r = bake("--frames 1:2");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(rendered(), (std::vector<int>{1, 2}));
    EXPECT_CONTAINS(r.output, "2 of 4 frames done and the sky\n");
    const auto m = manifest();
    EXPECT_EQ(m["frames"][0]["gi"], "");
    EXPECT_EQ(m["frames"][1]["gi"], "gi/0001.exr");
    EXPECT_CONTAINS(bake("--frames 2:9").output,
                    "--frames \"2:9\": frame 9 is past the plan's last frame (3)");
}

// The commands go to a new file: never over the spec or the manifest they
// come from, which stay as they were.
TEST_F(FakeBlenderBake, ABadFramesRangeTouchesNoFolder) {
    const RunResult r = bake("--frames 3:1");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_CONTAINS(r.output, "--frames \"3:1\"");
    EXPECT_FALSE(fs::exists(out_)) << "a refused bake must not make its folder";
}

TEST_F(FakeBlenderBake, EmittedJobsNeverReplaceTheSpecOrTheManifest) {
    const std::string spec = read_text_file(spec_);
    RunResult r = bake("--emit-jobs " + quoted(spec_));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_CONTAINS(r.output, "sunlapse: error: --emit-jobs " + spec_.string() +
                                  ": is the spec; write the output elsewhere\n");
    EXPECT_EQ(read_text_file(spec_), spec);
    const fs::path manifest = out_ / "manifest.json";
    r = bake("--emit-jobs " + quoted(manifest));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_CONTAINS(r.output, "is the bake's manifest; write the output elsewhere");
    EXPECT_NO_THROW(read_manifest(manifest));
    EXPECT_TRUE(rendered().empty());
}

// A job list that cannot be written is refused before the folder is touched:
// before, --force had discarded every image, and a plain run had removed the
// adaptive record, by the time the path was found to be a folder.
TEST_F(FakeBlenderBake, AnUnwritableJobListTouchesNoFolder) {
    ASSERT_EQ(bake().exit_code, 0);
    const std::string old_hash = manifest()["spec_hash"];
    write_text_file(out_ / "adaptive.json", "{}");
    fs::create_directories(dir_ / "a-folder");
    const std::string refusal = "sunlapse: error: --emit-jobs " + (dir_ / "a-folder").string() +
                                ": is a folder, not a file\n";
    RunResult r = bake("--emit-jobs " + quoted(dir_ / "a-folder"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output, refusal);
    EXPECT_TRUE(fs::exists(out_ / "adaptive.json"));
    TinySpec changed;
    changed.samples = 32;
    write_tiny_spec(dir_, changed);
    r = bake("--force --emit-jobs " + quoted(dir_ / "a-folder"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output, refusal);
    EXPECT_EQ(r.output.find("discarding"), std::string::npos) << r.output;
    EXPECT_EQ(manifest()["spec_hash"], old_hash);
    EXPECT_TRUE(fs::exists(out_ / "gi" / "0003.exr"));
}

TEST_F(FakeBlenderBake, EmittedJobsRunElsewhereThenBakeOnlyVerifies) {
    const fs::path jobs = dir_ / "jobs.sh";
    RunResult r = bake("--emit-jobs " + quoted(jobs));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_CONTAINS(r.output, "wrote 4 commands");
    EXPECT_TRUE(rendered().empty()) << "--emit-jobs must not render";
    std::vector<std::string> lines;
    {
        std::ifstream in(jobs);
        for (std::string line; std::getline(in, line);) lines.push_back(line);
    }
    ASSERT_EQ(lines.size(), 4u);
    EXPECT_CONTAINS(lines[0], "--frames 0 --sky");
    EXPECT_CONTAINS(lines[3], "--frames 3");
    // A farm runs each line by itself, in any order.
    for (auto it = lines.rbegin(); it != lines.rend(); ++it)
        ASSERT_EQ(std::system(("/bin/sh -c " + shell_quote(*it)).c_str()), 0) << *it;
    EXPECT_EQ(rendered(), (std::vector<int>{3, 2, 1, 0}));

    r = bake();
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(rendered().size(), 4u) << "verifying must not render again";
    EXPECT_CONTAINS(r.output, "4 of 4 frames done and the sky; complete");
    const auto m = manifest();
    EXPECT_EQ(m["sky"], "sky.exr");
    ASSERT_EQ(m["frames"].size(), 4u);  // "4 of 4 frames", each checked below
    for (const auto& f : m["frames"]) {
        EXPECT_FALSE(f["direct"].get<std::string>().empty());
        EXPECT_EQ(f["render_seconds"], 0.5) << "render seconds come from the jobs' logs";
    }
}

TEST_F(FakeBlenderBake, SecondBakeIntoTheSameFolderIsRefusedWhileTheFirstRuns) {
    ScopedEnv delay("FAKE_DELAY", "1");
    const pid_t pid = start_cli({"bake", spec_.string(), "-o", out_.string()}, dir_ / "first.log");
    ASSERT_TRUE(wait_until([&] { return fs::exists(out_ / "logs"); }, 60));
    const RunResult r = bake();
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output, "another sunlapse bake is rendering into this folder (pid " +
                                  std::to_string(pid) + ")");
}

// Each file the bake itself writes, found as a folder (a user's mkdir, a
// sync tool's conflict copy): one line naming it, exit 2, the folder kept.
TEST_F(FakeBlenderBake, AFileTheBakeWritesThatIsAFolderIsNamed) {
    struct Case {
        const char* file;
        bool after_a_bake;  // the folder is made in a complete bake folder
        const char* error;
    };
    const Case cases[] = {
        {".lock", false, "cannot create the bake folder's lock file: Is a directory"},
        {"logs/frames-0000-0003-sky.log", false, "cannot open the log for writing: Is a directory"},
        {"adaptive.json", true, "cannot remove an earlier run's record: Directory not empty"},
        // With --force, which discards the folder's frames and writes a new
        // manifest (a folder is a manifest that cannot be resumed from).
        {"manifest.json", true, "cannot rename into place: Is a directory"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.file);
        fs::remove_all(out_);
        if (c.after_a_bake) {
            const RunResult first = bake("--jobs 1");
            ASSERT_EQ(first.exit_code, 0) << first.output;
            fs::remove(out_ / c.file);
        }
        // Not empty, so that removing it cannot succeed by accident.
        fs::create_directories(out_ / c.file / "kept");
        const RunResult r = bake("--jobs 1 --force");
        EXPECT_EQ(r.exit_code, 2) << r.output;
        EXPECT_CONTAINS(r.output,
                        "sunlapse: error: " + (out_ / c.file).string() + ": " + c.error + "\n");
        EXPECT_TRUE(fs::is_directory(out_ / c.file / "kept"));
    }
}

}  // namespace
}  // namespace sunlapse
