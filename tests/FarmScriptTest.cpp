// The Slurm farm's pure half: the job array script, the sbatch command line,
// reading what squeue/scontrol/sacct print, and the submission record. The
// script is also run by bash here (as a Slurm node would, with its array task
// id set) to check that task i runs command i and nothing else.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "bake_fixture.h"
#include "sunlapse/error.h"
#include "sunlapse/farm.h"
#include "sunlapse/files.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace sunlapse;
using namespace sunlapse::farm;

namespace {

std::vector<FarmTask> three_tasks(const fs::path& dir) {
    // Each task leaves a file named after itself, so running the script shows
    // which task ran; quotes and a pipe check that commands pass verbatim.
    return {{kSkyTask, "echo 'it is the sky' > " + test::quoted(dir / "ran-sky"), dir / "sky.log"},
            {0, "printf '%s\\n' \"frame zero\" | cat > " + test::quoted(dir / "ran-0"),
             dir / "frame-0.log"},
            {7,
             "echo seven > " + test::quoted(dir / "ran-7") + "; echo 'renderer says why' >> " +
                 test::quoted(dir / "frame-7.log") + "; exit 5",
             dir / "frame-7.log"}};
}

int run_script_as_task(const fs::path& script, const std::string& task_id, const fs::path& out) {
    const std::string command =
        (task_id.empty() ? "env -u SLURM_ARRAY_TASK_ID" : "SLURM_ARRAY_TASK_ID=" + task_id) +
        " bash " + test::quoted(script) + " > " + test::quoted(out) + " 2>&1";
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::size_t count(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
}

}  // namespace

TEST(FarmScript, DirectivesNameTheArrayThrottleLogsAndFolder) {
    const fs::path dir = test::scratch_dir();
    SlurmOptions options;
    options.max_parallel = 2;
    options.partition = "render";
    options.cpus_per_task = 3;
    const std::string script = slurm_array_script(three_tasks(dir), dir, options);
    EXPECT_EQ(script.rfind("#!/bin/bash\n", 0), 0u);
    EXPECT_NE(script.find("#SBATCH --array=0-2%2\n"), std::string::npos) << script;
    EXPECT_NE(script.find("#SBATCH --partition=\"render\"\n"), std::string::npos) << script;
    EXPECT_NE(
        script.find("#SBATCH --output=\"" + (dir / "logs" / "slurm-%A_%a.log").string() + "\"\n"),
        std::string::npos)
        << script;
    EXPECT_NE(script.find("#SBATCH --chdir=\"" + dir.string() + "\"\n"), std::string::npos)
        << script;
    EXPECT_NE(script.find("#SBATCH --job-name=\"sunlapse-bake\"\n"), std::string::npos) << script;
    EXPECT_NE(script.find("#SBATCH --cpus-per-task=3\n"), std::string::npos) << script;
    EXPECT_EQ(count(script, "task_0() {"), 1u);
    EXPECT_EQ(count(script, "task_2() {  # frame 7"), 1u);
    EXPECT_EQ(count(script, "task_3() {"), 0u);
}

TEST(FarmScript, NoThrottleAndNoPartitionUnlessAsked) {
    const fs::path dir = test::scratch_dir();
    const std::string script = slurm_array_script(three_tasks(dir), dir, {});
    EXPECT_NE(script.find("#SBATCH --array=0-2\n"), std::string::npos) << script;
    EXPECT_EQ(script.find("--partition"), std::string::npos) << script;
}

TEST(FarmScript, EachArrayTaskRunsItsOwnCommandOnly) {
    const fs::path dir = test::scratch_dir();
    const fs::path script = dir / "array.sh";
    write_text_file(script, slurm_array_script(three_tasks(dir), dir, {}));

    EXPECT_EQ(run_script_as_task(script, "1", dir / "out-1"), 0) << read_text_file(dir / "out-1");
    EXPECT_EQ(read_text_file(dir / "ran-0"), "frame zero\n");
    EXPECT_FALSE(fs::exists(dir / "ran-sky"));
    EXPECT_FALSE(fs::exists(dir / "ran-7"));
    EXPECT_NE(read_text_file(dir / "out-1").find("array task 1 renders frame 0"),
              std::string::npos);

    EXPECT_EQ(run_script_as_task(script, "0", dir / "out-0"), 0);
    EXPECT_EQ(read_text_file(dir / "ran-sky"), "it is the sky\n");
    EXPECT_EQ(read_text_file(dir / "out-0").find("failed"), std::string::npos);
    // The task's exit status is the script's (Slurm marks the task FAILED),
    // and its renderer log's end follows in the Slurm log.
    EXPECT_EQ(run_script_as_task(script, "2", dir / "out-2"), 5);
    EXPECT_EQ(read_text_file(dir / "ran-7"), "seven\n");
    const std::string out = read_text_file(dir / "out-2");
    EXPECT_NE(out.find("frame 7 failed (exit status 5); the end of " +
                       (dir / "frame-7.log").string() + ":\nrenderer says why\n"),
              std::string::npos)
        << out;
}

TEST(FarmScript, RefusesATaskIdItDoesNotHaveAndRunningOutsideSlurm) {
    const fs::path dir = test::scratch_dir();
    const fs::path script = dir / "array.sh";
    write_text_file(script, slurm_array_script(three_tasks(dir), dir, {}));
    EXPECT_EQ(run_script_as_task(script, "3", dir / "out"), 2);
    EXPECT_NE(read_text_file(dir / "out").find("this job array has no task 3"), std::string::npos);
    EXPECT_NE(run_script_as_task(script, "", dir / "out"), 0);
    EXPECT_NE(read_text_file(dir / "out").find("submit it with sbatch"), std::string::npos);
}

TEST(FarmScript, RefusesAFolderThatAnSbatchLineCannotCarry) {
    try {
        slurm_array_script({{0, "true"}}, "/tmp/a\"b", {});
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("bake folder '/tmp/a\"b'"), std::string::npos)
            << e.what();
    }
    SlurmOptions quoted_partition;
    quoted_partition.partition = "gpu\"x";
    try {
        slurm_array_script({{0, "true"}}, "/tmp/ab", quoted_partition);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()),
                  "farm: the partition 'gpu\"x' holds a double quote or a newline, which an "
                  "#SBATCH line cannot carry");
    }
}

