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

// Smooth made-up light: the benchmark times memory traffic and ALU, not content.
Image smooth_image(int w, int h, float phase) {
    Image im(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                im.at(x, y, c) =
                    0.5f + 0.4f * std::sin(phase + 0.01f * float(x) + 0.013f * float(y) + float(c));
    return im;
}

Pack make_pack(const std::string& mode, int w, int h, int K) {
    Pack p;
    p.mode = mode;
    p.width = w;
    p.height = h;
    p.camera = "Camera";
    const int T = 96;  // a day at 15-minute keyframes
    for (int t = 0; t < T; ++t) p.keyframe_minutes.push_back(300 + t * 900 / (T - 1));
    for (int k = 0; k < K; ++k)
        for (int t = 0; t < T; ++t)
            p.coefficients.push_back(std::cos(0.1f * float(k * t)) / float(k + 1));
    p.variance.assign(std::size_t(T), 1.0f);
    for (int k = 0; k < K; ++k) p.basis.push_back(smooth_image(w, h, float(k)));
    p.mean = smooth_image(w, h, -1.0f);
    p.sky = smooth_image(w, h, 2.0f);
    for (int m = 300; m <= 1200; m += 15) {
        PackSunSample s;
        s.minute = m;
        const float a = float(m - 750) / 450.0f;
        s.direction = glm::normalize(glm::vec3(a, 1.0f - 0.8f * a * a, 0.4f));
        s.irradiance = glm::vec3(900.0f, 870.0f, 820.0f);
        s.sky_scale = 1.0f;
        p.sun.push_back(s);
    }
    return p;
}

// An axis-aligned box whose six faces each get a cell of the atlas (TEXCOORD_1),
// cell `cell` of a grid of `cells` x `cells`.
GltfMesh box(glm::vec3 lo, glm::vec3 hi, int cell, int cells) {
    GltfMesh m;
    const glm::vec3 c[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z},
                            {lo.x, hi.y, lo.z}, {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z},
                            {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    const int faces[6][4] = {{0, 1, 2, 3}, {5, 4, 7, 6}, {4, 0, 3, 7},
                             {1, 5, 6, 2}, {3, 2, 6, 7}, {4, 5, 1, 0}};
    const float size = 1.0f / float(cells);
    const glm::vec2 corner(float(cell % cells) * size, float(cell / cells) * size);
    const glm::vec2 square[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    for (int f = 0; f < 6; ++f) {
        const int* q = faces[f];
        const glm::vec3 n = glm::normalize(glm::cross(c[q[1]] - c[q[0]], c[q[2]] - c[q[0]]));
        const unsigned base = unsigned(m.positions.size());
        // The face's chart: one sixth of the cell, in a 3 x 2 layout.
        const glm::vec2 chart = corner + glm::vec2(float(f % 3), float(f / 3)) * size / 3.0f;
        for (int i = 0; i < 4; ++i) {
            m.positions.push_back(c[q[i]]);
            m.normals.push_back(n);
            m.uv1.push_back(chart + square[i] * size / 3.0f * 0.9f);
        }
        for (unsigned i : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(base + i);
    }
    return m;
}

// A floor and a 6 x 6 grid of pillars seen from above at an angle (every
// pixel covered), as bench_runtime_gl draws, with lightmap UVs.
GltfScene make_scene(GltfCamera& camera) {
    GltfScene s;
    s.materials.push_back({});
    s.materials[0].base_color = {0.7f, 0.7f, 0.7f, 1.0f};
    const int cells = 7;  // 1 floor + 36 pillars <= 49 cells
    s.meshes.push_back(box({-20, -0.1f, -20}, {20, 0, 20}, 0, cells));
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) {
            const float x = -7.5f + 3.0f * float(i), z = -7.5f + 3.0f * float(j);
            s.meshes.push_back(box({x - 0.4f, 0, z - 0.4f},
                                   {x + 0.4f, 1.0f + float((i + j) % 4), z + 0.4f}, 1 + i * 6 + j,
                                   cells));
        }
    for (GltfMesh& m : s.meshes) m.material = 0;
    camera.name = "Camera";
    camera.yfov_radians = 0.9f;
    camera.world =
        glm::inverse(glm::lookAt(glm::vec3(0, 9, 14), glm::vec3(0, 0, 0), glm::vec3(0, 1, 0)));
    return s;
}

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

int main(int argc, char** argv) {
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
    const GltfScene scene = make_scene(camera);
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
                p->pack = make_pack(mode, w, h, K);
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
