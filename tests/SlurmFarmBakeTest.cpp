// `sunlapse bake --farm slurm` against a real Slurm: munged, slurmctld and
// slurmd on localhost from a generated slurm.conf (tests/slurm/), one per
// test process. The demo hall at 64x48, 16 samples, three frames (morning,
// noon, evening) and the sky: one array task each. Skips only where Slurm
// cannot start at all (not installed, not root); any other start failure fails.
#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "bake_fixture.h"
#include "local_slurm.h"
#include "sunlapse/bake.h"
#include "sunlapse/error.h"
#include "sunlapse/farm.h"
#include "sunlapse/files.h"
#include "sunlapse/image.h"
#include "sunlapse/manifest.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace sunlapse;
using namespace sunlapse::farm;

namespace {

class SlurmFarmBake : public ::testing::Test {
  protected:
    static void SetUpTestSuite() { slurm_ = std::make_unique<test::LocalSlurm>(); }
    static void TearDownTestSuite() { slurm_.reset(); }

    void SetUp() override {
        if (!slurm_->cannot_start().empty())
            GTEST_SKIP() << "Slurm cannot start here: " << slurm_->cannot_start();
        ASSERT_TRUE(slurm_->running()) << "Slurm failed to start:\n" << slurm_->failure();
        dir_ = test::scratch_dir();
    }

    FarmBakeOptions options(const std::string& out, const test::TinySpec& spec) const {
        FarmBakeOptions o;
        o.bake.spec_path = test::write_tiny_spec(dir_, spec);
        o.bake.out_dir = dir_ / out;
        o.bake.terminal = false;
        o.poll_seconds = 0.2;
        return o;
    }

    // A Blender that answers --version and fails every render after
    // `seconds`, saying why;
    // returns a PATH that finds it first (sbatch passes this process's
    // environment on to the tasks).
    std::string fake_failing_blender(const std::string& why, int seconds = 1) const {
        const fs::path bin = dir_ / "bin";
        fs::create_directories(bin);
        write_text_file(bin / "blender",
                        "#!/bin/sh\n"
                        "if [ \"$1\" = --version ]; then echo 'Blender 9.9 (fake)'; exit 0; fi\n"
                        "sleep " +
                            std::to_string(seconds) + "; echo 'fake blender: " + why +
                            "' >&2; exit 1\n");
        fs::permissions(bin / "blender", fs::perms::owner_all);
        return bin.string() + ":" + std::getenv("PATH");
    }

    static test::TinySpec three_frames() {
        test::TinySpec spec;
        spec.first_minute = 360;  // 06:00, 12:00, 18:00 local: all with the sun up
        spec.last_minute = 1080;
        spec.step_minutes = 360;
        return spec;
    }

    fs::path dir_;
    static std::unique_ptr<test::LocalSlurm> slurm_;
};
std::unique_ptr<test::LocalSlurm> SlurmFarmBake::slurm_;

BakeJob job_for(const fs::path& bake_dir) {
    BakeJob job;
    job.bake_dir = bake_dir;
    job.manifest = read_manifest(bake_dir / "manifest.json");
    return job;
}

// Every image of the bake, by path relative to DIR, with its mtime.
std::map<std::string, fs::file_time_type> image_times(const fs::path& bake_dir, const Manifest& m) {
    std::map<std::string, fs::file_time_type> times;
    for (const ManifestFrame& f : m.frames)
        for (const std::string& relative : {direct_image_path(f.index), gi_image_path(f.index)})
            if (fs::exists(bake_dir / relative))
                times[relative] = fs::last_write_time(bake_dir / relative);
    if (fs::exists(bake_dir / kSkyImagePath))
        times[kSkyImagePath] = fs::last_write_time(bake_dir / kSkyImagePath);
    return times;
}

double largest_difference(const Image& a, const Image& b) {
    double largest = 0;
    for (std::size_t i = 0; i < a.pixels.size() && i < b.pixels.size(); ++i)
        largest = std::max(largest, double(std::abs(a.pixels[i] - b.pixels[i])));
    return largest;
}

}  // namespace