TEST(FarmScript, SbatchArgsComeBeforeTheScriptSoTheyOverrideItsDirectives) {
    SlurmOptions options;
    options.sbatch_args = {"--account=lighting", "--time=01:00:00"};
    const auto command = sbatch_command("/bake/farm/slurm-array.sh", options);
    const std::vector<std::string> expected{"sbatch", "--parsable", "--account=lighting",
                                            "--time=01:00:00", "/bake/farm/slurm-array.sh"};
    EXPECT_EQ(command, expected);
}

TEST(FarmScript, ReadsTheJobIdThatSbatchPrints) {
    EXPECT_EQ(parse_sbatch_job_id("1234\n"), "1234");
    EXPECT_EQ(parse_sbatch_job_id("sbatch: warning: something\n987;farm-cluster\n"), "987");
    try {
        parse_sbatch_job_id("sbatch: error: Batch job submission failed\n");
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("sbatch printed no job id: 'sbatch: error"),
                  std::string::npos)
            << e.what();
    }
}

TEST(FarmScript, ReadsSqueueLinesAndPendingRanges) {
    // As `squeue -h -r -j 57 -o "%i %T"` prints them; 58_1 is another job.
    const auto states = parse_squeue_states(
        "57_0 RUNNING\n57_[2-4%2] PENDING\n58_1 RUNNING\n57_1 COMPLETING\n", "57");
    const std::map<int, TaskState> expected{{0, TaskState::running},
                                            {1, TaskState::running},
                                            {2, TaskState::pending},
                                            {3, TaskState::pending},
                                            {4, TaskState::pending}};
    EXPECT_EQ(states, expected);
}

