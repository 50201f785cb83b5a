// Helpers shared by the bake tests (BakeRunnerTest with fake renderers,
// BakeRunnerBakeTest and RendererAgreementBakeTest with the real ones):
// writing specs, starting the CLI as a killable child, reading images.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "sunlapse/image.h"
#include "test_support.h"

namespace sunlapse::test {

struct TinySpec {
    std::string renderer = "blender";
    int first_minute = 300, last_minute = 1080, step_minutes = 260;  // 4 frames
    int width = 64, height = 48;
    int samples = 16, bounces = 3;
};

// Writes DIR/NAME: the demo hall at Koldinghus (the paper's castle) on the
// summer solstice, as a tiny bake.
inline std::filesystem::path write_tiny_spec(const std::filesystem::path& dir, const TinySpec& s,
                                             const std::string& name = "spec.json") {
    const std::filesystem::path path = dir / name;
    std::ofstream out(path);
    out << "{\"scene\": \"" << (source_root() / "scenes" / "hall.glb").string()
        << "\", \"camera\": \"ViewCamera\",\n"
        << " \"location\": {\"latitude\": 55.49, \"longitude\": 9.47, \"utc_offset_hours\": 2},\n"
        << " \"date\": \"2026-06-21\",\n"
        << " \"minutes\": {\"first\": " << s.first_minute << ", \"last\": " << s.last_minute
        << ", \"step\": " << s.step_minutes << "},\n"
        << " \"image\": {\"width\": " << s.width << ", \"height\": " << s.height << "},\n"
        << " \"render\": {\"renderer\": \"" << s.renderer << "\", \"samples\": " << s.samples
        << ", \"bounces\": " << s.bounces << "},\n"
        << " \"mode\": \"screen\"}\n";
    return path;
}

inline std::string quoted(const std::filesystem::path& p) {
    return "'" + p.string() + "'";
}

// Sets an environment variable for the scope (the CLI, run through popen,
// inherits it), restoring the old value after.
class ScopedEnv {
  public:
    ScopedEnv(const char* name, const std::string& value) : name_(name) {
        if (const char* old = std::getenv(name)) old_ = old;
        ::setenv(name, value.c_str(), 1);
    }
    ~ScopedEnv() {
        if (old_)
            ::setenv(name_, old_->c_str(), 1);
        else
            ::unsetenv(name_);
    }

  private:
    const char* name_;
    std::optional<std::string> old_;
};

// Starts `sunlapse ARGS...` as a child (output to log_path) and returns its pid.
inline pid_t start_cli(const std::vector<std::string>& args,
                       const std::filesystem::path& log_path) {
    const pid_t pid = ::fork();
    if (pid == 0) {
        const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(fd, 1);
        ::dup2(fd, 2);
        std::vector<char*> argv;
        static const std::string cli = SUNLAPSE_CLI;
        argv.push_back(const_cast<char*>(cli.c_str()));
        for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    return pid;
}

// Polls until done() or the timeout; true when done() held.
inline bool wait_until(const std::function<bool()>& done, double timeout_seconds) {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_seconds);
    while (std::chrono::steady_clock::now() < deadline) {
        if (done()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return done();
}

// True once pid has exited (reaped).
inline bool child_exited(pid_t pid) {
    int status = 0;
    return ::waitpid(pid, &status, WNOHANG) == pid;
}

inline std::filesystem::file_time_type mtime(const std::filesystem::path& p) {
    return std::filesystem::last_write_time(p);
}

inline double mean_of(const Image& image) {
    double sum = 0;
    for (float v : image.pixels) sum += v;
    return image.pixels.empty() ? 0.0 : sum / double(image.pixels.size());
}

inline float max_of(const Image& image) {
    float m = 0;
    for (float v : image.pixels) m = std::max(m, v);
    return m;
}

inline std::string read_text(const std::filesystem::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace sunlapse::test

namespace sunlapse::test {

inline ::testing::AssertionResult text_contains(const char* text_expr, const char* part_expr,
                                                const std::string& text, const std::string& part) {
    if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << text_expr << " does not contain " << part_expr
                                         << "\n  text: " << text << "\n  part: " << part;
}

}  // namespace sunlapse::test

// EXPECT that a string holds a part (gtest alone, without gmock's HasSubstr).
#define EXPECT_CONTAINS(text, part) EXPECT_PRED_FORMAT2(::sunlapse::test::text_contains, text, part)
