#include "test_support.h"

#include "sunlapse/error.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>

namespace sunlapse::test {

namespace fs = std::filesystem;

fs::path scratch_dir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "scratch";
    for (char& c : name)
        if (c == '/') c = '_';
    fs::path dir = fs::current_path() / "scratch" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

fs::path source_root() { return fs::path(SUNLAPSE_SOURCE_ROOT); }

fs::path conformance_dir() {
    fs::path dir = fs::path(SUNLAPSE_CONFORMANCE_DIR);
    return fs::is_directory(dir) ? fs::canonical(dir) : fs::path();
}

RunResult run_cli(const std::string& args) {
    return run_command(std::string("'") + SUNLAPSE_CLI + "' " + args);
}

RunResult run_command(const std::string& command_line) {
    const std::string command = command_line + " 2>&1";
    RunResult result;
    FILE* pipe = ::popen(command.c_str(), "r");
    if (!pipe) return result;
    std::array<char, 4096> buffer{};
    while (std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe))
        result.output.append(buffer.data(), n);
    const int status = ::pclose(pipe);
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return result;
}

std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

bool have_program(const std::string& program) {
    const std::string command = "command -v '" + program + "' >/dev/null 2>&1";
    return std::system(command.c_str()) == 0;
}

bool gl_required() {
    const char* value = std::getenv("SUNLAPSE_REQUIRE_GL");
    return value && *value && std::string(value) != "0";
}

bool says_no_gl(const std::string& output) {
    return output.find("sunlapse: error: no EGL") != std::string::npos;
}

}  // namespace sunlapse::test
