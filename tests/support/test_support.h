// Shared helpers for the test suite: scratch folders, running the CLI,
// and where the conformance cases and the source tree are.
#pragma once

#include <gtest/gtest.h>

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

// True when SUNLAPSE_REQUIRE_GL is set to anything but "" or "0": this machine
// is known to have headless OpenGL 4.5 (scripts/test.sh sets it, having
// installed Mesa's EGL), so a test that finds no context fails rather than
// skips, and a broken gl_context.cpp cannot leave the GL tier green.
bool gl_required();

// True when a `sunlapse` run's output says it found no headless GL: the
// context's own errors ("no EGL: ...", "no EGL display offers OpenGL 4.5
// core ..."), not any line that happens to name EGL.
bool says_no_gl(const std::string& output);

}  // namespace sunlapse::test

// Where a test needs headless GL and has none: a skip with the reason, or a
// failure with it under SUNLAPSE_REQUIRE_GL. Returns from the function, as
// GTEST_SKIP() and FAIL() do.
#define SUNLAPSE_NO_GL(reason)                                                           \
    do {                                                                                 \
        if (::sunlapse::test::gl_required())                                             \
            FAIL() << "no headless OpenGL 4.5 (SUNLAPSE_REQUIRE_GL is set): " << reason; \
        GTEST_SKIP() << "no headless OpenGL 4.5: " << reason;                            \
    } while (false)
