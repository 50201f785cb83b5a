// The made-up scene and packs the runtime benchmarks draw (bench_runtime_gl,
// bench_runtime_modes_gl): the same floor and pillars and the same smooth
// light, so frame times compare across paths and modes.
#pragma once

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <string>

#include "sunlapse/gltf.h"
#include "sunlapse/image.h"
#include "sunlapse/pack.h"

namespace sunlapse::bench {

// Smooth, made-up images: the benchmark times memory traffic and ALU, not content.
inline Image smooth_image(int w, int h, float phase) {
    Image im(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                im.at(x, y, c) =
                    0.5f + 0.4f * std::sin(phase + 0.01f * float(x) + 0.013f * float(y) + float(c));
    return im;
}

// A pack of K smooth basis images (+ mean and sky) of w x h over T keyframes
// spread from 5:00 to 20:00, with a sun table every 15 minutes.
inline Pack make_pack(const std::string& mode, int w, int h, int K, int T) {
    Pack p;
    p.mode = mode;
    p.width = w;
    p.height = h;
    p.camera = "Camera";
    for (int t = 0; t < T; ++t) p.keyframe_minutes.push_back(300 + t * 900 / std::max(T - 1, 1));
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

// An axis-aligned box. With cells > 0 its six faces each get a chart of the
// atlas (TEXCOORD_1) inside cell `cell` of a cells x cells grid; with
// cells == 0 it has no lightmap UVs.
inline GltfMesh box(glm::vec3 lo, glm::vec3 hi, int cell = 0, int cells = 0) {
    GltfMesh m;
    const glm::vec3 c[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z},
                            {lo.x, hi.y, lo.z}, {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z},
                            {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    const int faces[6][4] = {{0, 1, 2, 3}, {5, 4, 7, 6}, {4, 0, 3, 7},
                             {1, 5, 6, 2}, {3, 2, 6, 7}, {4, 5, 1, 0}};
    const float size = cells > 0 ? 1.0f / float(cells) : 0.0f;
    const glm::vec2 corner(cells > 0 ? float(cell % cells) * size : 0.0f,
                           cells > 0 ? float(cell / cells) * size : 0.0f);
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
            if (cells > 0) m.uv1.push_back(chart + square[i] * size / 3.0f * 0.9f);
        }
        for (unsigned i : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(base + i);
    }
    return m;
}

// A floor with a 6 x 6 grid of pillars, seen from above at an angle: every
// pixel is covered, with shadows everywhere. With lightmap_uvs every box gets
// its own cell of a 7 x 7 atlas grid (1 floor + 36 pillars <= 49 cells).
inline GltfScene make_scene(GltfCamera& camera, bool lightmap_uvs) {
    GltfScene s;
    s.materials.push_back({});
    s.materials[0].base_color = {0.7f, 0.7f, 0.7f, 1.0f};
    const int cells = lightmap_uvs ? 7 : 0;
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

}  // namespace sunlapse::bench
