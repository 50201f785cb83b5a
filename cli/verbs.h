// How verbs join the CLI: each verb_*.cpp defines a static Registration that
// adds its subcommand to the app. The verb parses arguments and calls library
// functions; it holds no logic of its own.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace sunlapse::cli {

using VerbSetup = std::function<void(CLI::App& app)>;

struct Registration {
    Registration(int order, VerbSetup setup);
};

// The process exit code a verb asks for (default 0). Errors thrown as
// sunlapse::Error exit with 2 after one line on stderr.
void set_exit_code(int code);

// Progress output: true when stderr is a terminal (draw bars), false for logs.
bool stderr_is_terminal();

// Option checks whose refusals read as one line, "--jobs: must be a whole
// number >= 1, got '0'" (CLI11's own range checks print the limits of a
// double in full, and let NaN through).
inline constexpr long kNoLimit = 0x7fffffffL;
CLI::Validator whole_number(long least, long most = kNoLimit);
CLI::Validator finite_number(double least, double most);
CLI::Validator positive_number(double most);  // in (0, most]
CLI::Validator decimal_number();              // any finite number, in decimal

}  // namespace sunlapse::cli
