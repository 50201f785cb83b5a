// What every verb shares, through the real CLI: an unknown verb is named with
// the verbs there are, --version answers, and a usage error (a number out of
// range, a word for a number, an empty value) is one line that names the
// option and points to the verb's --help.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "test_support.h"

namespace sunlapse {
namespace {

using test::run_cli;

constexpr const char* kVerbs = "plan, bake, import, info, unpack, diff, render, view";

// `sunlapse ARGS` exits 2 with exactly `line` and its newline.
void expect_refused(const std::string& args, const std::string& line) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(r.output, line + "\n") << args;
}

TEST(Cli, AnUnknownVerbIsNamedWithTheVerbsThereAre) {
    expect_refused("frobnicate x",
                   "sunlapse: error: unknown verb 'frobnicate' (" + std::string(kVerbs) + ")");
    // A verb's name later on the line is not the verb: this said "pack is
    // required (see 'sunlapse render --help')".
    expect_refused("help render",
                   "sunlapse: error: unknown verb 'help' (" + std::string(kVerbs) + ")");
}

// With no verb CLI11 said only "A subcommand is required".
TEST(Cli, AnOptionBeforeAnyVerbIsNamed) {
    expect_refused("--bogus",
                   "sunlapse: error: unknown option '--bogus' before any verb "
                   "(sunlapse VERB [OPTIONS]; verbs: " +
                       std::string(kVerbs) + ")");
    EXPECT_EQ(run_cli("--help").exit_code, 0);
}

TEST(Cli, VersionIsTheProjects) {
    const auto r = run_cli("--version");
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.output.rfind("sunlapse 0.", 0), 0u) << r.output;
}

TEST(Cli, UsageErrorsAreOneLineNamingTheOptionAndTheVerbsHelp) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"bake spec.json -o out --jobs 0", "--jobs: must be a whole number >= 1, got '0'"},
        {"bake spec.json -o out --threads -1", "--threads: must be a whole number >= 0, got '-1'"},
        {"bake spec.json -o out --jobs 2.5", "--jobs: must be a whole number >= 1, got '2.5'"},
        {"bake spec.json -o out --frames ''", "--frames: the value is empty"},
        {"plan spec.json -o ''", "--out: the value is empty"},
        {"unpack p.exr --minute '' -o u.exr", "--minute: must be a number from 0 to 1439, got ''"},
        {"unpack p.exr --minute 1440 -o u.exr",
         "--minute: must be a number from 0 to 1439, got '1440'"},
        {"unpack p.exr --minute 750", "--out is required"},
        // Above an int, the limit is named (">= 1" was true of the value).
        {"bake spec.json -o out --jobs 3000000000",
         "--jobs: must be a whole number from 1 to 2147483647, got '3000000000'"},
        {"bake spec.json -o out --jobs ' 2'", "--jobs: must be a whole number >= 1, got ' 2'"},
        // strtod reads hexadecimal: this was minute 16.
        {"unpack p.exr --minute 0x10 -o u.exr",
         "--minute: must be a number from 0 to 1439, got '0x10'"},
    };
    for (const auto& [args, expected] : cases) {
        SCOPED_TRACE(args);
        const auto r = run_cli(args);
        EXPECT_EQ(r.exit_code, 2);
        const std::string verb = args.substr(0, args.find(' '));
        EXPECT_EQ(r.output,
                  "sunlapse: error: " + expected + " (see 'sunlapse " + verb + " --help')\n");
    }
}

}  // namespace
}  // namespace sunlapse
