// The whole `sunlapse import` of a synthetic day: seconds per stage and peak
// memory. 288 frames (every 5 minutes) of a smooth rank-4 indirect day with
// render-like noise, written as a real bake folder (manifest + EXRs), then
// imported with the defaults (adaptive keyframes, closed loop, denoised reference).
//
//     build/bin/bench_import [--width 200] [--height 150] [--frames 288]
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "../tests/synthetic_bake.h"
#include "bench_args.h"
#include "sunlapse/import.h"
#include "sunlapse/import_report.h"
#include "sunlapse/pack_writer.h"

namespace fs = std::filesystem;
using namespace sunlapse;

// --help (bench_args.h): the usage lines of this file's head comment.
constexpr const char* kUsage =
    "usage: bench_import [--width 200] [--height 150] [--frames 288]\n(what it measures: the head "
    "of bench/bench_import.cpp; its figures: docs/)\n";

int main(int argc, char** argv) {
    if (sunlapse::bench::asked_for_help(argc, argv, kUsage)) return 0;
    int width = 200, height = 150, frames = 288;
    if (!sunlapse::bench::parse_count_flags(
            argc, argv, {{"--width", &width}, {"--height", &height}, {"--frames", &frames}},
            kUsage))
        return 2;
    const fs::path dir = fs::temp_directory_path() / ("sunlapse-bench-import-" + std::to_string(::getpid()));
    test::SyntheticDay day;
    day.width = width;
    day.height = height;
    day.minutes = test::minutes_from(0, 1440 / frames, frames);
    day.sun_up.resize(std::size_t(frames));
    for (int f = 0; f < frames; ++f) day.sun_up[f] = day.minutes[f] >= 300 && day.minutes[f] <= 1260;
    const auto sun = [&](int f) {
        const float x = (day.minutes[f] - 300) / 960.0f;
        return x < 0 || x > 1 ? 0.0f : std::sin(3.14159f * x);
    };
    day.indirect = test::low_rank_indirect(width, height,
                                           {[&](int f) { return 0.3f * sun(f); },
                                            [&](int f) { return 0.1f * sun(f) * std::cos(0.02f * f); },
                                            [&](int f) { return 0.05f * sun(f) * std::sin(0.05f * f); },
                                            [&](int f) { return 0.03f * sun(f) * sun(f); }});
    day.direct = [&](int f) { return test::sunlit_direct(width, height, sun(f)); };
    day.noise_sigma = 0.01f;
    test::write_synthetic_bake(dir, day);

    const auto start = std::chrono::steady_clock::now();
    ImportResult result = import_bake(dir, ImportOptions{});
    write_pack(dir / "day.pack.exr", result.pack);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    result.report.pack_bytes = fs::file_size(dir / "day.pack.exr");
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    std::printf("import of %d frames at %dx%d: %.2f s, peak RSS %.0f MB\n", frames, width, height, seconds,
                double(usage.ru_maxrss) / 1024.0);
    for (const StageTiming& t : result.report.timings) std::printf("  %-12s %.3f s\n", t.stage.c_str(), t.seconds);
    std::printf("K = %d, %d keyframes, pack %llu bytes, raw %llu bytes (%s), all frames pass: %s\n",
                result.pack.components(), result.pack.keyframes(),
                (unsigned long long)result.report.pack_bytes, (unsigned long long)result.report.raw_bytes,
                summary_ratio(result.report).c_str(), result.report.all_pass ? "yes" : "no");
    std::printf("noise: %s\n", result.report.noise.reason.c_str());
    fs::remove_all(dir);
    return 0;
}
