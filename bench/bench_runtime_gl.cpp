// Frame time and texture memory of the runtime's indirect light: our path
// (K PCA basis images, the sum in the fragment shader) against the paper's
// path (every keyframe's full indirect image kept on the GPU, the two around
// the minute interpolated), same scene, same shadow map, same process.
//
//   bench_runtime_gl [--size=1280x720] [--components=8,16] [--keyframes=96]
//                    [--shadow-map=2048] [--supersampling=S] [--jitter-passes=P] [--rounds=15]
//                    [benchmark flags]
//
// Prints, after Google Benchmark's table, the ratios the issue asks about:
// our frame time / the paper's (goal <= 1.3) and the paper's texture memory /
// ours (goal >= 5). GPU time comes from GL timer queries (gpu_ms counter);
// indirect_only rows time the indirect lookup alone (no shadow map, no sun).
#include <benchmark/benchmark.h>
#include <epoxy/gl.h>
#include <algorithm>
#include <chrono>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <glm/gtc/matrix_transform.hpp>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench_args.h"
#include "bench_scene.h"
#include "sunlapse/error.h"
#include "sunlapse/gl_context.h"
#include "sunlapse/renderer.h"

namespace {

using namespace sunlapse;

struct Config {
    int width = 1280, height = 720;
    std::vector<int> components = {8, 16};
    int keyframes = 96;  // a day at 15-minute keyframes (the paper: 288 at 5 minutes)
    int shadow_map = 2048;
    int rounds = 15;
    // The direct light's samples per pixel and axis (RendererSettings); the
    // same on every path, so the ratios compare the indirect lookups alone.
    int supersampling = RendererSettings{}.supersampling;
    int jitter_passes = RendererSettings{}.jitter_passes;
};
Config g_config;
std::unique_ptr<gl::HeadlessContext> g_context;

// One renderer per path, built once (uploading the paper's T frames is slow).
struct Path {
    std::string name;
    int K = 1;
    IndirectLookup lookup = IndirectLookup::ScreenPca;
    int terms = kLayerAll;
    Pack pack;
    std::unique_ptr<Renderer> renderer;
    double minute = 400;
    std::vector<double> wall_ms, gpu_ms;  // the interleaved rounds

    void frame(double* wall = nullptr, double* gpu = nullptr) {
        minute = minute >= 1100 ? 400 : minute + 7.3;  // between keyframes, always moving
        const auto t0 = std::chrono::steady_clock::now();
        renderer->render(frame_inputs_at(pack, minute, terms));
        glFinish();
        const auto t1 = std::chrono::steady_clock::now();
        if (wall) *wall = std::chrono::duration<double, std::milli>(t1 - t0).count();
        if (gpu) *gpu = renderer->last_gpu_ms();
    }
};
std::vector<std::unique_ptr<Path>> g_paths;

Path& add_path(const std::string& name, int K, IndirectLookup lookup, int terms) {
    auto p = std::make_unique<Path>();
    p->name = name;
    p->K = K;
    p->lookup = lookup;
    p->terms = terms;
    GltfCamera camera;
    const GltfScene scene = bench::make_scene(camera, /*lightmap_uvs=*/false);
    RendererSettings settings;
    settings.shadow_map_size = g_config.shadow_map;
    settings.supersampling = g_config.supersampling;
    settings.jitter_passes = g_config.jitter_passes;
    settings.lookup = lookup;
    p->pack = bench::make_pack("screen", g_config.width, g_config.height, K, g_config.keyframes);
    p->renderer = std::make_unique<Renderer>(p->pack, scene, camera, settings);
    p->frame();  // shader compilation and first-use costs, outside any timing
    g_paths.push_back(std::move(p));
    return *g_paths.back();
}

Path* find_path(const std::string& name) {
    for (auto& p : g_paths)
        if (p->name == name) return p.get();
    return nullptr;
}

void bm_frame(benchmark::State& state, Path* path) {
    double gpu_total = 0;
    int frames = 0;
    for (auto _ : state) {
        double gpu = 0;
        path->frame(nullptr, &gpu);
        gpu_total += gpu;
        ++frames;
    }
    state.counters["gpu_ms"] = gpu_total / std::max(frames, 1);
    state.counters["indirect_MB"] = double(path->renderer->indirect_texture_bytes()) / 1e6;
    state.counters["all_textures_MB"] = double(path->renderer->texture_bytes()) / 1e6;
}

using sunlapse::bench::median;
using sunlapse::bench::parse_flag;

}  // namespace

// --help (bench_args.h): the usage lines of this file's head comment.
constexpr const char* kUsage =
    "usage: bench_runtime_gl [--size=1280x720] [--components=8,16] [--keyframes=96]\n           "
    "[--shadow-map=2048] [--supersampling=S] [--jitter-passes=P] [--rounds=15]\n           "
    "[benchmark flags]\n(what it measures: the head of bench/bench_runtime_gl.cpp; its figures: "
    "docs/)\n";

