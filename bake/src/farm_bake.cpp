// `sunlapse bake --farm slurm`: the bake's plan, resume and manifest
// completion (bake.h) around one Slurm job array (farm_slurm.cpp).
#include <iostream>

#include "sunlapse/error.h"
#include "sunlapse/farm.h"
#include "sunlapse/manifest.h"
#include "sunlapse/process.h"
#include "sunlapse/spec.h"

namespace sunlapse::farm {

namespace fs = std::filesystem;

namespace {

std::string output_problem(const BakeJob& job, const FarmTask& task) {
    return task.frame_index == kSkyTask ? sky_problem(job) : frame_problem(job, task.frame_index);
}

// Counts valid frames on disk (and fills the manifest's file names for them).
void count_valid(BakeJob& job, FarmBakeSummary& summary) {
    summary.frame_count = static_cast<int>(job.manifest.frames.size());
    summary.frames_valid = summary.frame_count - static_cast<int>(frames_to_render(job, {}).size());
    summary.sky_valid = !job.manifest.sky.empty();
}

std::string done_line(const FarmBakeSummary& summary) {
    return "bake: " + summary.bake_dir.string() + ": " + std::to_string(summary.frames_valid) +
           " of " + std::to_string(summary.frame_count) + " frames done" +
           (summary.sky_valid ? " and the sky" : ", sky missing") +
           (summary.complete() ? "; complete" : "");
}

// Watching prints progress like the local runner's: redrawn on a terminal,
// one line per change in a log.
void watch(const SlurmSubmission& submission, const FarmBakeOptions& options) {
    const bool terminal = options.bake.terminal.value_or(false);
    std::size_t drawn = 0;
    wait_for_slurm(
        submission,
        [&](const SlurmProgress& progress) {
            const std::string line =
                "bake: Slurm job " + submission.job_id + " " + progress_line(progress);
            if (terminal) {
                std::cerr << "\r" << line
                          << std::string(drawn > line.size() ? drawn - line.size() : 0, ' ')
                          << std::flush;
                drawn = line.size();
            } else {
                std::cerr << line << "\n";
            }
        },
        options.poll_seconds);
    if (terminal) std::cerr << "\n";
}

}  // namespace

FarmBakeSummary bake_on_slurm(const FarmBakeOptions& options) {
    find_slurm_tools();  // a machine without Slurm is told so before DIR is planned
    // The renderer's version is recorded when this machine has the renderer
    // too; the nodes need it, the submitting machine need not.
    bool renderer_here = true;
    try {
        const Renderer renderer =
            options.bake.renderer ? *options.bake.renderer
                                  : parse_renderer(read_bake_spec(options.bake.spec_path).renderer);
        find_program(renderer == Renderer::blender ? "blender" : "povray");
    } catch (const Error&) {
        renderer_here = false;
    }
    // A live job of an earlier submission is refused before prepare_bake():
    // with --force it would discard the folder's images, and that job's
    // tasks would then deliver frames of the old spec into the new bake.
    const fs::path dir = fs::absolute(options.bake.out_dir).lexically_normal();
    if (fs::exists(submission_record_path(dir))) {
        const SlurmSubmission earlier = read_submission(dir);
        const SlurmProgress progress = query_slurm_progress(earlier);
        if (progress.live())
            throw Error(dir.string() + ": Slurm job " + earlier.job_id +
                        " of an earlier bake still has " +
                        std::to_string(progress.queued + progress.running) +
                        " tasks queued or running; watch it with --status, or scancel " +
                        earlier.job_id + " before resubmitting");
    }
    BakeJob job = prepare_bake(options.bake, renderer_here);
    // Each node finds its own renderer on its PATH.
    job.blender_program = "blender";
    job.python_program = "python3";

    FarmBakeSummary summary;
    summary.bake_dir = job.bake_dir;

    const int frame_count = static_cast<int>(job.manifest.frames.size());
    const std::vector<int> selected = options.bake.frames.empty()
                                          ? std::vector<int>()
                                          : parse_frame_range(options.bake.frames, frame_count);
    const std::vector<int> todo = frames_to_render(job, selected);
    const bool sky = job.manifest.sky.empty();

    // One frame per task: tasks are independent, and a killed or failed one
    // costs only its own frame.
    const int threads = std::max(1, options.slurm.cpus_per_task);
    std::vector<FarmTask> tasks;
    const auto add_task = [&](const RenderBatch& batch, int frame_index) {
        const RenderCommand command = render_command(job, batch, threads);
        tasks.push_back({frame_index, command.shell_line(), command.log_path});
    };
    if (sky) add_task(RenderBatch{{}, true}, kSkyTask);
    for (int frame : todo) add_task(RenderBatch{{frame}, false}, frame);

    if (tasks.empty()) {
        count_valid(job, summary);
        write_manifest(job.bake_dir / "manifest.json", job.manifest);
        if (summary.complete()) remove_leftover_temporaries(job.bake_dir);
        std::cerr << "bake: nothing to submit to Slurm\n" << done_line(summary) << "\n";
        return summary;
    }

    const SlurmSubmission submission = submit_slurm_array(job.bake_dir, tasks, options.slurm);
    summary.job_id = submission.job_id;
    summary.tasks_submitted = static_cast<int>(tasks.size());
    std::cerr << "bake: submitted Slurm job " << submission.job_id << ": " << todo.size()
              << (todo.size() == 1 ? " frame" : " frames") << (sky ? " and the sky" : "") << " ("
              << frame_count - static_cast<int>(todo.size()) << " of " << frame_count
              << " already done), " << threads << " CPU" << (threads == 1 ? "" : "s")
              << " per task; logs in " << (job.bake_dir / "logs").string() << "\n";
    if (!options.wait) {
        summary.job_live = true;
        count_valid(job, summary);
        std::cout << submission.job_id << "\n";
        return summary;
    }

    watch(submission, options);
    const SlurmProgress ended = query_slurm_progress(submission);
    count_valid(job, summary);
    write_manifest(job.bake_dir / "manifest.json", job.manifest);
    if (summary.complete() && !ended.live()) remove_leftover_temporaries(job.bake_dir);
    summary.failures =
        failed_task_reports(job.bake_dir, submission, ended,
                            [&](const FarmTask& task) { return output_problem(job, task); });
    for (const std::string& failure : summary.failures)
        std::cerr << "bake: failed: " << failure << "\n";
    std::cerr << done_line(summary) << "\n";
    if (!summary.failures.empty())
        throw Error(std::to_string(summary.failures.size()) + " of " +
                    std::to_string(tasks.size()) + " Slurm tasks of job " + submission.job_id +
                    " gave no valid images (first: " + summary.failures.front() +
                    "); rerun the same command to resubmit only those");
    return summary;
}

FarmBakeSummary slurm_bake_status(const FarmBakeOptions& options) {
    const fs::path dir = fs::absolute(options.bake.out_dir).lexically_normal();
    const SlurmSubmission submission = read_submission(dir);
    // A bake being watched holds the folder's lock; --status reads beside it.
    BakeJob job;
    job.bake_dir = dir;
    job.manifest = read_manifest(dir / "manifest.json");
    try {
        job.renderer = parse_renderer(job.manifest.renderer);  // which images a frame has
    } catch (const Error& e) {
        throw Error((dir / "manifest.json").string() + ": " + e.what());
    }
    FarmBakeSummary summary;
    summary.bake_dir = dir;
    summary.job_id = submission.job_id;
    summary.tasks_submitted = static_cast<int>(submission.tasks.size());
    const SlurmProgress progress = query_slurm_progress(submission);
    summary.job_live = progress.live();
    count_valid(job, summary);
    std::cout << "bake: Slurm job " << submission.job_id << " " << progress_line(progress) << "\n";
    if (!summary.job_live)
        summary.failures =
            failed_task_reports(dir, submission, progress,
                                [&](const FarmTask& task) { return output_problem(job, task); });
    for (const std::string& failure : summary.failures)
        std::cout << "bake: failed: " << failure << "\n";
    std::cout << done_line(summary) << "\n";
    return summary;
}

}  // namespace sunlapse::farm
