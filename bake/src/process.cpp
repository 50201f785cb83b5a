#include "sunlapse/process.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "sunlapse/error.h"

namespace sunlapse {

namespace fs = std::filesystem;

std::string debian_package_for(const std::string& program) {
    static const std::map<std::string, std::string> packages = {
        {"blender", "blender"}, {"povray", "povray"}, {"python3", "python3"}};
    const std::string name = fs::path(program).filename().string();
    const auto it = packages.find(name);
    return it == packages.end() ? std::string() : it->second;
}

namespace {

bool is_executable_file(const fs::path& path) {
    std::error_code ec;
    return fs::is_regular_file(path, ec) && ::access(path.c_str(), X_OK) == 0;
}

std::string not_found_message(const std::string& program, const std::string& where) {
    std::string message = program + ": not found " + where;
    const std::string package = debian_package_for(program);
    if (!package.empty())
        message +=
            "; install the Debian package '" + package + "' (apt-get install " + package + ")";
    return message;
}

}  // namespace

fs::path find_program(const std::string& program) {
    if (program.find('/') != std::string::npos) {
        if (is_executable_file(program)) return fs::absolute(program);
        throw Error(not_found_message(program, "(no executable file there)"));
    }
    const char* path_env = std::getenv("PATH");
    std::stringstream dirs(path_env ? path_env : "");
    for (std::string dir; std::getline(dirs, dir, ':');) {
        if (dir.empty()) dir = ".";
        const fs::path candidate = fs::path(dir) / program;
        if (is_executable_file(candidate)) return fs::absolute(candidate);
    }
    throw Error(not_found_message(program, "on PATH"));
}

namespace {

// Everything the child needs, prepared before fork: after fork in a process
// that may have threads only async-signal-safe calls are allowed.
struct ExecPlan {
    std::vector<std::string> strings;
    std::vector<char*> argv;
    explicit ExecPlan(const std::vector<std::string>& args) : strings(args) {
        for (std::string& s : strings) argv.push_back(s.data());
        argv.push_back(nullptr);
    }
};

[[noreturn]] void exec_child(const ExecPlan& plan, int out_fd, const char* working_dir,
                             pid_t parent) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    // The parent may have died between fork and prctl: then nobody waits for us.
    if (::getppid() != parent) ::_exit(127);
    // Children start with default signal handling and nothing blocked.
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) ::sigaction(sig, &dfl, nullptr);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    if (out_fd >= 0) {
        ::dup2(out_fd, STDOUT_FILENO);
        ::dup2(out_fd, STDERR_FILENO);
        if (out_fd > STDERR_FILENO) ::close(out_fd);
    }
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) {
        ::dup2(null_fd, STDIN_FILENO);
        if (null_fd > STDERR_FILENO) ::close(null_fd);
    }
    if (working_dir && ::chdir(working_dir) != 0) {
        static const char msg[] = "sunlapse: cannot enter the working folder\n";
        [[maybe_unused]] auto n = ::write(STDERR_FILENO, msg, sizeof msg - 1);
        ::_exit(127);
    }
    ::execvp(plan.argv[0], plan.argv.data());
    static const char msg[] = "sunlapse: cannot execute the program\n";
    [[maybe_unused]] auto n = ::write(STDERR_FILENO, msg, sizeof msg - 1);
    ::_exit(127);
}

// SIGCHLD ignored (a disposition a parent can hand down through exec) has
// the kernel reap children unseen: waitpid() would never report them, and
// the runner would wait for its renderers forever.
void see_children_exit() {
    struct sigaction action {};
    if (::sigaction(SIGCHLD, nullptr, &action) == 0 && action.sa_handler == SIG_IGN)
        ::signal(SIGCHLD, SIG_DFL);
}

}  // namespace

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const fs::path& log_path,
                           const fs::path& working_dir)
    : log_path_(log_path) {
    if (argv.empty()) throw Error("ChildProcess: empty command");
    std::error_code ec;
    if (log_path.has_parent_path()) fs::create_directories(log_path.parent_path(), ec);
    const int log_fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (log_fd < 0)
        throw Error(log_path.string() +
                    ": cannot open the log for writing: " + std::strerror(errno));
    const ExecPlan plan(argv);
    const std::string dir = working_dir.string();
    const pid_t parent = ::getpid();
    see_children_exit();
    pid_ = ::fork();
    if (pid_ == 0) exec_child(plan, log_fd, dir.empty() ? nullptr : dir.c_str(), parent);
    const int fork_errno = errno;
    ::close(log_fd);
    if (pid_ < 0) throw Error(argv[0] + ": cannot start: " + std::strerror(fork_errno));
    // Also from the parent, so a kill() right after start reaches the group.
    ::setpgid(pid_, pid_);
}

ChildProcess::~ChildProcess() {
    if (!exited_ && pid_ > 0) kill(0.5);
}

