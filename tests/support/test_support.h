// Shared helpers for the test suite: scratch folders, running the CLI,
// and where the conformance cases and the source tree are.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace sunlapse::test {

// A fresh, empty folder under the build tree, named after the running test.
std::filesystem::path scratch_dir();

// The source tree root (scenes/, bake_scripts/, shaders/).
std::filesystem::path source_root();

// ../shared/conformance next to the checkout; empty when it is absent.
std::filesystem::path conformance_dir();

struct RunResult {
    int exit_code = -1;
    std::string output;  // stdout and stderr together
};

// Runs the built `sunlapse` binary with args (a shell-quoted string).
RunResult run_cli(const std::string& args);

// Runs a shell command line, stdout and stderr together.
RunResult run_command(const std::string& command);

// The message of the sunlapse::Error that `f` throws, or "(no error)".
std::string error_of(const std::function<void()>& f);

// True when `program` is on PATH.
bool have_program(const std::string& program);

}  // namespace sunlapse::test