TEST_F(SlurmFarmBake, BakesTheFramesTheLocalRunnerBakes) {
    const FarmBakeOptions farm = options("farm", three_frames());
    const test::RunResult local =
        test::run_cli("bake " + test::quoted(farm.bake.spec_path) + " -o " +
                      test::quoted(dir_ / "local") + " --threads 1");
    ASSERT_EQ(local.exit_code, 0) << local.output;

    const FarmBakeSummary summary = bake_on_slurm(farm);
    EXPECT_EQ(summary.tasks_submitted, 4);  // three frames and the sky
    EXPECT_TRUE(summary.failures.empty());
    EXPECT_TRUE(summary.complete());

    const Manifest local_manifest = read_manifest(dir_ / "local" / "manifest.json");
    const Manifest farm_manifest = read_manifest(dir_ / "farm" / "manifest.json");
    ASSERT_EQ(farm_manifest.frames.size(), 3u);
    ASSERT_EQ(farm_manifest.frames.size(), local_manifest.frames.size());
    EXPECT_EQ(farm_manifest.sky, local_manifest.sky);
    EXPECT_EQ(farm_manifest.renderer_version, local_manifest.renderer_version);
    const BakeJob farm_job = job_for(dir_ / "farm");
    for (std::size_t i = 0; i < farm_manifest.frames.size(); ++i) {
        const ManifestFrame& f = farm_manifest.frames[i];
        const ManifestFrame& l = local_manifest.frames[i];
        EXPECT_EQ(f.minute, l.minute);
        EXPECT_EQ(f.direct, l.direct);
        EXPECT_EQ(f.gi, l.gi);
        EXPECT_FALSE(f.direct.empty());
        EXPECT_EQ(frame_problem(farm_job, f.index), "");
        EXPECT_GT(f.render_seconds, 0)
            << "frame " << f.index << ": render seconds not read from its log";
        // The same renderer, scene, samples and seed: only float summation
        // order may differ, so a hundredth of the brightest pixel is a wide
        // bound that still catches a wrong sun, camera or frame.
        for (const std::string& relative : {f.direct, f.gi}) {
            const Image a = read_image(dir_ / "farm" / relative);
            const Image b = read_image(dir_ / "local" / relative);
            EXPECT_LE(largest_difference(a, b), 0.01 * test::max_of(b)) << relative;
        }
    }
    EXPECT_EQ(sky_problem(farm_job), "");
    // Each task left its Slurm log where failures are looked up.
    const SlurmSubmission record = read_submission(dir_ / "farm");
    EXPECT_EQ(record.job_id, summary.job_id);
    for (int i = 0; i < 4; ++i)
        EXPECT_TRUE(fs::exists(task_log_path(dir_ / "farm", record.job_id, i))) << i;

    // Nothing left to do: a rerun submits nothing, and removes what a task
    // killed on another node would have left (docs/farm.md).
    const fs::path leftover = dir_ / "farm" / "gi" / ".tmp-othernode-41-gi-0001.exr";
    std::ofstream(leftover) << "partial";
    std::ostringstream said;
    std::streambuf* const old = std::cerr.rdbuf(said.rdbuf());
    const FarmBakeSummary again = bake_on_slurm(farm);
    std::cerr.rdbuf(old);
    EXPECT_EQ(again.tasks_submitted, 0);
    EXPECT_TRUE(again.complete());
    EXPECT_FALSE(fs::exists(leftover));
    EXPECT_CONTAINS(said.str(),
                    "bake: nothing to submit to Slurm\nbake: " + (dir_ / "farm").string() +
                        ": 3 of 3 frames done and the sky; complete\n");
}

