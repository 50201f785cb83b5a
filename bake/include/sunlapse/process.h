// The one door to launching renderer processes (Blender, POV-Ray and the
// tools they need): finding a program on PATH, running it with its output
// in a log file, watching it, and killing it when the bake is interrupted.
//
// A child runs in its own process group (so killing it also kills what it
// started) and gets SIGKILL when sunlapse dies (Linux's parent-death
// signal), so a bake killed with SIGKILL leaves no renderer behind.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace sunlapse {

// The Debian package that provides `program` ("blender" -> "blender",
// "povray" -> "povray", "python3" -> "python3"), or empty when unknown.
std::string debian_package_for(const std::string& program);

// The absolute path of `program` on PATH (or `program` itself when it
// contains a slash and is executable). Throws Error naming the program and,
// when known, the Debian package to install.
std::filesystem::path find_program(const std::string& program);

// A child process whose stdout and stderr go to a log file.
class ChildProcess {
  public:
    // Starts argv (argv[0] a path or a name on PATH) in working_dir (empty:
    // the current folder), appending its output to log_path (created, with
    // its folder). Throws Error when it cannot start.
    ChildProcess(const std::vector<std::string>& argv, const std::filesystem::path& log_path,
                 const std::filesystem::path& working_dir = {});
    ~ChildProcess();  // kills it if still running
    ChildProcess(const ChildProcess&) = delete;
    ChildProcess& operator=(const ChildProcess&) = delete;

    // True once it has exited (reaps it; never blocks).
    bool poll();
    // Blocks until it exits.
    void wait();
    // SIGTERM to its process group, then SIGKILL after grace_seconds; reaps it.
    void kill(double grace_seconds = 2.0);

    bool running() const { return !exited_; }
    // Valid once exited: true for a normal exit with status 0.
    bool succeeded() const { return exited_ && !signalled_ && exit_status_ == 0; }
    // "exited with status 1", "killed by signal 11 (Segmentation fault)".
    std::string describe_exit() const;
    pid_t pid() const { return pid_; }
    const std::filesystem::path& log_path() const { return log_path_; }

  private:
    void record_status(int status);
    void record_lost_child();

    pid_t pid_ = -1;
    bool exited_ = false;
    bool signalled_ = false;
    int exit_status_ = 0;  // -1: ended, status not known
    int signal_ = 0;
    std::filesystem::path log_path_;
};

struct CapturedRun {
    int exit_code = -1;  // 128 + signal when killed; -1 when its status is not known
    std::string output;  // stdout and stderr together
};

// Runs argv (no shell) to completion and returns what it printed: for short
// queries such as `blender --version`. Throws Error when it cannot start.
CapturedRun run_and_capture(const std::vector<std::string>& argv);

// The last `count` non-empty lines of a log file (empty when unreadable),
// each stripped of trailing whitespace and carriage returns.
std::vector<std::string> log_tail(const std::filesystem::path& log_path, std::size_t count);

// A program's output as its non-empty lines, each stripped of trailing
// whitespace.
std::vector<std::string> output_lines(const std::string& output);
// Lines in one, " | " between them, for a one-line message.
std::string join_lines(const std::vector<std::string>& lines);
// join_lines() of output_lines(output).
std::string output_in_one_line(const std::string& output);

// A command line as sh reads it: each argument single-quoted where needed.
std::string shell_quote(const std::string& argument);
std::string shell_command(const std::vector<std::string>& argv);

// SIGINT, SIGTERM and SIGHUP set a flag (instead of killing sunlapse) so a
// runner can stop its children and leave the bake folder consistent.
void install_interrupt_handlers();
bool interrupt_requested();
// Tests use this to start from a clean state.
void clear_interrupt_request();

}  // namespace sunlapse
