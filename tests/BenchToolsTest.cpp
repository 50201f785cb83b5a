// The programs that try rules for `bake --adaptive` offline (docs/adaptive.md,
// "Stand-ins that see the transport, tried"): `bench_adaptive --table` writes
// the importer's judge on every frame of every span of a uniform bake, and
// bench/adaptive_rules.py replays the bake's loop on that table. Both run
// here for real on a synthetic day whose right answers are known, and each
// bad input they refuse is shown with its one line.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include "sunlapse/bake_reader.h"
#include "sunlapse/files.h"
#include "synthetic_bake.h"
#include "test_support.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;

// Debian's interpreter, which has numpy (python3-numpy); a `python3` earlier
// on PATH (pyenv, a venv) need not.
constexpr const char* kPython = "/usr/bin/python3";
constexpr int kFrames = 9;
constexpr int kKinkFrame = 5;

// Indirect light linear in time up to frame 5 and constant after it: a kink.
test::SyntheticDay kinked_day() {
    test::SyntheticDay day;
    day.minutes = test::minutes_from(600, 10, kFrames);
    day.indirect = test::low_rank_indirect(day.width, day.height, {[](int f) {
                                               return 0.1f + 0.1f * float(std::min(f, kKinkFrame));
                                           }});
    return day;
}

// Indirect light constant but for one frame, 2, four times as bright: a change
// that comes and goes within the first half of the day, which the middle
// frame (4) does not share.
constexpr int kPulseFrame = 2;
test::SyntheticDay pulse_day() {
    test::SyntheticDay day;
    day.minutes = test::minutes_from(600, 10, kFrames);
    day.indirect = test::low_rank_indirect(day.width, day.height,
                                           {[](int f) { return f == kPulseFrame ? 0.4f : 0.1f; }});
    return day;
}

// The line of `output` that holds `text` (empty when none does).
std::string line_with(const std::string& output, const std::string& text) {
    std::istringstream lines(output);
    std::string line;
    while (std::getline(lines, line))
        if (line.find(text) != std::string::npos) return line;
    return "";
}

struct Table {
    int frames = 0;
    long allowance = -1;
    std::map<std::tuple<int, int, int>, long> failing;  // (a, t, b) -> pixels
};

Table read_table(const fs::path& path) {
    std::ifstream in(path);
    Table table;
    std::string line, word;
    int row = 0;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream fields(line);
        if (row++ == 0) {
            fields >> word >> table.frames >> word >> table.allowance;
            continue;
        }
        if (row <= table.frames + 1) continue;  // the frames: index, usable, minute
        int a = 0, t = 0, b = 0;
        long pixels = 0;
        fields >> a >> t >> b >> pixels;
        table.failing[{a, t, b}] = pixels;
    }
    return table;
}

std::string quoted(const fs::path& path) {
    return "'" + path.string() + "'";
}

class BenchTools : public ::testing::Test {
  protected:
    void SetUp() override {
        if (std::string(SUNLAPSE_BENCH_ADAPTIVE).empty())
            GTEST_SKIP() << "the benchmark programs are not built (SUNLAPSE_BUILD_BENCHMARKS=OFF)";
        dir = test::scratch_dir();
        bake = dir / "bake";
        test::write_synthetic_bake(bake, kinked_day());
    }
    test::RunResult bench_adaptive(const std::string& args) const {
        return test::run_command(quoted(SUNLAPSE_BENCH_ADAPTIVE) + " --uniform=" + quoted(bake) +
                                 " " + args);
    }
    test::RunResult adaptive_rules(const fs::path& table) const {
        return test::run_command(std::string(kPython) + " " +
                                 quoted(test::source_root() / "bench" / "adaptive_rules.py") + " " +
                                 quoted(table));
    }
    void need_python() const {
        if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is absent";
    }
    fs::path dir, bake;
};

TEST_F(BenchTools, TheTableHoldsTheJudgeOfEveryFrameOfEverySpan) {
    const fs::path path = dir / "day.table";
    const test::RunResult r = bench_adaptive("--table=" + quoted(path));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Table table = read_table(path);
    EXPECT_EQ(table.frames, kFrames);
    EXPECT_GE(table.allowance, 0);
    // Every frame strictly inside every span of 2 to 8 steps of the 9 frames.
    std::size_t expected = 0;
    for (int steps = 2; steps < kFrames; ++steps)
        expected += std::size_t((kFrames - steps) * (steps - 1));
    EXPECT_EQ(table.failing.size(), expected);
    for (const auto& [key, pixels] : table.failing) {
        const auto [a, t, b] = key;
        // Linear on either side of the kink: interpolation is exact there.
        if (b <= kKinkFrame || a >= kKinkFrame) {
            EXPECT_EQ(pixels, 0) << "frame " << t << " from " << a << " and " << b;
        }
    }
    // Across the kink the linear interpolation is far off at the kink itself:
    // 0.6 of the pattern against 0.41 from frames 0 and 8.
    EXPECT_GT(table.failing.at({0, kKinkFrame, kFrames - 1}), table.allowance);
}