TEST_F(SlurmFarmBake, ACancelledTaskAloneIsRenderedAgainOnRerun) {
    FarmBakeOptions farm = options("farm", three_frames());
    farm.wait = false;
    farm.slurm.max_parallel = 1;  // sky, frame 0, frame 1, frame 2, one after another
    const FarmBakeSummary submitted = bake_on_slurm(farm);
    ASSERT_FALSE(submitted.job_id.empty());
    EXPECT_TRUE(submitted.job_live);
    const SlurmSubmission record = read_submission(farm.bake.out_dir);
    ASSERT_EQ(record.tasks.size(), 4u);
    ASSERT_EQ(record.tasks[2].frame_index, 1);

    // A second submission while the first is queued would render frames twice.
    try {
        bake_on_slurm(farm);
        ADD_FAILURE() << "a second submission was accepted while job " << submitted.job_id
                      << " runs";
    } catch (const Error& e) {
        EXPECT_CONTAINS(std::string(e.what()),
                        "Slurm job " + submitted.job_id + " of an earlier bake still has");
    }

    // Cancel frame 1's task while its Blender runs: the renderer's log exists
    // and it has not reported the frame done.
    const fs::path frame1_log = farm.bake.out_dir / "logs" / "frame-0001.log";
    const bool rendering = test::wait_until(
        [&] {
            const SlurmProgress p = query_slurm_progress(record);
            return p.states.at(2) == TaskState::running && fs::exists(frame1_log) &&
                   test::read_text(frame1_log).find("sunlapse: done frame 1") == std::string::npos;
        },
        180);
    ASSERT_TRUE(rendering) << "frame 1's task never ran";
    const test::RunResult cancel = test::run_command("scancel " + record.job_id + "_2");
    ASSERT_EQ(cancel.exit_code, 0) << cancel.output;
    wait_for_slurm(
        record, [](const SlurmProgress&) {}, 0.2);

    const FarmBakeSummary status = slurm_bake_status(farm);
    EXPECT_FALSE(status.job_live);
    EXPECT_EQ(status.frames_valid, 2);
    EXPECT_TRUE(status.sky_valid);
    ASSERT_EQ(status.failures.size(), 1u);
    EXPECT_CONTAINS(status.failures[0], "frame 1 (Slurm array task " + record.job_id +
                                            "_2, CANCELLED; direct/0001.exr");
    EXPECT_CONTAINS(status.failures[0], "CANCELLED AT");  // slurmstepd's line, from the log's tail

    const auto before = image_times(farm.bake.out_dir, job_for(farm.bake.out_dir).manifest);
    ASSERT_EQ(before.size(), 5u);  // frames 0 and 2 (direct, gi) and the sky
    ASSERT_EQ(before.count(direct_image_path(1)), 0u);

    // What the cancelled task would have left had it run on another node:
    // no task may remove it, the bake does once the job has ended complete.
    const fs::path leftover = farm.bake.out_dir / "direct" / ".tmp-othernode-41-direct-0001.exr";
    std::ofstream(leftover) << "partial";
    farm.wait = true;
    const FarmBakeSummary rerun = bake_on_slurm(farm);
    EXPECT_EQ(rerun.tasks_submitted, 1);
    EXPECT_TRUE(rerun.complete());
    EXPECT_FALSE(fs::exists(leftover));
    const SlurmSubmission second = read_submission(farm.bake.out_dir);
    ASSERT_EQ(second.tasks.size(), 1u);
    EXPECT_EQ(second.tasks[0].frame_index, 1);

    const auto after = image_times(farm.bake.out_dir, job_for(farm.bake.out_dir).manifest);
    EXPECT_EQ(after.size(), 7u);
    for (const auto& [relative, time] : before)
        EXPECT_EQ(after.at(relative), time) << relative << " was rendered again";
    const Manifest m = read_manifest(farm.bake.out_dir / "manifest.json");
    EXPECT_EQ(m.frames[1].direct, direct_image_path(1));
}

TEST_F(SlurmFarmBake, FailedTasksAreNamedWithTheirFrameAndSlurmLog) {
    const test::ScopedEnv path("PATH", fake_failing_blender("out of memory on purpose"));

    test::TinySpec spec;
    spec.first_minute = spec.last_minute = 720;  // one frame
    const FarmBakeOptions farm = options("farm", spec);
    try {
        bake_on_slurm(farm);
        FAIL() << "a failing renderer passed";
    } catch (const Error& e) {
        const std::string message = e.what();
        EXPECT_CONTAINS(message, "2 of 2 Slurm tasks of job");
        EXPECT_CONTAINS(message, "sky (Slurm array task");
    }
    const SlurmSubmission record = read_submission(farm.bake.out_dir);
    const FarmBakeSummary status = slurm_bake_status(farm);
    ASSERT_EQ(status.failures.size(), 2u);
    EXPECT_CONTAINS(status.failures[1],
                    "frame 0 (Slurm array task " + record.job_id + "_1, FAILED; direct/0000.exr");
    // The renderer's own last words, copied from its log into the Slurm log.
    EXPECT_CONTAINS(status.failures[1], "fake blender: out of memory on purpose");
    EXPECT_EQ(status.frames_valid, 0);
}

