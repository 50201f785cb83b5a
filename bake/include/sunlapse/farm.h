// Baking on a render farm: the frames still to render go to a scheduler as
// one Slurm job array instead of the local runner. Each array task runs the
// same self-contained per-frame shell command that the local runner and
// `--emit-jobs` use, and writes straight into the bake folder, so the folder
// must be on a filesystem that the submitting machine and every node share
// (docs/farm.md). Which frames need rendering, whether a frame's images are
// valid and how the manifest is completed stay the bake's (bake.h): the farm
// only submits, watches and reports.
//
// Records: DIR/farm/slurm-array.sh (the submitted script, resubmittable by
// hand), DIR/farm/slurm-job.json (job id and which array task is which frame,
// read by `--status` and by a rerun), DIR/logs/slurm-<job>_<task>.log (each
// task's stdout and stderr).
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sunlapse/bake.h"

namespace sunlapse::farm {

// One unit of farm work: a frame (its direct and GI images) or the sky image.
struct FarmTask {
    int frame_index = -1;  // manifest frame index; kSkyTask for the sky image
    std::string command;   // self-contained shell command that renders it
    // Where the command appends the renderer's output (RenderCommand::log_path):
    // a failing task copies its tail into its Slurm log, so that one log says why.
    std::filesystem::path renderer_log;
};
inline constexpr int kSkyTask = -1;

// "frame 12" or "sky": how every message names a task.
std::string task_label(const FarmTask& task);

struct SlurmOptions {
    std::string partition;                 // empty: the cluster's default
    int max_parallel = 0;                  // array throttle %N; 0: no limit
    std::vector<std::string> sbatch_args;  // passed to sbatch verbatim, after ours
    std::string job_name = "sunlapse-bake";
    int cpus_per_task = 1;  // Slurm CPUs for each task; its renderer gets as many threads
};

// --- Pure: the job array script and the scheduler's answers -------------

// The job array script: #SBATCH directives (array range and throttle, job
// name, log path, working folder, CPUs per task, partition), then one shell
// function per array task that runs that task's command. Array task i runs
// tasks[i]; when it fails, the tail of its renderer log follows in the
// Slurm log.
std::string slurm_array_script(const std::vector<FarmTask>& tasks,
                               const std::filesystem::path& bake_dir, const SlurmOptions& options);

// The sbatch command line (program first) that submits script_path; the
// --sbatch-arg values override the script's directives (and precede the
// script path, after which sbatch would pass them to the script).
std::vector<std::string> sbatch_command(const std::filesystem::path& script_path,
                                        const SlurmOptions& options);

// The job id in `sbatch --parsable` output ("1234" or "1234;cluster").
// Throws Error quoting the output when there is none.
std::string parse_sbatch_job_id(const std::string& sbatch_output);

enum class TaskState { pending, running, completed, failed, cancelled, unknown };
const char* task_state_name(TaskState state);

// Array task index -> state, from `squeue -h -r -j JOB -o "%i %T"` (one line
// per task, e.g. "57_3 RUNNING"; a still-pending range "57_[4-9%2] PENDING"
// counts for each task in it).
std::map<int, TaskState> parse_squeue_states(const std::string& squeue_output,
                                             const std::string& job_id);
// ... from `scontrol -o show job JOB` (finished tasks stay there for MinJobAge;
// the only record of them when the cluster has no accounting database).
std::map<int, TaskState> parse_scontrol_states(const std::string& scontrol_output,
                                               const std::string& job_id);
// ... from `sacct -n -P -X -j JOB -o JobID,State` ("57_3|CANCELLED by 0").
std::map<int, TaskState> parse_sacct_states(const std::string& sacct_output,
                                            const std::string& job_id);

// --- The submission record -----------------------------------------------

struct SlurmSubmission {
    std::string job_id;
    std::vector<FarmTask> tasks;  // by array task index
};

std::filesystem::path submission_record_path(const std::filesystem::path& bake_dir);
// Throws Error naming the file when it is missing or malformed.
SlurmSubmission read_submission(const std::filesystem::path& bake_dir);
void write_submission(const std::filesystem::path& bake_dir, const SlurmSubmission& submission);
// DIR/logs/slurm-<job>_<task>.log, as the script's --output names it.
std::filesystem::path task_log_path(const std::filesystem::path& bake_dir,
                                    const std::string& job_id, int array_index);

// --- Talking to Slurm (sbatch, squeue, scontrol, sacct, scancel) ---------

// Throws an Error naming the Debian package when sbatch or squeue, which
// every submission needs, is not on PATH; called before the bake folder is
// touched.
void find_slurm_tools();

// Writes the script and the record, submits, returns the job id. Throws
// Error with sbatch's own message when it refuses, or naming the Debian
// package when sbatch is missing.
SlurmSubmission submit_slurm_array(const std::filesystem::path& bake_dir,
                                   const std::vector<FarmTask>& tasks, const SlurmOptions& options);

// Where every task of a submission stands now.
struct SlurmProgress {
    std::map<int, TaskState> states;  // by array task index, every task present
    int queued = 0, running = 0, finished = 0;
    bool live() const { return queued + running > 0; }
};
SlurmProgress query_slurm_progress(const SlurmSubmission& submission);

// Polls until no task of the job is queued or running, calling report after
// every poll whose counts changed (and once at the start).
void wait_for_slurm(const SlurmSubmission& submission,
                    const std::function<void(const SlurmProgress&)>& report,
                    double poll_seconds = 1.0);

// One line per task whose outputs are not valid after the job ended:
// "frame 3 (Slurm array task 57_2, CANCELLED; gi/0003.exr: missing): <last
// lines of its Slurm log>". output_problem says why a task's outputs are not
// valid, "" when they are (bake.h's frame_problem / sky_problem).
std::vector<std::string> failed_task_reports(
    const std::filesystem::path& bake_dir, const SlurmSubmission& submission,
    const SlurmProgress& progress,
    const std::function<std::string(const FarmTask&)>& output_problem);

// A one-line progress summary: "[#####-----] 3/6 done, 2 running, 1 queued".
std::string progress_line(const SlurmProgress& progress, int bar_width = 24);

// --- The bake on Slurm (`sunlapse bake --farm slurm`) --------------------

struct FarmBakeOptions {
    BakeOptions bake;  // spec, folder, renderer, --frames, --force; threads = per task
    SlurmOptions slurm;
    bool wait = true;  // false: print the job id and return once submitted
    double poll_seconds = 1.0;
};

struct FarmBakeSummary {
    std::filesystem::path bake_dir;
    std::string job_id;       // empty when nothing was submitted
    int tasks_submitted = 0;  // frames still to render, plus the sky when missing
    int frame_count = 0;
    int frames_valid = 0;  // after the job (or now, for --status)
    bool sky_valid = false;
    bool job_live = false;              // tasks still queued or running (--no-wait, --status)
    std::vector<std::string> failures;  // failed_task_reports, once the job ended
    bool complete() const { return frames_valid == frame_count && sky_valid; }
};

// Plans and checks DIR exactly as the local bake does (prepare_bake: a
// changed spec is refused unless --force), refuses while an earlier
// submission of DIR is still queued or running, then submits one array task
// per frame still to render (and the sky when missing), each running
// render_command's shell line. When waiting: a progress line per change (a
// redrawn bar on a terminal), then the manifest is completed from the valid
// frames, and when some task did not give valid images an Error lists them
// (each failure line is printed to stderr first).
FarmBakeSummary bake_on_slurm(const FarmBakeOptions& options);

// `--status`: where the last submission of options.bake.out_dir stands, and
// which frames are valid on disk. Reads; takes no lock, writes nothing.
FarmBakeSummary slurm_bake_status(const FarmBakeOptions& options);

}  // namespace sunlapse::farm
