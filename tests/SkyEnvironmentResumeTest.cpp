// An atlas bake whose sky was rendered before bake_scripts/blender_sky_environment.py
// existed gets its sky_environment.exr on the next `sunlapse bake` (resume),
// from one process of its own (bake.h sky_work(), render_sky_environment()).
// Without a real renderer: what is missing decides what runs, the command is
// the standalone script's, and a fake `blender` shows the runner takes its
// output and names its failures. The real run on the atlas demo's bake is in
// docs/bake.md "Resume" (4 s, the environment byte-identical to the sky
// process's).
#include <gtest/gtest.h>

#include <fstream>
#include <thread>

#include <signal.h>
#include <unistd.h>

#include "sunlapse/bake.h"
#include "sunlapse/error.h"
#include "sunlapse/image.h"
#include "sunlapse/process.h"
#include "test_support.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;

BakeJob atlas_job(const fs::path& dir) {
    BakeJob job;
    job.bake_dir = dir;
    job.manifest.mode = "atlas";
    job.manifest.width = job.manifest.height = 16;  // the atlas texture (sky.exr's size)
    job.renderer = Renderer::blender;
    job.scripts_dir = "/src/bake_scripts";
    return job;
}

// A cubemap strip of six faces `face` texels wide.
Image strip(int face) {
    return Image(face, 6 * face, 3, 0.5f);
}

TEST(SkyWork, WhatIsMissingDecidesWhatRuns) {
    const fs::path dir = test::scratch_dir();
    BakeJob job = atlas_job(dir);

    // Nothing there: the sky's process, which renders the environment too.
    SkyWork work = sky_work(job);
    EXPECT_TRUE(work.sky);
    EXPECT_FALSE(work.environment_alone);

    // A sky from before the environment existed: the environment alone.
    write_exr(dir / kSkyImagePath, Image(16, 16, 3, 1.0f));
    work = sky_work(job);
    EXPECT_FALSE(work.sky);
    EXPECT_TRUE(work.environment_alone);
    EXPECT_EQ(sky_environment_problem(job), "sky_environment.exr: missing");

    // One that is not a strip of six square faces is rendered again.
    write_exr(dir / kSkyEnvironmentPath, Image(4, 20, 3, 1.0f));
    EXPECT_TRUE(sky_work(job).environment_alone);
    EXPECT_EQ(sky_environment_problem(job),
              "sky_environment.exr: 4x20, not a cubemap strip of six square faces");
    std::ofstream(dir / kSkyEnvironmentPath) << "not an EXR";
    EXPECT_TRUE(sky_work(job).environment_alone);
    EXPECT_NE(sky_environment_problem(job).find("sky_environment.exr: unreadable"),
              std::string::npos)
        << sky_environment_problem(job);

    // Both there: nothing runs.
    write_exr(dir / kSkyEnvironmentPath, strip(4));
    work = sky_work(job);
    EXPECT_FALSE(work.sky);
    EXPECT_FALSE(work.environment_alone);

    // Screen bakes have no environment: its absence is never work.
    fs::remove(dir / kSkyEnvironmentPath);
    job.manifest.mode = "screen";
    EXPECT_EQ(sky_environment_problem(job), "");
    EXPECT_FALSE(sky_work(job).environment_alone);
}

TEST(SkyWork, TheCommandIsTheStandaloneScriptsOwn) {
    BakeJob job = atlas_job("/farm/bake dir");
    const RenderCommand command = sky_environment_command(job, 2);
    const std::vector<std::string> expected = {"blender",
                                               "-b",
                                               "--factory-startup",
                                               "-noaudio",
                                               "-P",
                                               "/src/bake_scripts/blender_sky_environment.py",
                                               "--",
                                               "--manifest",
                                               "/farm/bake dir/manifest.json",
                                               "--out",
                                               "/farm/bake dir",
                                               "--threads",
                                               "2"};
    EXPECT_EQ(command.argv, expected);
    EXPECT_EQ(command.log_path, fs::path("/farm/bake dir/logs/sky-environment.log"));
    EXPECT_EQ(command.working_dir, fs::path("/farm/bake dir"));
}

// A fake `blender`: `behaviour` is a sh snippet run with $OUT set to the
// value after --out.
fs::path fake_blender(const fs::path& dir, const std::string& behaviour) {
    const fs::path path = dir / "fake-blender";
    std::ofstream(path) << "#!/bin/sh\n"
                        << "while [ $# -gt 0 ]; do [ \"$1\" = --out ] && OUT=\"$2\"; shift; done\n"
                        << behaviour << "\n";
    fs::permissions(path, fs::perms::owner_all);
    return path;
}

TEST(SkyWork, TheEnvironmentsProcessRunsAndItsFailuresAreNamed) {
    const fs::path scratch = test::scratch_dir();
    const fs::path dir = scratch / "bake";
    fs::create_directories(dir);
    BakeJob job = atlas_job(dir);
    write_exr(scratch / "made.exr", strip(4));

    job.blender_program = fake_blender(scratch, "cp '" + (scratch / "made.exr").string() +
                                                    "' \"$OUT/sky_environment.exr\"")
                              .string();
    render_sky_environment(job);
    EXPECT_EQ(sky_environment_problem(job), "");
    EXPECT_FALSE(sky_work(job).environment_alone);

    // The script's own reason, and the log to read.
    fs::remove(dir / kSkyEnvironmentPath);
    job.blender_program =
        fake_blender(scratch,
                     "echo 'blender_sky_environment: error: no world in the scene' >&2; "
                     "exit 1")
            .string();
    std::string message = test::error_of([&] { render_sky_environment(job); });
    EXPECT_NE(message.find("the sky environment failed: blender"), std::string::npos) << message;
    EXPECT_NE(message.find("no world in the scene"), std::string::npos) << message;
    EXPECT_NE(message.find((dir / "logs" / "sky-environment.log").string()), std::string::npos)
        << message;

    // Exit 0 but nothing written is a failure too.
    job.blender_program = fake_blender(scratch, "exit 0").string();
    message = test::error_of([&] { render_sky_environment(job); });
    EXPECT_NE(message.find("sky_environment.exr: missing"), std::string::npos) << message;
}

// After run_bake() installs its interrupt handlers a SIGINT only sets a
// flag; the environment's own process must look at it. Before, the bake
// waited the renderer out, wrote the image and exited 0.
TEST(SkyWork, AnInterruptStopsTheEnvironmentsProcess) {
    const fs::path scratch = test::scratch_dir();
    const fs::path dir = scratch / "bake";
    fs::create_directories(dir);
    BakeJob job = atlas_job(dir);
    job.blender_program = fake_blender(scratch, "sleep 30").string();
    install_interrupt_handlers();
    std::thread interrupt([] {
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
        ::kill(::getpid(), SIGINT);
    });
    const auto start = std::chrono::steady_clock::now();
    const std::string message = test::error_of([&] { render_sky_environment(job); });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    interrupt.join();
    clear_interrupt_request();
    EXPECT_EQ(message.rfind("interrupted: the sky environment was not finished", 0), 0u) << message;
    // 10 s: the interrupt comes at 0.5 s and the renderer gets 2 s to stop
    // before it is killed; waiting it out would take 30.
    EXPECT_LT(seconds, 10.0);
}

}  // namespace
}  // namespace sunlapse
