// Judging a free-camera (atlas mode) view against Cycles over the scene's
// surfaces: shared by tests/AtlasBakeTest.cpp and bench/bench_atlas_view.cpp
// (the demo-size figures in docs/atlas.md). The runtime draws no background
// in atlas mode while Cycles shows its sky, so the figures count the pixels
// whose ray hits the scene (less a one-pixel rim along silhouettes), and
// the runtime's other pixels take the reference's before the metric runs
// (it looks at neighbourhoods and would see an edge the bake never made).
#pragma once

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "runtime_quality.h"
#include "sunlapse/gltf.h"

namespace sunlapse::test {

// The unit ray through the centre of pixel (x, y) of a view (eye, target,
// vertical field of view, +Y up, row 0 at the top): the runtime's and
// blender_reference.py's pinhole.
inline glm::vec3 view_ray(const glm::vec3& eye, const glm::vec3& target, float yfov_deg, int width,
                          int height, int x, int y) {
    const glm::vec3 forward = glm::normalize(target - eye);
    const glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0, 1, 0)));
    const glm::vec3 up = glm::cross(right, forward);
    const float half = std::tan(float(M_PI) / 180 * yfov_deg / 2);
    const float aspect = float(width) / float(height);
    return glm::normalize(forward +
                          (2 * (float(x) + 0.5f) / float(width) - 1) * half * aspect * right +
                          (1 - 2 * (float(y) + 0.5f) / float(height)) * half * up);
}

// Moller-Trumbore: where the ray origin + t d (t > 0) meets triangle a, b, c,
// with barycentrics (1 - u - v, u, v); false when it misses.
inline bool ray_triangle(const glm::vec3& origin, const glm::vec3& d, const glm::vec3& a,
                         const glm::vec3& b, const glm::vec3& c, float& t, float& u, float& v) {
    const glm::vec3 e1 = b - a, e2 = c - a;
    const glm::vec3 pv = glm::cross(d, e2);
    const float det = glm::dot(e1, pv);
    if (std::abs(det) < 1e-9f) return false;
    const glm::vec3 tv = origin - a;
    u = glm::dot(tv, pv) / det;
    const glm::vec3 qv = glm::cross(tv, e1);
    v = glm::dot(d, qv) / det;
    t = glm::dot(e2, qv) / det;
    return u >= 0 && v >= 0 && u + v <= 1 && t > 0;
}

// The pixels of a view (eye, target, vertical field of view, +Y up, pixel
// centres) whose ray hits the scene, less a one-pixel rim along every
// silhouette: 1 there, 0 where the sky shows or a pixel mixes the two.
inline Image geometry_mask(const GltfScene& scene, const glm::vec3& eye, const glm::vec3& target,
                           float yfov_deg, int width, int height) {
    Image hit(width, height, 1);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const glm::vec3 d = view_ray(eye, target, yfov_deg, width, height, x, y);
            float t = 0, u = 0, v = 0;
            for (const GltfMesh& mesh : scene.meshes)
                for (std::size_t i = 0; i + 2 < mesh.indices.size() && hit.at(x, y, 0) == 0; i += 3)
                    if (ray_triangle(eye, d, mesh.positions[mesh.indices[i]],
                                     mesh.positions[mesh.indices[i + 1]],
                                     mesh.positions[mesh.indices[i + 2]], t, u, v))
                        hit.at(x, y, 0) = 1;
        }
    Image mask(width, height, 3);
    for (int y = 1; y + 1 < height; ++y)
        for (int x = 1; x + 1 < width; ++x) {
            bool all = true;
            for (int j = -1; j <= 1; ++j)
                for (int i = -1; i <= 1; ++i) all = all && hit.at(x + i, y + j, 0) > 0;
            for (int c = 0; c < 3; ++c) mask.at(x, y, c) = all ? 1.0f : 0.0f;
        }
    return mask;
}

// Figures (runtime_quality.h's definitions) over the pixels where mask > 0:
// PSNR of their display values, and Yee's failing pixels among them (the
// metric runs on the whole image, as a viewer sees it).
inline quality::Figures compare_surfaces(const Image& image, const Image& reference, float exposure,
                                         const Image& mask) {
    const Image da = display_from_linear(quality::rgb_of(image), exposure);
    const Image db = display_from_linear(quality::rgb_of(reference), exposure);
    PdiffOptions options;
    options.fov_degrees = 45.0 * da.width / 800.0;
    options.want_failure_map = true;
    const PdiffResult r = perceptual_diff(da, db, options);
    quality::Figures f;
    f.exposure = exposure;
    double squared = 0;
    for (int y = 0; y < da.height; ++y)
        for (int x = 0; x < da.width; ++x) {
            if (!(mask.at(x, y, 0) > 0)) continue;
            ++f.pixels;
            f.pixels_failed +=
                r.failure_map[std::size_t(y) * std::size_t(da.width) + std::size_t(x)] != 0;
            for (int c = 0; c < 3; ++c) {
                const double d = double(da.at(x, y, c)) - double(db.at(x, y, c));
                squared += d * d;
            }
        }
    f.psnr_db = 10.0 * std::log10(3.0 * double(f.pixels) / std::max(squared, 1e-30));
    return f;
}

// The mean luminance (Rec. 709 weights) of the linear image over the pixels
// where mask > 0: a bias of the whole view (a darker or brighter runtime)
// shows in the ratio of two such means, which per-pixel figures dilute.
inline double mean_luminance(const Image& image, const Image& mask) {
    double sum = 0;
    long pixels = 0;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            if (!(mask.at(x, y, 0) > 0)) continue;
            ++pixels;
            sum += 0.2126 * image.at(x, y, 0) + 0.7152 * image.at(x, y, 1) +
                   0.0722 * image.at(x, y, 2);
        }
    return pixels ? sum / double(pixels) : 0.0;
}

// `image` (RGB) with the pixels outside `mask` taken from `reference`.
inline Image outside_mask_from(const Image& image, const Image& reference, const Image& mask) {
    Image out = quality::rgb_of(image);
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x)
            if (mask.at(x, y, 0) == 0)
                for (int c = 0; c < 3; ++c) out.at(x, y, c) = reference.at(x, y, c);
    return out;
}

}  // namespace sunlapse::test