TEST(FarmScript, ReadsScontrolAndSacct) {
    // Trimmed lines as Slurm 22.05 prints them.
    const std::string scontrol =
        "JobId=4 ArrayJobId=3 ArrayTaskId=0 ArrayTaskThrottle=2 JobName=wrap JobState=COMPLETED "
        "Reason=None\n"
        "JobId=5 ArrayJobId=3 ArrayTaskId=1 JobName=wrap JobState=CANCELLED Reason=None\n"
        "JobId=6 ArrayJobId=3 ArrayTaskId=2 JobName=wrap JobState=FAILED Reason=NonZeroExitCode\n"
        "JobId=3 ArrayJobId=3 ArrayTaskId=3-5%2 JobName=wrap JobState=PENDING "
        "Reason=JobArrayTaskLimit\n"
        "JobId=9 ArrayJobId=8 ArrayTaskId=0 JobName=wrap JobState=COMPLETED Reason=None\n";
    const std::map<int, TaskState> expected{{0, TaskState::completed}, {1, TaskState::cancelled},
                                            {2, TaskState::failed},    {3, TaskState::pending},
                                            {4, TaskState::pending},   {5, TaskState::pending}};
    EXPECT_EQ(parse_scontrol_states(scontrol, "3"), expected);

    const std::string sacct =
        "3_0|COMPLETED\n3_1|CANCELLED by 0\n3_2|FAILED\n3_[3-5%2]|PENDING\n8_0|COMPLETED\n";
    EXPECT_EQ(parse_sacct_states(sacct, "3"), expected);
}

TEST(FarmScript, SubmissionRecordRoundTrips) {
    const fs::path dir = test::scratch_dir();
    const SlurmSubmission written{"4711", three_tasks(dir)};
    write_submission(dir, written);
    const SlurmSubmission read = read_submission(dir);
    EXPECT_EQ(read.job_id, "4711");
    ASSERT_EQ(read.tasks.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_EQ(read.tasks[i].frame_index, written.tasks[i].frame_index);
        EXPECT_EQ(read.tasks[i].command, written.tasks[i].command);
        EXPECT_EQ(read.tasks[i].renderer_log, written.tasks[i].renderer_log);
    }
}

TEST(FarmScript, MissingOrBrokenRecordIsNamed) {
    const fs::path dir = test::scratch_dir();
    try {
        read_submission(dir);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("slurm-job.json: no Slurm submission recorded here"),
                  std::string::npos)
            << e.what();
    }
    fs::create_directories(dir / "farm");
    write_text_file(submission_record_path(dir), "{\"format_version\": 1, \"tasks\": []}");
    try {
        read_submission(dir);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("slurm-job.json: not a Slurm submission record"),
                  std::string::npos)
            << e.what();
    }
    // A record a later sunlapse wrote.
    write_submission(dir, SlurmSubmission{"4711", three_tasks(dir)});
    std::string record = read_text_file(submission_record_path(dir));
    const std::string version = "\"format_version\": 1";
    ASSERT_NE(record.find(version), std::string::npos) << record;
    record.replace(record.find(version), version.size(), "\"format_version\": 2");
    write_text_file(submission_record_path(dir), record);
    try {
        read_submission(dir);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()),
                  submission_record_path(dir).string() + ": format_version 2 is not 1");
    }
}

TEST(FarmScript, FailedTasksAreNamedWithTheirFrameStateAndLogTail) {
    const fs::path dir = test::scratch_dir();
    const SlurmSubmission submission{"42", three_tasks(dir)};
    fs::create_directories(dir / "logs");
    write_text_file(task_log_path(dir, "42", 1),
                    "sunlapse: array task 1 renders frame 0\nline 2\nline 3\n\nline 4\n"
                    "slurmstepd: error: *** JOB 44 CANCELLED ***\n");
    SlurmProgress progress;
    progress.states = {
        {0, TaskState::completed}, {1, TaskState::cancelled}, {2, TaskState::failed}};
    // Only the sky's outputs are valid; frame 7 failed without a log.
    const auto reports = failed_task_reports(dir, submission, progress, [](const FarmTask& task) {
        return task.frame_index == kSkyTask
                   ? std::string()
                   : "gi/" + std::to_string(task.frame_index) + ": missing";
    });
    ASSERT_EQ(reports.size(), 2u);
    EXPECT_EQ(
        reports[0],
        "frame 0 (Slurm array task 42_1, CANCELLED; gi/0: missing): line 2 | line 3 | line 4 | "
        "slurmstepd: error: *** JOB 44 CANCELLED ***");
    EXPECT_NE(
        reports[1].find("frame 7 (Slurm array task 42_2, FAILED; gi/7: missing): no Slurm log at"),
        std::string::npos)
        << reports[1];
}