int main(int argc, char** argv) {
    if (sunlapse::bench::asked_for_help(argc, argv, kUsage)) return 0;
    std::vector<char*> rest = {argv[0]};
    for (int i = 1; i < argc; ++i) {
        std::string v;
        if (parse_flag(argv[i], "--size", v)) {
            std::sscanf(v.c_str(), "%dx%d", &g_config.width, &g_config.height);
        } else if (parse_flag(argv[i], "--components", v)) {
            g_config.components.clear();
            for (std::size_t p = 0; p < v.size();) {
                g_config.components.push_back(std::stoi(v.substr(p)));
                p = v.find(',', p);
                if (p == std::string::npos) break;
                ++p;
            }
        } else if (parse_flag(argv[i], "--keyframes", v)) {
            g_config.keyframes = std::stoi(v);
        } else if (parse_flag(argv[i], "--rounds", v)) {
            g_config.rounds = std::stoi(v);
        } else if (parse_flag(argv[i], "--shadow-map", v)) {
            g_config.shadow_map = std::stoi(v);
        } else if (parse_flag(argv[i], "--supersampling", v)) {
            g_config.supersampling = std::stoi(v);
        } else if (parse_flag(argv[i], "--jitter-passes", v)) {
            g_config.jitter_passes = std::stoi(v);
        } else {
            rest.push_back(argv[i]);
        }
    }
    try {
        g_context = std::make_unique<gl::HeadlessContext>();
    } catch (const Error& e) {
        std::fprintf(stderr, "bench_runtime_gl: %s\n", e.what());
        return 1;
    }
    std::printf(
        "GL: %s | %s | %dx%d, keyframes T=%d, shadow map %d^2, PCSS, supersampling %dx%d x %d "
        "passes\n",
        g_context->info().gl_renderer.c_str(), g_context->info().gl_version.c_str(), g_config.width,
        g_config.height, g_config.keyframes, g_config.shadow_map, g_config.supersampling,
        g_config.supersampling, g_config.jitter_passes);

    const std::string paper = "paper_two_frame";
    add_path(paper, 1, IndirectLookup::ScreenTwoFrame, kLayerAll);
    add_path(paper + "_indirect_only", 1, IndirectLookup::ScreenTwoFrame, kLayerIndirect);
    for (int K : g_config.components) {
        add_path("ours_k" + std::to_string(K), K, IndirectLookup::ScreenPca, kLayerAll);
        add_path("ours_k" + std::to_string(K) + "_indirect_only", K, IndirectLookup::ScreenPca,
                 kLayerIndirect);
    }
    for (auto& p : g_paths)
        benchmark::RegisterBenchmark(p->name.c_str(), bm_frame, p.get())
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
    int bargc = int(rest.size());
    benchmark::Initialize(&bargc, rest.data());
    benchmark::RunSpecifiedBenchmarks();

    // The ratios come from rounds that draw one frame of every path in turn,
    // so a machine shared with other work slows all paths alike; medians
    // drop the rounds that another process interrupted.
    for (int round = 0; round < g_config.rounds; ++round)
        for (auto& p : g_paths) {
            double wall = 0, gpu = 0;
            p->frame(&wall, &gpu);
            p->wall_ms.push_back(wall);
            p->gpu_ms.push_back(gpu);
        }
    std::printf(
        "\ninterleaved medians over %d rounds (ms: wall / GL timer; MB of indirect textures):\n",
        g_config.rounds);
    for (auto& p : g_paths)
        std::printf("  %-34s %9.3f / %9.3f   %8.1f MB\n", p->name.c_str(), median(p->wall_ms),
                    median(p->gpu_ms), double(p->renderer->indirect_texture_bytes()) / 1e6);
    const Path* pp = find_path(paper);
    const Path* pi = find_path(paper + "_indirect_only");
    std::printf("ratios against the paper's two-frame path (T = %d full frames on the GPU):\n",
                g_config.keyframes);
    for (int K : g_config.components) {
        const Path* o = find_path("ours_k" + std::to_string(K));
        const Path* oi = find_path("ours_k" + std::to_string(K) + "_indirect_only");
        const double frame_ratio = median(o->wall_ms) / median(pp->wall_ms);
        const double gpu_ratio = median(o->gpu_ms) / std::max(median(pp->gpu_ms), 1e-9);
        const double memory_ratio = double(pp->renderer->indirect_texture_bytes()) /
                                    double(o->renderer->indirect_texture_bytes());
        std::printf(
            "  K=%-3d frame time %.2fx (goal <= 1.3), GL time %.2fx, texture memory %.1fx less "
            "(goal >= 5); indirect-only %.3f ms vs the paper's %.3f ms (GL timer)\n",
            K, frame_ratio, gpu_ratio, memory_ratio, median(oi->gpu_ms), median(pi->gpu_ms));
        // What the indirect lookup must at least read per frame: the packed
        // halves of K + 1 RGB layers, 16-byte texels of 8 halves, every pixel.
        const double packed = std::ceil(3.0 * (K + 1) / 8.0);
        const double bytes = packed * 16.0 * g_config.width * g_config.height;
        const double ms = median(oi->gpu_ms);
        std::printf("         indirect lookup reads >= %.1f MB/frame: %.2f GB/s achieved\n",
                    bytes / 1e6, ms > 0 ? bytes / (ms * 1e-3) / 1e9 : 0.0);
    }
    g_paths.clear();
    benchmark::Shutdown();
    return 0;
}
