// Frame time and texture memory of the three lookups (screen, cubemap,
// atlas) at one output size, same scene, same shadow map, same process:
//
//   bench_runtime_modes_gl [--size=1280x720] [--components=8,16] [--face=512]
//                          [--atlas=1024x1024] [--rounds=9]
//
// Screen packs are the output's size (the paper's fixed camera); a cubemap
// pack is a strip of six N x N faces; an atlas pack is W x H texels over the
// scene's TEXCOORD_1. Each row: the median over interleaved rounds (one frame
// of every path in turn, so a shared machine slows all alike) of the wall
// time of a whole frame and of the GL timer, both with all terms and with the
// indirect light alone (no sun, no shadow map), and the MB of the pack's
// textures on the GPU (packed basis + sky).
#include <epoxy/gl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <glm/gtc/matrix_transform.hpp>
#include <memory>
#include <string>
#include <vector>

#include "bench_args.h"
#include "bench_scene.h"
#include "sunlapse/error.h"
#include "sunlapse/gl_context.h"
#include "sunlapse/lookup_modes.h"
#include "sunlapse/renderer.h"

namespace {

using namespace sunlapse;

struct Config {
    int width = 1280, height = 720;
    std::vector<int> components = {8, 16};
    int face = 512;
    int atlas_w = 1024, atlas_h = 1024;
    int rounds = 9;
};
Config g_config;

struct Path {
    std::string name;
    int terms = kLayerAll;
    Pack pack;
    std::unique_ptr<Renderer> renderer;
    double minute = 400;
    std::vector<double> wall_ms, gpu_ms;

    void frame() {
        minute = minute >= 1100 ? 400 : minute + 7.3;  // between keyframes, always moving
        const auto t0 = std::chrono::steady_clock::now();
        renderer->render(frame_inputs_at(pack, minute, terms));
        glFinish();
        const auto t1 = std::chrono::steady_clock::now();
        wall_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        gpu_ms.push_back(renderer->last_gpu_ms());
    }
};

using sunlapse::bench::median;
using sunlapse::bench::parse_flag;

}  // namespace

// --help (bench_args.h): the usage lines of this file's head comment.
constexpr const char* kUsage =
    "usage: bench_runtime_modes_gl [--size=1280x720] [--components=8,16] [--face=512]\n           "
    "[--atlas=1024x1024] [--rounds=9]\n(what it measures: the head of "
    "bench/bench_runtime_modes_gl.cpp; its figures: docs/)\n";

int main(int argc, char** argv) {
    if (sunlapse::bench::asked_for_help(argc, argv, kUsage)) return 0;
    for (int i = 1; i < argc; ++i) {
        std::string v;
        if (parse_flag(argv[i], "--size", v)) {
            std::sscanf(v.c_str(), "%dx%d", &g_config.width, &g_config.height);
        } else if (parse_flag(argv[i], "--atlas", v)) {
            std::sscanf(v.c_str(), "%dx%d", &g_config.atlas_w, &g_config.atlas_h);
        } else if (parse_flag(argv[i], "--face", v)) {
            g_config.face = std::stoi(v);
        } else if (parse_flag(argv[i], "--rounds", v)) {
            g_config.rounds = std::stoi(v);
        } else if (parse_flag(argv[i], "--components", v)) {
            g_config.components.clear();
            for (std::size_t p = 0; p < v.size();) {
                g_config.components.push_back(std::stoi(v.substr(p)));
                p = v.find(',', p);
                if (p == std::string::npos) break;
                ++p;
            }
        } else {
            std::fprintf(stderr, "bench_runtime_modes_gl: unknown argument %s\n", argv[i]);
            return 2;
        }
    }
    std::unique_ptr<gl::HeadlessContext> context;
    try {
        context = std::make_unique<gl::HeadlessContext>();
    } catch (const Error& e) {
        std::fprintf(stderr, "bench_runtime_modes_gl: %s\n", e.what());
        return 1;
    }
    std::printf("GL: %s | %s | output %dx%d, 2048^2 PCSS shadow map, no supersampling\n",
                context->info().gl_renderer.c_str(), context->info().gl_version.c_str(),
                g_config.width, g_config.height);

    GltfCamera camera;
    const GltfScene scene = bench::make_scene(camera, /*lightmap_uvs=*/true);
    std::vector<std::unique_ptr<Path>> paths;
    for (int K : g_config.components)
        for (const std::string mode : {"screen", "cubemap", "atlas"})
            for (int terms : {int(kLayerAll), int(kLayerIndirect)}) {
                auto p = std::make_unique<Path>();
                p->terms = terms;
                const int w = mode == "screen"    ? g_config.width
                              : mode == "cubemap" ? g_config.face
                                                  : g_config.atlas_w;
                const int h = mode == "screen"    ? g_config.height
                              : mode == "cubemap" ? 6 * g_config.face
                                                  : g_config.atlas_h;
                p->name = mode + " K=" + std::to_string(K) + " " + std::to_string(w) + "x" +
                          std::to_string(h) + (terms == kLayerAll ? "" : " indirect only");
                p->pack = bench::make_pack(mode, w, h, K, /*T=*/96);  // a day at 15-minute keyframes
                p->renderer = std::make_unique<Renderer>(p->pack, scene, camera);
                p->renderer->set_output_size(g_config.width, g_config.height);
                // The views the modes exist for: turned at the camera, moved anywhere.
                const CameraView named = view_of_camera(camera);
                if (mode == "cubemap")
                    p->renderer->set_view(named.eye_m, named.eye_m + glm::vec3(0.5f, -0.4f, -1),
                                          50.0f);
                if (mode == "atlas") p->renderer->set_view({4, 3, 9}, {-2, 0, -2}, 55.0f);
                p->frame();  // shader compilation and first-use costs, outside the timing
                p->wall_ms.clear();
                p->gpu_ms.clear();
                paths.push_back(std::move(p));
            }
    for (int round = 0; round < g_config.rounds; ++round)
        for (auto& p : paths) p->frame();
    std::printf("medians over %d interleaved rounds:\n", g_config.rounds);
    std::printf("  %-38s %10s %10s %12s %12s\n", "path", "wall ms", "GL ms", "pack MB",
                "textures MB");
    for (auto& p : paths)
        std::printf("  %-38s %10.2f %10.2f %12.1f %12.1f\n", p->name.c_str(), median(p->wall_ms),
                    median(p->gpu_ms), double(p->renderer->indirect_texture_bytes()) / 1e6,
                    double(p->renderer->texture_bytes()) / 1e6);
    return 0;
}