TEST_F(BenchTools, AdaptiveRulesReplaysTheBisectionOnTheTable) {
    need_python();
    const fs::path path = dir / "day.table";
    ASSERT_EQ(bench_adaptive("--table=" + quoted(path)).exit_code, 0);
    const test::RunResult r = adaptive_rules(path);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("9 sunlit frames"), std::string::npos) << r.output;
    // Frames 0 and 8 straddle the kink, so the bisection splits down to it;
    // the frames it skips lie where the light is linear and pass.
    EXPECT_NE(r.output.find("bisection (the bake's)"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("skipped failing 0 of"), std::string::npos) << r.output;
}

TEST_F(BenchTools, TheOracleSeesTheChangeThatTheMiddleFrameMisses) {
    need_python();
    bake = dir / "pulse";
    test::write_synthetic_bake(bake, pulse_day());
    const fs::path path = dir / "pulse.table";
    ASSERT_EQ(bench_adaptive("--table=" + quoted(path)).exit_code, 0);
    const test::RunResult r = adaptive_rules(path);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    // The middle frame 4 is what its ends 0 and 8 interpolate to, so the
    // bisection accepts the whole day at it and skips the pulse.
    const std::string bisection = line_with(r.output, "bisection (the bake's)");
    EXPECT_NE(bisection.find("   3 ("), std::string::npos) << r.output;
    EXPECT_NE(bisection.find("skipped failing 1 of 6 (2: "), std::string::npos) << r.output;
    // The oracle sees frame 2 fail in the half [0, 4] and splits down to it:
    // 0-4 every frame, 6 for [4, 8], and 8.
    const std::string oracle = line_with(r.output, "accepted where the halves pass (oracle)");
    EXPECT_NE(oracle.find("   7 ("), std::string::npos) << r.output;
    EXPECT_NE(oracle.find("skipped failing 0 of 2"), std::string::npos) << r.output;
    // The verdict table, worked out by hand for the 3- and 4-step spans of
    // frames 0-8 (6 and 5 of them). The middle passes in 7: every span
    // clear of frame 2, and [0, 3] at 1 and [1, 5] at 3, whose halves hold
    // the pulse (2 of 7 hidden). The halves pass in 6: the 5 clear spans and
    // [2, 5], whose middle 3 fails from the bright end 2 while its halves
    // [2, 3] and [3, 5] skip nothing wrong (1 of 6 missed).
    std::istringstream row(line_with(r.output, "     3-4 "));
    std::string steps, middle, halves, hidden, missed;
    int spans = 0;
    row >> steps >> spans >> middle >> halves >> hidden >> missed;
    EXPECT_EQ(steps, "3-4") << r.output;
    EXPECT_EQ(spans, 11) << r.output;
    EXPECT_EQ(middle, "64%") << r.output;
    EXPECT_EQ(halves, "55%") << r.output;
    EXPECT_EQ(hidden, "29%") << r.output;
    EXPECT_EQ(missed, "17%") << r.output;
}

TEST_F(BenchTools, ATableInAMissingFolderIsRefusedBeforeJudging) {
    const fs::path path = dir / "missing" / "day.table";
    const test::RunResult r = bench_adaptive("--table=" + quoted(path));
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("bench_adaptive: --table: " + path.string() + ": folder " +
                            (dir / "missing").string() + " does not exist"),
              std::string::npos)
        << r.output;
    // Refused before the bake is read (its first line names it).
    EXPECT_EQ(r.output.find("uniform bake"), std::string::npos) << r.output;
}

TEST_F(BenchTools, AQuietHalvesOtherThanOnOrOffIsRefusedBeforeJudging) {
    const test::RunResult r = bench_adaptive("--quiet-halves=maybe");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("bench_adaptive: --quiet-halves: 'maybe' is not on or off"),
              std::string::npos)
        << r.output;
    EXPECT_EQ(r.output.find("uniform bake"), std::string::npos) << r.output;
}

// --help prints the usage and does nothing else: the bake is not read.
TEST_F(BenchTools, HelpPrintsTheUsageBeforeAnyWork) {
    const test::RunResult r = bench_adaptive("--help");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.output.rfind("usage: bench_adaptive --uniform=DIR", 0), 0u) << r.output;
    EXPECT_EQ(r.output.find("uniform bake"), std::string::npos) << r.output;
}

// bench_pca and bench_import took any argument they did not know for
// nothing and ran their whole benchmark (bench_pca: 1.7 GB). Now a flag they
// do not know, or one without a positive count, is named with the usage
// before any work, and --help prints the usage alone.
TEST(BenchCounts, UnknownFlagsAreNamedBeforeAnyWork) {
    for (const char* program : {SUNLAPSE_BENCH_PCA, SUNLAPSE_BENCH_IMPORT}) {
        if (std::string(program).empty())
            GTEST_SKIP() << "the benchmark programs are not built (SUNLAPSE_BUILD_BENCHMARKS=OFF)";
        const std::string name = fs::path(program).filename().string();
        for (const std::string& args :
             {std::string("--frame 10"), std::string("--frames 0"), std::string("--width")}) {
            const test::RunResult r = test::run_command(quoted(program) + " " + args);
            EXPECT_EQ(r.exit_code, 2) << name << " " << args << ": " << r.output;
            const std::string flag = args.substr(0, args.find(' '));
            EXPECT_NE(r.output.find(name + ": " + flag + ": not one of the options below"),
                      std::string::npos)
                << r.output;
            EXPECT_NE(r.output.find("usage: " + name), std::string::npos) << r.output;
        }
        const test::RunResult help = test::run_command(quoted(program) + " --help");
        EXPECT_EQ(help.exit_code, 0) << help.output;
        EXPECT_EQ(help.output.rfind("usage: " + name, 0), 0u) << help.output;
    }
}

