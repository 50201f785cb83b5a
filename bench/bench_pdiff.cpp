// The perceptual metric on an 800x600 pair: time per pair and per megapixel,
// and the ratio against the reference tool (perceptualdiff 2.1) as issue 4
// quotes it for this machine: 0.33 s with 2 threads. The reference itself is
// not run: it is not packaged in Debian and cannot be downloaded here, so
// the ratio is against that quoted figure, not a same-process peer.
//
//   build/bin/bench_pdiff                 (Google Benchmark table + summary)
//   build/bin/bench_pdiff --benchmark_filter=none   (summary only)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <thread>
#include <vector>

#include "bench_args.h"
#include "sunlapse/image.h"
#include "sunlapse/pdiff.h"

namespace {

using sunlapse::Image;
using sunlapse::PdiffOptions;

constexpr int kWidth = 800, kHeight = 600;
constexpr double kReferenceSeconds = 0.33;  // issue 4: perceptualdiff 2.1, 2 threads

// A deterministic 8-bit RGBA pair that looks like two renders of a scene:
// smooth shading with texture, and the second with a moved highlight, a
// tinted patch and per-pixel noise of +-2 levels (Monte Carlo-like), so that
// every code path (luminance, colour, masking) does real work.
struct Pair {
    Image a, b;
};

float quantize(double v) {
    return float(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)) / 255.0f;
}

Pair make_pair() {
    Pair p{Image(kWidth, kHeight, 4), Image(kWidth, kHeight, 4)};
    std::uint32_t seed = 12345;
    const auto noise = [&seed] {
        seed = seed * 1664525u + 1013904223u;  // LCG: same numbers on every run
        return (int(seed >> 29) - 3) / 255.0;  // -3..4 levels, mostly +-2
    };
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            const double shade = 0.35 + 0.25 * std::sin(0.013 * x) * std::cos(0.011 * y);
            const double texture = 0.08 * std::sin(0.9 * x + 0.3 * y) * std::sin(0.21 * y);
            const double ha =
                std::exp(-((x - 300.0) * (x - 300.0) + (y - 250.0) * (y - 250.0)) / 900.0);
            const double hb =
                std::exp(-((x - 310.0) * (x - 310.0) + (y - 252.0) * (y - 252.0)) / 900.0);
            const bool patch = x > 520 && x < 640 && y > 380 && y < 470;
            for (int c = 0; c < 3; ++c) {
                const double base = shade + texture + 0.05 * c;
                p.a.at(x, y, c) = quantize(base + 0.5 * ha);
                const double tint = patch ? (c == 0 ? 0.06 : -0.03) : 0.0;
                p.b.at(x, y, c) = quantize(base + 0.5 * hb + tint + noise());
            }
            p.a.at(x, y, 3) = 1.0f;
            p.b.at(x, y, 3) = 1.0f;
        }
    return p;
}

const Pair& pair() {
    static const Pair p = make_pair();
    return p;
}

void report(benchmark::State& state) {
    const double megapixels = kWidth * kHeight / 1e6;
    state.counters["megapixels_per_s"] =
        benchmark::Counter(megapixels * double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_PerceptualDiff800x600(benchmark::State& state) {
    const Pair& p = pair();
    PdiffOptions options;
    long failed = 0;
    for (auto _ : state) {
        const auto result = sunlapse::perceptual_diff(p.a, p.b, options);
        failed = result.pixels_failed;
        benchmark::DoNotOptimize(failed);
    }
    state.counters["pixels_failed"] = double(failed);
    report(state);
}
BENCHMARK(BM_PerceptualDiff800x600)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PerceptualDiff800x600LuminanceOnly(benchmark::State& state) {
    const Pair& p = pair();
    PdiffOptions options;
    options.luminance_only = true;
    for (auto _ : state) benchmark::DoNotOptimize(sunlapse::perceptual_diff(p.a, p.b, options));
    report(state);
}
BENCHMARK(BM_PerceptualDiff800x600LuminanceOnly)->Unit(benchmark::kMillisecond)->UseRealTime();

// The summary: median wall time of repeated runs (the machine is shared, the
// median resists the odd preempted run).
void print_summary() {
    const Pair& p = pair();
    PdiffOptions options;
    (void)sunlapse::perceptual_diff(p.a, p.b, options);  // warm: planes allocated once
    std::vector<double> seconds;
    long failed = 0;
    for (int i = 0; i < 21; ++i) {
        const auto start = std::chrono::steady_clock::now();
        failed = sunlapse::perceptual_diff(p.a, p.b, options).pixels_failed;
        seconds.push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    std::sort(seconds.begin(), seconds.end());
    const double median = seconds[seconds.size() / 2];
    const double megapixels = kWidth * kHeight / 1e6;
    std::printf(
        "\nperceptual_diff, %dx%d RGBA pair, default options, %u hardware threads:\n"
        "  %d runs: median %.4f s per pair (min %.4f, max %.4f), %.4f s per megapixel,"
        " %ld pixels fail\n"
        "  reference perceptualdiff 2.1: %.2f s per pair with 2 threads (quoted by issue 4;"
        " not run here: not packaged in Debian)\n"
        "  ratio ours / reference = %.3f (goal <= 0.5)\n",
        kWidth, kHeight, std::thread::hardware_concurrency(), int(seconds.size()), median,
        seconds.front(), seconds.back(), median / megapixels, failed, kReferenceSeconds,
        median / kReferenceSeconds);
}

}  // namespace

// --help (bench_args.h): the usage lines of this file's head comment.
constexpr const char* kUsage =
    "usage: bench_pdiff                 (Google Benchmark table + summary)\n       bench_pdiff "
    "--benchmark_filter=none   (summary only)\n(what it measures: the head of "
    "bench/bench_pdiff.cpp; its figures: docs/)\n";

int main(int argc, char** argv) {
    if (sunlapse::bench::asked_for_help(argc, argv, kUsage)) return 0;
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    print_summary();
    return 0;
}
