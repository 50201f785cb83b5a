// Slurm as the bake's farm: one job array per submission (see farm.h).
#include <nlohmann/json.hpp>

#include <cassert>
#include <chrono>
#include <sstream>
#include <thread>

#include "sunlapse/error.h"
#include "sunlapse/farm.h"
#include "sunlapse/files.h"
#include "sunlapse/process.h"

namespace sunlapse::farm {

namespace fs = std::filesystem;

namespace {

constexpr int kRecordFormatVersion = 1;
// Lines of a failed task's Slurm log quoted in its failure line: enough for
// a renderer's last error and the signal that ended it.
constexpr int kLogTailLines = 4;
// How long squeue may fail in a row while waiting before the bake gives up
// watching (slurmctld's own SlurmctldTimeout defaults to 120 s).
constexpr int kSqueueSilenceSeconds = 120;

// #SBATCH lines are read by sbatch's own tokenizer, which honours double
// quotes; a path with a double quote in it cannot be written there.
std::string directive_quoted(const std::string& value, const char* what) {
    if (value.find('"') != std::string::npos || value.find('\n') != std::string::npos)
        throw Error("farm: the " + std::string(what) + " '" + value +
                    "' holds a double quote or a newline, which an #SBATCH line cannot carry");
    return "\"" + value + "\"";
}

TaskState state_from_slurm(std::string name) {
    // sacct writes "CANCELLED by 0"; squeue and scontrol just "CANCELLED".
    name = name.substr(0, name.find(' '));
    if (name == "PENDING" || name == "CONFIGURING" || name == "REQUEUED" ||
        name == "REQUEUE_HOLD" || name == "REQUEUE_FED" || name == "RESIZING" ||
        name == "SUSPENDED" || name == "STOPPED")
        return TaskState::pending;
    if (name == "RUNNING" || name == "COMPLETING" || name == "SIGNALING" || name == "STAGE_OUT")
        return TaskState::running;
    if (name == "COMPLETED") return TaskState::completed;
    if (name == "CANCELLED") return TaskState::cancelled;
    if (name == "FAILED" || name == "TIMEOUT" || name == "NODE_FAIL" || name == "OUT_OF_MEMORY" ||
        name == "PREEMPTED" || name == "BOOT_FAIL" || name == "DEADLINE" || name == "SPECIAL_EXIT")
        return TaskState::failed;
    return TaskState::unknown;
}

// Array task ids as Slurm prints them: "3", "4-9", "1,3,5-7", each maybe with
// a ":step" and the whole maybe with a "%throttle".
std::vector<int> expand_array_ids(std::string ids) {
    ids = ids.substr(0, ids.find('%'));
    std::vector<int> out;
    std::stringstream parts(ids);
    std::string part;
    while (std::getline(parts, part, ',')) {
        if (part.empty()) continue;
        int step = 1;
        if (auto colon = part.find(':'); colon != std::string::npos) {
            step = std::max(1, std::stoi(part.substr(colon + 1)));
            part = part.substr(0, colon);
        }
        const auto dash = part.find('-');
        const int first = std::stoi(part.substr(0, dash));
        const int last = dash == std::string::npos ? first : std::stoi(part.substr(dash + 1));
        for (int id = first; id <= last; id += step) out.push_back(id);
    }
    return out;
}

// "57_3" or "57_[4-9%2]" -> the task ids, when the job part is job_id.
std::vector<int> ids_of_job_task(const std::string& token, const std::string& job_id) {
    const std::string prefix = job_id + "_";
    if (token.rfind(prefix, 0) != 0) return {};
    std::string ids = token.substr(prefix.size());
    if (!ids.empty() && ids.front() == '[') ids = ids.substr(1, ids.find(']') - 1);
    try {
        return expand_array_ids(ids);
    } catch (const std::exception&) {
        return {};  // "57_batch" and the like: steps, not array tasks
    }
}

std::string field_value(const std::string& line, const std::string& key) {
    const std::string needle = key + "=";
    std::size_t at = 0;
    while ((at = line.find(needle, at)) != std::string::npos) {
        if (at == 0 || line[at - 1] == ' ') {
            const auto start = at + needle.size();
            return line.substr(start, line.find(' ', start) - start);
        }
        at += needle.size();
    }
    return {};
}

std::string slurm_log_tail(const fs::path& log) {
    if (!fs::exists(log)) return "no Slurm log at " + log.string();
    const std::string joined = join_lines(log_tail(log, kLogTailLines));
    return joined.empty() ? "its Slurm log " + log.string() + " is empty" : joined;
}

// Slurm's client tools through the process door; a missing one is named
// with its Debian package (the door knows only the renderers').
fs::path find_slurm_tool(const std::string& name) {
    try {
        return find_program(name);
    } catch (const Error&) {
        throw Error(name +
                    ": not found on PATH; install Slurm's client tools (Debian package "
                    "slurm-client)");
    }
}

CapturedRun run_slurm_tool(std::vector<std::string> command) {
    command.front() = find_slurm_tool(command.front()).string();
    return run_and_capture(command);
}

// sacct and scontrol only refine what squeue says; a cluster without them
// (or without accounting) still bakes.
std::optional<CapturedRun> run_optional_slurm_tool(const std::vector<std::string>& command) {
    try {
        return run_slurm_tool(command);
    } catch (const Error&) {
        return std::nullopt;
    }
}

}  // namespace

std::string task_label(const FarmTask& task) {
    return task.frame_index == kSkyTask ? "sky" : "frame " + std::to_string(task.frame_index);
}

std::string slurm_array_script(const std::vector<FarmTask>& tasks, const fs::path& bake_dir,
                               const SlurmOptions& options) {
    assert(!tasks.empty() && "slurm_array_script: no tasks");
    const fs::path dir = fs::absolute(bake_dir).lexically_normal();
    std::string array = "0-" + std::to_string(tasks.size() - 1);
    if (options.max_parallel > 0) array += "%" + std::to_string(options.max_parallel);
    const std::string quoted_dir = directive_quoted(dir.string(), "bake folder");

    std::ostringstream s;
    s << "#!/bin/bash\n"
      << "# sunlapse bake on Slurm: one array task per frame still to render (and the sky).\n"
      << "# Written by `sunlapse bake --farm slurm`; resubmit by hand with `sbatch <this file>`.\n"
      << "#SBATCH --job-name=" << directive_quoted(options.job_name, "job name") << "\n"
      << "#SBATCH --array=" << array << "\n"
      << "#SBATCH --output="
      << directive_quoted((dir / "logs" / "slurm-%A_%a.log").string(), "bake folder") << "\n"
      << "#SBATCH --chdir=" << quoted_dir << "\n"
      << "#SBATCH --cpus-per-task=" << std::max(1, options.cpus_per_task) << "\n";
    if (!options.partition.empty())
        s << "#SBATCH --partition=" << directive_quoted(options.partition, "partition") << "\n";
    s << "\n";
    for (std::size_t i = 0; i < tasks.size(); ++i)
        s << "task_" << i << "() {  # " << task_label(tasks[i]) << "\n"
          << tasks[i].command << "\n}\n";
    s << "\nlabels=(";
    for (const auto& task : tasks) s << " " << shell_quote(task_label(task));
    s << " )\nrenderer_logs=(";
    for (const auto& task : tasks) s << " " << shell_quote(task.renderer_log.string());
    s << " )\n"
      << "id=${SLURM_ARRAY_TASK_ID:?this script is a Slurm job array: submit it with sbatch}\n"
      << "if ! declare -F \"task_$id\" >/dev/null; then\n"
      << "  echo \"sunlapse: this job array has no task $id\" >&2\n"
      << "  exit 2\n"
      << "fi\n"
      << "echo \"sunlapse: array task $id renders ${labels[$id]} on $(hostname)\"\n"
      // A subshell, so that a command's own `exit` ends only the command.
      << "(\"task_$id\")\n"
      << "status=$?\n"
      << "log=${renderer_logs[$id]}\n"
      << "if [[ $status -ne 0 && -n $log && -f $log ]]; then\n"
      << "  echo \"sunlapse: ${labels[$id]} failed (exit status $status); the end of $log:\"\n"
      << "  tail -n 3 \"$log\"\n"
      << "fi\n"
      << "exit $status\n";
    return s.str();
}

std::vector<std::string> sbatch_command(const fs::path& script_path, const SlurmOptions& options) {
    // Options after the script path would become the script's arguments.
    std::vector<std::string> command{"sbatch", "--parsable"};
    command.insert(command.end(), options.sbatch_args.begin(), options.sbatch_args.end());
    command.push_back(script_path.string());
    return command;
}

std::string parse_sbatch_job_id(const std::string& sbatch_output) {
    std::istringstream lines(sbatch_output);
    for (std::string line; std::getline(lines, line);) {
        const std::string id = line.substr(0, line.find(';'));
        if (!id.empty() && id.find_first_not_of("0123456789") == std::string::npos) return id;
    }
    throw Error("farm: sbatch printed no job id: '" + sbatch_output + "'");
}

const char* task_state_name(TaskState state) {
    switch (state) {
        case TaskState::pending:
            return "PENDING";
        case TaskState::running:
            return "RUNNING";
        case TaskState::completed:
            return "COMPLETED";
        case TaskState::failed:
            return "FAILED";
        case TaskState::cancelled:
            return "CANCELLED";
        case TaskState::unknown:
            break;
    }
    return "UNKNOWN";
}

std::map<int, TaskState> parse_squeue_states(const std::string& squeue_output,
                                             const std::string& job_id) {
    std::map<int, TaskState> states;
    std::istringstream lines(squeue_output);
    for (std::string token, state; lines >> token >> state;)
        for (int id : ids_of_job_task(token, job_id)) states[id] = state_from_slurm(state);
    return states;
}

std::map<int, TaskState> parse_scontrol_states(const std::string& scontrol_output,
                                               const std::string& job_id) {
    std::map<int, TaskState> states;
    std::istringstream lines(scontrol_output);
    for (std::string line; std::getline(lines, line);) {
        if (field_value(line, "ArrayJobId") != job_id) continue;
        const std::string ids = field_value(line, "ArrayTaskId");
        const TaskState state = state_from_slurm(field_value(line, "JobState"));
        try {
            for (int id : expand_array_ids(ids)) states[id] = state;
        } catch (const std::exception&) {
        }
    }
    return states;
}

std::map<int, TaskState> parse_sacct_states(const std::string& sacct_output,
                                            const std::string& job_id) {
    std::map<int, TaskState> states;
    std::istringstream lines(sacct_output);
    for (std::string line; std::getline(lines, line);) {
        const auto bar = line.find('|');
        if (bar == std::string::npos) continue;
        std::string state = line.substr(bar + 1);
        state = state.substr(0, state.find('|'));
        for (int id : ids_of_job_task(line.substr(0, bar), job_id))
            states[id] = state_from_slurm(state);
    }
    return states;
}

fs::path submission_record_path(const fs::path& bake_dir) {
    return bake_dir / "farm" / "slurm-job.json";
}

fs::path task_log_path(const fs::path& bake_dir, const std::string& job_id, int array_index) {
    return bake_dir / "logs" / ("slurm-" + job_id + "_" + std::to_string(array_index) + ".log");
}

void write_submission(const fs::path& bake_dir, const SlurmSubmission& submission) {
    nlohmann::json tasks = nlohmann::json::array();
    for (std::size_t i = 0; i < submission.tasks.size(); ++i) {
        const auto& task = submission.tasks[i];
        tasks.push_back({{"array_index", i},
                         {"frame", task.frame_index == kSkyTask ? nlohmann::json("sky")
                                                                : nlohmann::json(task.frame_index)},
                         {"command", task.command},
                         {"renderer_log", task.renderer_log.string()}});
    }
    const nlohmann::json record{{"format_version", kRecordFormatVersion},
                                {"scheduler", "slurm"},
                                {"job_id", submission.job_id},
                                {"tasks", tasks}};
    fs::create_directories(submission_record_path(bake_dir).parent_path());
    write_text_file(submission_record_path(bake_dir), record.dump(2) + "\n");
}

SlurmSubmission read_submission(const fs::path& bake_dir) {
    const fs::path path = submission_record_path(bake_dir);
    if (!fs::exists(path))
        throw Error(path.string() +
                    ": no Slurm submission recorded here (bake with --farm slurm first)");
    try {
        const auto record = nlohmann::json::parse(read_text_file(path));
        if (record.at("format_version").get<int>() != kRecordFormatVersion)
            throw Error(path.string() + ": format_version " + record.at("format_version").dump() +
                        " is not " + std::to_string(kRecordFormatVersion));
        SlurmSubmission submission;
        submission.job_id = record.at("job_id").get<std::string>();
        for (const auto& task : record.at("tasks")) {
            const auto& frame = task.at("frame");
            submission.tasks.push_back(
                {frame.is_string() && frame.get<std::string>() == "sky" ? kSkyTask
                                                                        : frame.get<int>(),
                 task.at("command").get<std::string>(), task.value("renderer_log", std::string())});
        }
        return submission;
    } catch (const nlohmann::json::exception& e) {
        throw Error(path.string() + ": not a Slurm submission record: " + e.what());
    }
}

SlurmSubmission submit_slurm_array(const fs::path& bake_dir, const std::vector<FarmTask>& tasks,
                                   const SlurmOptions& options) {
    assert(!tasks.empty() && "submit_slurm_array: no tasks");
    // Slurm opens each task's log itself; a missing folder fails the task
    // before it runs, with nowhere to say why.
    fs::create_directories(bake_dir / "logs");
    const fs::path script = bake_dir / "farm" / "slurm-array.sh";
    fs::create_directories(script.parent_path());
    write_text_file(script, slurm_array_script(tasks, bake_dir, options));

    const CapturedRun result = run_slurm_tool(sbatch_command(script, options));
    if (result.exit_code != 0)
        throw Error("farm: sbatch refused " + script.string() + ": " +
                    output_in_one_line(result.output));
    SlurmSubmission submission{parse_sbatch_job_id(result.output), tasks};
    write_submission(bake_dir, submission);
    return submission;
}

void find_slurm_tools() {
    for (const char* tool : {"sbatch", "squeue"}) find_slurm_tool(tool);
}

SlurmProgress query_slurm_progress(const SlurmSubmission& submission) {
    const std::string& job = submission.job_id;
    const CapturedRun squeue = run_slurm_tool({"squeue", "-h", "-r", "-j", job, "-o", "%i %T"});
    // A job that left the controller's memory is "Invalid job id": nothing queued.
    if (squeue.exit_code != 0 && squeue.output.find("Invalid job id") == std::string::npos)
        throw Error("farm: squeue failed for job " + job + ": " +
                    output_in_one_line(squeue.output));
    SlurmProgress progress;
    progress.states = parse_squeue_states(squeue.exit_code == 0 ? squeue.output : "", job);

    const int total = static_cast<int>(submission.tasks.size());
    if (static_cast<int>(progress.states.size()) < total) {
        // Ended tasks: accounting first (it keeps them for good), else the
        // controller's recent memory; without either they stay unknown, and
        // the outputs on disk decide.
        std::map<int, TaskState> ended;
        const auto sacct =
            run_optional_slurm_tool({"sacct", "-n", "-P", "-X", "-j", job, "-o", "JobID,State"});
        if (sacct && sacct->exit_code == 0) ended = parse_sacct_states(sacct->output, job);
        if (ended.empty()) {
            const auto scontrol = run_optional_slurm_tool({"scontrol", "-o", "show", "job", job});
            if (scontrol && scontrol->exit_code == 0)
                ended = parse_scontrol_states(scontrol->output, job);
        }
        for (int i = 0; i < total; ++i)
            if (!progress.states.count(i)) {
                const auto it = ended.find(i);
                TaskState state = it == ended.end() ? TaskState::unknown : it->second;
                // Not in squeue means not queued any more, whatever a stale record says.
                if (state == TaskState::pending || state == TaskState::running)
                    state = TaskState::unknown;
                progress.states[i] = state;
            }
    }
    for (const auto& [index, state] : progress.states) {
        if (index >= total) continue;
        if (state == TaskState::pending)
            ++progress.queued;
        else if (state == TaskState::running)
            ++progress.running;
        else
            ++progress.finished;
    }
    return progress;
}

void wait_for_slurm(const SlurmSubmission& submission,
                    const std::function<void(const SlurmProgress&)>& report, double poll_seconds) {
    SlurmProgress last;
    bool first = true;
    auto failing_since = std::chrono::steady_clock::time_point::max();
    for (;;) {
        SlurmProgress now;
        try {
            now = query_slurm_progress(submission);
            failing_since = std::chrono::steady_clock::time_point::max();
        } catch (const Error&) {
            // A controller restarting or failing over answers nothing for a
            // while; the job runs on meanwhile, so only a long silence ends the wait.
            const auto now_time = std::chrono::steady_clock::now();
            failing_since = std::min(failing_since, now_time);
            if (now_time - failing_since > std::chrono::seconds(kSqueueSilenceSeconds)) throw;
            std::this_thread::sleep_for(std::chrono::duration<double>(poll_seconds));
            continue;
        }
        if (first || now.queued != last.queued || now.running != last.running ||
            now.finished != last.finished)
            report(now);
        first = false;
        if (!now.live()) return;
        last = std::move(now);
        std::this_thread::sleep_for(std::chrono::duration<double>(poll_seconds));
    }
}

std::vector<std::string> failed_task_reports(
    const fs::path& bake_dir, const SlurmSubmission& submission, const SlurmProgress& progress,
    const std::function<std::string(const FarmTask&)>& output_problem) {
    std::vector<std::string> reports;
    for (std::size_t i = 0; i < submission.tasks.size(); ++i) {
        const FarmTask& task = submission.tasks[i];
        const std::string problem = output_problem(task);
        if (problem.empty()) continue;
        const auto it = progress.states.find(static_cast<int>(i));
        const TaskState state = it == progress.states.end() ? TaskState::unknown : it->second;
        const fs::path log = task_log_path(bake_dir, submission.job_id, static_cast<int>(i));
        reports.push_back(task_label(task) + " (Slurm array task " + submission.job_id + "_" +
                          std::to_string(i) + ", " + task_state_name(state) + "; " + problem +
                          "): " + slurm_log_tail(log));
    }
    return reports;
}

std::string progress_line(const SlurmProgress& progress, int bar_width) {
    const int total = progress.queued + progress.running + progress.finished;
    const int filled = total > 0 ? progress.finished * bar_width / total : 0;
    std::string line = "[" + std::string(filled, '#') + std::string(bar_width - filled, '-') + "] ";
    line += std::to_string(progress.finished) + "/" + std::to_string(total) + " ended, " +
            std::to_string(progress.running) + " running, " + std::to_string(progress.queued) +
            " queued";
    return line;
}

}  // namespace sunlapse::farm