TEST_F(BenchTools, ThePredictedBakeIsWrittenAsABakeFolderWithTheSkippedFramesNotRendered) {
    const fs::path predicted = dir / "predicted";
    const test::RunResult r = bench_adaptive("--write-predicted=" + quoted(predicted));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("wrote the predicted bake to " + predicted.string()), std::string::npos)
        << r.output;
    // It reads as a bake (the links resolve), with as many frames rendered as
    // the prediction printed, the day's two ends among them, and the rest
    // without files.
    const Bake written = read_bake(predicted);
    const Bake uniform = read_bake(bake);
    ASSERT_EQ(written.manifest.frames.size(), std::size_t(kFrames));
    int rendered = 0;
    for (int t = 0; t < kFrames; ++t) {
        const ManifestFrame& f = written.manifest.frames[std::size_t(t)];
        EXPECT_EQ(f.minute, uniform.manifest.frames[std::size_t(t)].minute);
        if (written.rendered[std::size_t(t)]) {
            ++rendered;
            EXPECT_EQ(written.indirect[std::size_t(t)].pixels,
                      uniform.indirect[std::size_t(t)].pixels)
                << "frame " << t;
        } else {
            EXPECT_TRUE(f.gi.empty() && f.direct.empty() && f.noise.empty()) << "frame " << t;
            EXPECT_EQ(f.render_seconds, 0.0);
        }
    }
    EXPECT_TRUE(written.rendered.front() && written.rendered.back());
    EXPECT_LT(rendered, kFrames) << "the linear stretches need no frame inside";
    EXPECT_NE(r.output.find("frames rendered: " + std::to_string(rendered) + " of"),
              std::string::npos)
        << r.output;
    // With the record a real adaptive bake leaves beside its manifest.
    const auto record = nlohmann::json::parse(read_text_file(predicted / "adaptive.json"));
    EXPECT_EQ(record["rendered"].size(), std::size_t(rendered));
    EXPECT_FALSE(record["intervals"].empty());
    EXPECT_TRUE(fs::exists(predicted / "adaptive.svg"));
    // A folder that holds a bake is not written over, nor is a real
    // adaptive bake's prediction asked for.
    const test::RunResult again = bench_adaptive("--write-predicted=" + quoted(predicted));
    EXPECT_EQ(again.exit_code, 1) << again.output;
    EXPECT_NE(again.output.find("bench_adaptive: --write-predicted: " + predicted.string() +
                                " already holds a bake (manifest.json); name another folder"),
              std::string::npos)
        << again.output;
    const test::RunResult both = bench_adaptive("--adaptive=" + quoted(predicted) +
                                                " --write-predicted=" + quoted(dir / "other"));
    EXPECT_EQ(both.exit_code, 1) << both.output;
    EXPECT_NE(both.output.find("--write-predicted: writes the predicted bake, not with --adaptive"),
              std::string::npos)
        << both.output;
    EXPECT_FALSE(fs::exists(dir / "other"));
}

TEST_F(BenchTools, AdaptiveRulesNamesTheFileAndLineOfABadTable) {
    need_python();
    // Writes `text` to `name` (unless empty: no file) and expects the one line.
    const auto expect_refused = [&](const std::string& name, const std::string& text,
                                    const std::string& message) {
        const fs::path path = dir / name;
        if (!text.empty()) std::ofstream(path) << text;
        const test::RunResult r = adaptive_rules(path);
        EXPECT_EQ(r.exit_code, 1) << r.output;
        EXPECT_NE(r.output.find("adaptive_rules: " + path.string() + ": " + message),
                  std::string::npos)
            << r.output;
    };
    expect_refused("none.table", "", "No such file or directory");
    expect_refused("other.table", "{\"not\": \"a table\"}\n", "not a bench_adaptive --table file");
    expect_refused("bad.table", "# a comment\nframes 2 allowance 0\n0 1 600\n1 x 610\n",
                   "line 3 (not counting comments)");
    // The header itself, a table cut short, a day without a usable frame:
    // before, a crash (UnboundLocalError), silence and a division by zero.
    expect_refused("header.table", "frames x allowance 5\n",
                   "line 1 (not counting comments): invalid literal");
    expect_refused("short.table", "frames 3 allowance 5\n0 1 600\n",
                   "the table ends after 1 of its 3 frame lines");
    expect_refused("dark.table", "frames 2 allowance 5\n0 0 600\n1 0 610\n",
                   "no frame is usable (sunlit and rendered)");
}

}  // namespace
}  // namespace sunlapse