TEST_F(SlurmFarmBake, CommandLineSubmitsWithoutWaitingAndReportsStatus) {
    // This is about the verb, not the images: the fake Blender will do.
    const test::ScopedEnv path("PATH", fake_failing_blender("gave up"));
    test::TinySpec spec;
    spec.first_minute = spec.last_minute = 720;
    const std::string bake = "bake " + test::quoted(test::write_tiny_spec(dir_, spec)) + " -o " +
                             test::quoted(dir_ / "farm") + " --farm slurm";

    // Bad input first: each named, nothing submitted.
    test::RunResult r = test::run_cli(bake + " --jobs 2");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output, "--jobs: the local runner's; with --farm, --max-parallel limits");
    r = test::run_cli(bake + " --adaptive");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output, "--adaptive: not with --farm");
    r = test::run_cli(bake + " --sbatch-arg=--no-such-sbatch-option");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output, "sbatch refused");
    EXPECT_CONTAINS(r.output, "no-such-sbatch-option");
    r = test::run_cli("bake " + test::quoted(dir_ / "spec.json") + " -o " +
                      test::quoted(dir_ / "farm") + " --status");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_CONTAINS(r.output, "--status requires --farm");
    r = test::run_cli(bake + " --status");  // sbatch refused, so nothing was recorded
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output, "no Slurm submission recorded here");

    r = test::run_cli(
        bake + " --no-wait --max-parallel 1 --partition debug --sbatch-arg=--job-name=cli-test");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const SlurmSubmission record = read_submission(dir_ / "farm");
    EXPECT_CONTAINS(r.output,
                    "\n" + record.job_id + "\n");  // the job id alone on its line, for scripts
    // --sbatch-arg overrides the script's own job name (scontrol keeps ended jobs).
    const test::RunResult job = test::run_command("scontrol -o show job " + record.job_id);
    EXPECT_CONTAINS(job.output, "JobName=cli-test ");
    EXPECT_CONTAINS(job.output, "Partition=debug ");

    // --status exits 1 until the bake is complete, and names failures once the job ended.
    const bool ended = test::wait_until([&] { return !query_slurm_progress(record).live(); }, 120);
    ASSERT_TRUE(ended);
    r = test::run_cli(bake + " --status");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_CONTAINS(r.output, "bake: Slurm job " + record.job_id + " [");
    EXPECT_CONTAINS(r.output, "2/2 ended");
    EXPECT_CONTAINS(r.output, "failed: frame 0 (Slurm array task " + record.job_id + "_1, FAILED");
    EXPECT_CONTAINS(r.output, "fake blender: gave up");
    EXPECT_CONTAINS(r.output, "0 of 1 frames done, sky missing");
}

// --status knows a POV-Ray bake's frames have no noise image: before, it read
// the manifest as a Blender bake's, called every frame failed and exited 1
// on a complete bake forever.
TEST_F(SlurmFarmBake, StatusOfACompletePovrayBakeIsComplete) {
    if (!test::have_program("povray"))
        GTEST_SKIP() << "povray is not on PATH (Debian package povray)";
    test::TinySpec spec;
    spec.renderer = "povray";
    spec.first_minute = spec.last_minute = 720;
    const std::string bake = "bake " + test::quoted(test::write_tiny_spec(dir_, spec)) + " -o " +
                             test::quoted(dir_ / "pov") + " --farm slurm";
    test::RunResult r = test::run_cli(bake);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = test::run_cli(bake + " --status");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_CONTAINS(r.output, "1 of 1 frames done and the sky");
    EXPECT_EQ(r.output.find("failed"), std::string::npos) << r.output;
}

// A rerun while an earlier job is live is refused before anything is
// discarded: before, --force deleted the folder's images and rewrote its
// manifest first, and the live job's tasks then delivered frames of the old
// spec into the new bake.
TEST_F(SlurmFarmBake, ALiveJobIsRefusedBeforeForceDiscardsAnything) {
    test::TinySpec spec = three_frames();
    const fs::path spec_path = test::write_tiny_spec(dir_, spec);
    const std::string bake =
        "bake " + test::quoted(spec_path) + " -o " + test::quoted(dir_ / "farm");
    test::RunResult r = test::run_cli(bake + " --frames 0:0");  // frame 0 and the sky, here
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const std::string hash = read_manifest(dir_ / "farm" / "manifest.json").spec_hash;
    {
        const test::ScopedEnv path("PATH", fake_failing_blender("too slow", 120));
        r = test::run_cli(bake + " --farm slurm --no-wait");
        ASSERT_EQ(r.exit_code, 0) << r.output;
    }
    const SlurmSubmission live = read_submission(dir_ / "farm");
    spec.samples = 32;
    test::write_tiny_spec(dir_, spec);
    r = test::run_cli(bake + " --farm slurm --force");
    test::run_command("scancel " + live.job_id);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_CONTAINS(r.output, "Slurm job " + live.job_id + " of an earlier bake still has");
    EXPECT_EQ(r.output.find("discarding"), std::string::npos) << r.output;
    EXPECT_TRUE(fs::exists(dir_ / "farm" / "gi" / "0000.exr"));
    EXPECT_EQ(read_manifest(dir_ / "farm" / "manifest.json").spec_hash, hash);
}