TEST(FarmScript, ProgressLineCountsEndedRunningQueued) {
    SlurmProgress progress;
    progress.queued = 1;
    progress.running = 1;
    progress.finished = 2;
    EXPECT_EQ(progress_line(progress, 8), "[####----] 2/4 ended, 1 running, 1 queued");
}

// A machine without Slurm's client tools is told so before the bake folder
// is planned. Before, the folder and its manifest were written first.
TEST(FarmScript, AMachineWithoutSlurmIsToldBeforeTheFolderIsTouched) {
    const fs::path dir = test::scratch_dir();
    const fs::path spec = test::write_tiny_spec(dir, test::TinySpec{});
    const test::RunResult r =
        test::run_command("PATH=/nonexistent '" SUNLAPSE_CLI "' bake '" + spec.string() + "' -o '" +
                          (dir / "bake").string() + "' --farm slurm");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(r.output,
              "sunlapse: error: sbatch: not found on PATH; install Slurm's client tools (Debian "
              "package slurm-client)\n");
    EXPECT_FALSE(fs::exists(dir / "bake"));
}

// Slurm's tools answer in several lines; a refusal quotes them in one.
TEST(FarmScript, WhatSqueueSaysIsQuotedInOneLine) {
    const fs::path dir = test::scratch_dir();
    fs::create_directories(dir / "bin");
    std::ofstream(dir / "bin" / "squeue") << "#!/bin/sh\n"
                                             "echo 'squeue: error: no controller' >&2\n"
                                             "echo '' >&2\n"
                                             "echo 'squeue: fatal: no configuration' >&2\n"
                                             "exit 1\n";
    fs::permissions(dir / "bin" / "squeue", fs::perms::owner_all);
    const test::ScopedEnv path("PATH", (dir / "bin").string() + ":" + std::getenv("PATH"));
    try {
        query_slurm_progress(SlurmSubmission{"57", three_tasks(dir)});
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()),
                  "farm: squeue failed for job 57: squeue: error: no controller | squeue: fatal: "
                  "no configuration");
    }
}

// --status reads the renderer from the bake's manifest; a manifest edited to
// name another is refused naming the file.
TEST(FarmScript, StatusNamesTheManifestWhoseRendererItCannotRead) {
    const fs::path dir = test::scratch_dir();
    const fs::path spec = test::write_tiny_spec(dir, test::TinySpec{});
    const fs::path bake = dir / "bake";
    ASSERT_EQ(test::run_cli("plan " + test::quoted(spec) + " -o " + test::quoted(bake)).exit_code,
              0);
    std::string manifest = test::read_text(bake / "manifest.json");
    const std::string blender = "\"renderer\": \"blender\"";
    ASSERT_NE(manifest.find(blender), std::string::npos) << manifest;
    manifest.replace(manifest.find(blender), blender.size(), "\"renderer\": \"cycles\"");
    write_text_file(bake / "manifest.json", manifest);
    write_submission(bake, SlurmSubmission{"57", three_tasks(dir)});
    const test::RunResult r = test::run_cli("bake " + test::quoted(spec) + " -o " +
                                            test::quoted(bake) + " --farm slurm --status");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(r.output, "sunlapse: error: " + (bake / "manifest.json").string() +
                            ": renderer: must be blender or povray, got \"cycles\"\n");
}