void ChildProcess::record_status(int status) {
    exited_ = true;
    if (WIFSIGNALED(status)) {
        signalled_ = true;
        signal_ = WTERMSIG(status);
    } else {
        exit_status_ = WEXITSTATUS(status);
    }
}

bool ChildProcess::poll() {
    if (exited_) return true;
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_)
        record_status(status);
    else if (r < 0 && errno != EINTR)
        record_lost_child();
    return exited_;
}

void ChildProcess::wait() {
    while (!exited_) {
        int status = 0;
        const pid_t r = ::waitpid(pid_, &status, 0);
        if (r == pid_)
            record_status(status);
        else if (r < 0 && errno != EINTR)
            record_lost_child();
    }
}

void ChildProcess::record_lost_child() {
    // Gone, but not reported to us (reaped elsewhere): its status is not
    // known, so it did not succeed.
    exited_ = true;
    exit_status_ = -1;
}

void ChildProcess::kill(double grace_seconds) {
    if (poll()) return;
    ::kill(-pid_, SIGTERM);
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_seconds);
    while (!poll() && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!exited_) {
        ::kill(-pid_, SIGKILL);
        wait();
    }
}

std::string ChildProcess::describe_exit() const {
    if (!exited_) return "still running";
    if (signalled_) {
        const char* name = ::strsignal(signal_);
        return "killed by signal " + std::to_string(signal_) +
               (name ? std::string(" (") + name + ")" : "");
    }
    if (exit_status_ < 0) return "ended with a status that could not be read";
    return "exited with status " + std::to_string(exit_status_);
}

CapturedRun run_and_capture(const std::vector<std::string>& argv) {
    if (argv.empty()) throw Error("run_and_capture: empty command");
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) throw Error(argv[0] + ": cannot create a pipe");
    const ExecPlan plan(argv);
    const pid_t parent = ::getpid();
    see_children_exit();
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::close(fds[0]);
        exec_child(plan, fds[1], nullptr, parent);
    }
    ::close(fds[1]);
    if (pid < 0) {
        ::close(fds[0]);
        throw Error(argv[0] + ": cannot start");
    }
    CapturedRun result;
    std::array<char, 4096> buffer{};
    for (ssize_t n; (n = ::read(fds[0], buffer.data(), buffer.size())) != 0;) {
        if (n < 0) {
            if (errno == EINTR) continue;
            break;
        }
        result.output.append(buffer.data(), std::size_t(n));
    }
    ::close(fds[0]);
    int status = 0;
    pid_t waited;
    while ((waited = ::waitpid(pid, &status, 0)) < 0 && errno == EINTR) {
    }
    // A child reaped elsewhere has no known status, so it did not succeed
    // (exit_code stays -1), as ChildProcess::record_lost_child() decides.
    if (waited == pid)
        result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return result;
}

std::vector<std::string> log_tail(const fs::path& log_path, std::size_t count) {
    std::ifstream in(log_path, std::ios::binary);
    if (!in || count == 0) return {};
    // Renderer logs can be long; only the end matters.
    constexpr std::streamoff kTailBytes = 64 * 1024;
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    in.seekg(size > kTailBytes ? size - kTailBytes : 0);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) {
        while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back())))
            line.pop_back();
        // Progress output uses \r to redraw one line; keep its last state.
        const std::size_t cr = line.rfind('\r');
        if (cr != std::string::npos) line.erase(0, cr + 1);
        if (!line.empty()) lines.push_back(line);
    }
    if (lines.size() > count) lines.erase(lines.begin(), lines.end() - std::ptrdiff_t(count));
    return lines;
}

std::string join_lines(const std::vector<std::string>& lines) {
    std::string joined;
    for (const std::string& line : lines) joined += (joined.empty() ? "" : " | ") + line;
    return joined;
}

std::vector<std::string> output_lines(const std::string& output) {
    std::istringstream in(output);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) {
        while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back())))
            line.pop_back();
        if (!line.empty()) lines.push_back(line);
    }
    return lines;
}

std::string output_in_one_line(const std::string& output) {
    return join_lines(output_lines(output));
}

std::string shell_quote(const std::string& argument) {
    if (!argument.empty() &&
        argument.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                   "_-+=/.,:@%") == std::string::npos)
        return argument;
    std::string quoted = "'";
    for (char c : argument) {
        if (c == '\'')
            quoted += "'\\''";
        else
            quoted += c;
    }
    return quoted + "'";
}

std::string shell_command(const std::vector<std::string>& argv) {
    std::string command;
    for (const std::string& arg : argv) {
        if (!command.empty()) command += ' ';
        command += shell_quote(arg);
    }
    return command;
}

namespace {
volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void on_interrupt(int) {
    g_interrupted = 1;
}
}  // namespace

void install_interrupt_handlers() {
    struct sigaction action {};
    action.sa_handler = on_interrupt;
    sigemptyset(&action.sa_mask);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(sig, &action, nullptr);
}

bool interrupt_requested() {
    return g_interrupted != 0;
}

void clear_interrupt_request() {
    g_interrupted = 0;
}

}  // namespace sunlapse
