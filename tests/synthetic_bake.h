// Synthetic bake folders for the importer's tests: a manifest plus
// direct/NNNN.exr, gi/NNNN.exr, sky.exr (and, when asked, noise/NNNN.exr)
// written through the image door,
// with indirect light we choose (so the right answer is known).
#pragma once

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <glm/geometric.hpp>
#include <random>
#include <string>
#include <vector>

#include "sunlapse/image.h"
#include "sunlapse/manifest.h"

namespace sunlapse::test {

struct SyntheticDay {
    int width = 32, height = 24;
    std::vector<int> minutes;  // one frame each
    std::vector<bool> sun_up;  // empty: sun up all day
    // Indirect light of frame f (GI = direct + indirect); direct of frame f.
    std::function<Image(int f)> indirect;
    std::function<Image(int f)> direct;
    float sky_level = 0.05f;
    float noise_sigma = 0;  // Gaussian noise added to GI (Monte Carlo stand-in)
    // When set, frame f's noise sigma in place of noise_sigma (noise that
    // moves with the light: a sun patch is noisier than the shade).
    std::function<float(int f)> noise_sigma_of;
    unsigned seed = 1;
    // Also write noise/NNNN.exr as the renderer does (manifest.h): GI's noise
    // is then (e_a + e_b) / 2 of two "half-sample renders" with noise of
    // sigma sqrt(2) each (so still sigma), and the noise file is (e_a - e_b) / 2,
    // independent of it with the same sigma. Night frames get black noise.
    bool write_noise = false;
};

// Smooth spatial patterns, values in [0, 1].
inline Image smooth_pattern(int w, int h, int which) {
    Image image(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float u = (x + 0.5f) / w, v = (y + 0.5f) / h;
            float value = 0;
            switch (which % 4) {
                case 0:
                    value = 0.5f + 0.5f * std::sin(3.1f * u + 0.7f);
                    break;
                case 1:
                    value = v;
                    break;
                case 2:
                    value = std::exp(-8.0f * ((u - 0.3f) * (u - 0.3f) + (v - 0.6f) * (v - 0.6f)));
                    break;
                default:
                    value = 0.5f + 0.5f * std::cos(5.0f * u * v);
                    break;
            }
            image.at(x, y, 0) = value;
            image.at(x, y, 1) = 0.9f * value;
            image.at(x, y, 2) = 0.8f * value + 0.05f;
        }
    return image;
}

// A direct-light image: a lit rectangle whose brightness follows the sun.
inline Image sunlit_direct(int w, int h, float level) {
    Image image(w, h, 3, 0.0f);
    for (int y = h / 4; y < 3 * h / 4; ++y)
        for (int x = w / 5; x < 3 * w / 5; ++x)
            for (int c = 0; c < 3; ++c) image.at(x, y, c) = level;
    return image;
}

inline std::string frame_file(const std::string& folder, int f) {
    char name[32];
    std::snprintf(name, sizeof name, "%s/%04d.exr", folder.c_str(), f);
    return name;
}

inline Manifest write_synthetic_bake(const std::filesystem::path& dir, const SyntheticDay& day) {
    std::filesystem::create_directories(dir / "direct");
    std::filesystem::create_directories(dir / "gi");
    Manifest m;
    m.spec_hash = "synthetic";
    m.scene = "synthetic.glb";
    m.camera = "Camera";
    m.mode = "screen";
    m.date = "2026-06-21";
    m.width = day.width;
    m.height = day.height;
    m.renderer = "synthetic";
    m.samples = 1;
    m.bounces = 1;
    m.sky_irradiance = glm::dvec3(100.0);
    m.renderer_version = "test";
    m.sky = "sky.exr";
    write_exr(dir / m.sky, Image(day.width, day.height, 3, day.sky_level));
    std::mt19937 rng(day.seed);
    std::normal_distribution<float> noise(0.0f, 1.0f);
    for (int f = 0; f < int(day.minutes.size()); ++f) {
        ManifestFrame frame;
        frame.index = f;
        frame.minute = day.minutes[f];
        const bool up = day.sun_up.empty() || day.sun_up[f];
        frame.sun_elevation_deg = up ? 30.0 : -10.0;
        frame.sun_azimuth_deg = 180.0;
        frame.sun_direction = glm::normalize(glm::dvec3(0.1 * f, up ? 0.5 : -0.2, -1.0));
        frame.sun_irradiance = up ? glm::dvec3(800, 750, 700) : glm::dvec3(0.0);
        frame.sky_scale = up ? 0.5 : 0.0;
        frame.direct = frame_file("direct", f);
        frame.gi = frame_file("gi", f);
        if (day.write_noise) frame.noise = frame_file("noise", f);
        const Image direct =
            day.direct ? day.direct(f) : sunlit_direct(day.width, day.height, up ? 1.0f : 0.0f);
        Image gi = direct;
        Image noise_image(day.width, day.height, 3, 0.0f);
        const Image indirect = day.indirect(f);
        const float sigma = day.noise_sigma_of ? day.noise_sigma_of(f) : day.noise_sigma;
        for (std::size_t i = 0; i < gi.pixels.size(); ++i) {
            gi.pixels[i] += indirect.pixels[i];
            if (sigma > 0 && up && !day.write_noise) gi.pixels[i] += sigma * noise(rng);
            if (sigma > 0 && up && day.write_noise) {
                const float half_sigma = sigma * std::sqrt(2.0f);
                const float a = half_sigma * noise(rng), b = half_sigma * noise(rng);
                gi.pixels[i] += 0.5f * (a + b);
                noise_image.pixels[i] = 0.5f * (a - b);
            }
        }
        write_exr(dir / frame.direct, direct);
        write_exr(dir / frame.gi, gi);
        if (day.write_noise) {
            std::filesystem::create_directories(dir / "noise");
            write_exr(dir / frame.noise, noise_image);
        }
        m.frames.push_back(frame);
    }
    write_manifest(dir / "manifest.json", m);
    return m;
}

// Minutes start, start + step, ... (count of them).
inline std::vector<int> minutes_from(int start, int step, int count) {
    std::vector<int> out;
    for (int i = 0; i < count; ++i) out.push_back(start + i * step);
    return out;
}

// Indirect = sum_j weights[j](f) * smooth_pattern(j), scaled.
inline std::function<Image(int)> low_rank_indirect(int w, int h,
                                                   std::vector<std::function<float(int)>> weights) {
    return [=](int f) {
        Image out(w, h, 3, 0.0f);
        for (std::size_t j = 0; j < weights.size(); ++j) {
            const Image p = smooth_pattern(w, h, int(j));
            const float a = weights[j](f);
            for (std::size_t i = 0; i < out.pixels.size(); ++i) out.pixels[i] += a * p.pixels[i];
        }
        return out;
    };
}

// The closed-loop tests' noisy day: 48x36 frames every `step_minutes` from
// 07:00, indirect light of rank 2 (a slow rise, ~0.2, and a swing of 0.15 at
// `swing_per_frame` radians per frame) with Gaussian render noise of `sigma`.
inline SyntheticDay rank2_noisy_day(int frames, int step_minutes, float swing_per_frame,
                                    float sigma, unsigned seed, bool write_noise) {
    SyntheticDay day;
    day.width = 48;
    day.height = 36;
    day.minutes = minutes_from(420, step_minutes, frames);
    day.indirect = low_rank_indirect(
        day.width, day.height,
        {[](int f) { return 0.2f + 0.01f * f; },
         [swing_per_frame](int f) { return 0.15f * std::sin(swing_per_frame * f); }});
    day.noise_sigma = sigma;
    day.seed = seed;
    day.write_noise = write_noise;
    return day;
}

// Screen features as blender_render.py --features writes them
// (docs/manifest.md "features"), into `dir` and named in `manifest`: a wall
// (x < 24) meeting the floor, their normals 90 degrees apart, albedos 0.5
// and 0.8. The caller writes the manifest.
inline void add_wall_floor_features(const std::filesystem::path& dir, Manifest& manifest) {
    Image normal(manifest.width, manifest.height, 3, 0.0f);
    Image albedo(manifest.width, manifest.height, 3, 0.5f);
    for (int y = 0; y < manifest.height; ++y)
        for (int x = 0; x < manifest.width; ++x) {
            normal.at(x, y, x < 24 ? 1 : 2) = 1.0f;
            if (x >= 24)
                for (int c = 0; c < 3; ++c) albedo.at(x, y, c) = 0.8f;
        }
    write_exr(dir / "features_normal.exr", normal);
    write_exr(dir / "features_albedo.exr", albedo);
    manifest.features_normal = "features_normal.exr";
    manifest.features_albedo = "features_albedo.exr";
}

}  // namespace sunlapse::test
