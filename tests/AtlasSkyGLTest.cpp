// The atlas mode's background on the GPU (headless EGL): an atlas pack with a
// sky_environment (docs/atlas.md "The sky in atlas views") draws s(t) x the
// environment's cubemap lookup by view direction where a free camera sees no
// surface, and leaves every surface pixel exactly as without it. Packs made
// here (no bake); the expected background is reconstruct.h's cubemap_sample.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "atlas_view.h"
#include "gl_fixture.h"
#include "mini_gltf.h"
#include "sunlapse/cubemap.h"
#include "sunlapse/frame_inputs.h"
#include "sunlapse/lookup_modes.h"
#include "sunlapse/pack.h"
#include "sunlapse/reconstruct.h"
#include "sunlapse/renderer.h"
#include "test_support.h"

namespace sunlapse {
namespace {

using AtlasSkyGLTest = test::HeadlessGlTest;

// An atlas pack over the mini scene's two charts: one component, constant
// light; the sun table gives s(t) 0.5 .. 1.5.
Pack atlas_pack(int w, int h) {
    Pack p;
    p.mode = "atlas";
    p.width = w;
    p.height = h;
    p.camera = "Camera";
    p.keyframe_minutes = {600, 720};
    p.coefficients = {0.5f, 0.25f};
    p.variance = {2.0f, 1.0f};
    p.basis.push_back(Image(w, h, 3, 0.75f));
    p.mean = Image(w, h, 3, 0.5f);
    p.sky = Image(w, h, 3, 0.25f);
    for (int m : {600, 660, 720}) {
        PackSunSample s;
        s.minute = m;
        s.direction = glm::normalize(glm::vec3(0.3f, 1.0f, 0.2f));
        s.irradiance = glm::vec3(700.0f);
        s.sky_scale = 0.5f + float(m - 600) / 120.0f;
        p.sun.push_back(s);
    }
    return p;
}

// Six N x N faces, each with its own level and a ramp along x and y, so the
// wrong face, a flipped face or a half-texel shift all show.
Image environment_strip(int n) {
    Image strip(n, kCubeFaces * n, 3);
    for (int face = 0; face < kCubeFaces; ++face)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const float u = (float(x) + 0.5f) / float(n), v = (float(y) + 0.5f) / float(n);
                strip.at(x, face * n + y, 0) = 0.5f + 0.4f * float(face);
                strip.at(x, face * n + y, 1) = 1.0f + 2.0f * u;
                strip.at(x, face * n + y, 2) = 1.0f + 3.0f * v;
            }
    round_to_half(strip);  // as read_pack returns it
    return strip;
}

// Whether direction d is within `margin` of an edge between two cube faces,
// where the GPU's and the CPU's float rounding may pick different faces.
bool near_face_edge(const glm::vec3& d, float margin) {
    const glm::vec3 a = glm::abs(d);
    const float top = std::max({a.x, a.y, a.z});
    int close = 0;
    for (int i = 0; i < 3; ++i) close += top - a[i] < margin;
    return close > 1;
}

// Whether the ray eye + t d meets any triangle of the scene.
bool ray_hits(const GltfScene& scene, const glm::vec3& eye, const glm::vec3& d) {
    float t = 0, u = 0, v = 0;
    for (const GltfMesh& mesh : scene.meshes)
        for (std::size_t i = 0; i + 2 < mesh.indices.size(); i += 3)
            if (test::ray_triangle(eye, d, mesh.positions[mesh.indices[i]],
                                   mesh.positions[mesh.indices[i + 1]],
                                   mesh.positions[mesh.indices[i + 2]], t, u, v))
                return true;
    return false;
}

// Whether every pixel within `radius` of (x, y) sees the sky.
bool sky_around(const GltfScene& scene, const CameraView& view, int w, int h, int x, int y,
                int radius) {
    for (int j = -radius; j <= radius; ++j)
        for (int i = -radius; i <= radius; ++i)
            if (ray_hits(
                    scene, view.eye_m,
                    test::view_ray(view.eye_m, view.target_m, view.yfov_deg, w, h, x + i, y + j)))
                return false;
    return true;
}

struct Views {
    Image with, without;
    CameraView view;
    int w, h;
};

// The same view of the same pack rendered with and without its environment.
Views render_both(const std::filesystem::path& dir, float minute, int terms, int supersampling) {
    test::write_atlas_gltf(dir / "atlas.gltf", test::atlas_test_quads(), "Camera", {0, 1.5f, 4},
                           {0, 0.5f, 0});
    const GltfScene scene = load_gltf(dir / "atlas.gltf");
    Pack pack = atlas_pack(32, 16);
    Views out;
    out.w = 96;
    out.h = 72;
    // Low, looking over the wall's top and past the floor's side: sky in
    // front, above and to the left, through several faces of the cube.
    out.view.eye_m = {1.8f, 0.6f, 2.5f};
    out.view.target_m = {-1.5f, 1.4f, -2.0f};
    out.view.yfov_deg = 80.0f;
    RendererSettings settings;
    settings.supersampling = supersampling;
    for (bool environment : {false, true}) {
        pack.sky_environment.reset();
        if (environment) pack.sky_environment = environment_strip(16);
        Renderer renderer(pack, scene, *scene.find_camera("Camera"), settings);
        renderer.set_output_size(out.w, out.h);
        renderer.set_view(out.view);
        renderer.render(frame_inputs_at(pack, minute, terms));
        (environment ? out.with : out.without) = renderer.read_linear();
    }
    return out;
}

TEST_F(AtlasSkyGLTest, TheBackgroundIsTheEnvironmentTimesTheSkyScaleWhereNoSurfaceIs) {
    const std::filesystem::path dir = test::scratch_dir();
    const float minute = 630;  // s = 0.5 + 30 / 120 = 0.75
    const Views v = render_both(dir, minute, kLayerAll, 1);
    const GltfScene scene = load_gltf(dir / "atlas.gltf");
    const Image surfaces =
        test::geometry_mask(scene, v.view.eye_m, v.view.target_m, v.view.yfov_deg, v.w, v.h);
    const Image strip = environment_strip(16);
    int background = 0, changed_surface = 0;
    float worst = 0;
    for (int y = 1; y + 1 < v.h; ++y)
        for (int x = 1; x + 1 < v.w; ++x) {
            const glm::vec3 d =
                test::view_ray(v.view.eye_m, v.view.target_m, v.view.yfov_deg, v.w, v.h, x, y);
            // A surface pixel (its 3 x 3 all hit): untouched by the background pass.
            if (surfaces.at(x, y, 0) > 0) {
                for (int c = 0; c < 3; ++c)
                    changed_surface += v.with.at(x, y, c) != v.without.at(x, y, c);
                continue;
            }
            // Sky pixels: the ray and its neighbours miss every quad.
            if (!sky_around(scene, v.view, v.w, v.h, x, y, 1) || near_face_edge(d, 1e-3f)) continue;
            ++background;
            const glm::vec3 want = 0.75f * cubemap_sample(strip, d);
            for (int c = 0; c < 3; ++c) {
                worst = std::max(worst, std::abs(v.with.at(x, y, c) - want[c]));
                EXPECT_EQ(v.without.at(x, y, c), 0.0f) << "no environment, no background";
            }
        }
    // The GPU's ray through a pixel matches the CPU's to ~1e-6 and the strip
    // changes by 0.125 .. 0.19 per texel: a texel off (wrong orientation, a
    // half-texel shift) is > 0.05, a wrong face > 0.3, a missing s(t) > 0.5.
    std::printf("background: %d pixels, |GPU - s(t) cubemap_sample| max %.2g\n", background,
                double(worst));
    EXPECT_GT(background, v.w * v.h / 5) << "the view shows sky";
    EXPECT_LT(worst, 2e-3f);
    EXPECT_EQ(changed_surface, 0) << "surface pixels are the same with the environment";
}

TEST_F(AtlasSkyGLTest, TheBackgroundIsPartOfTheSkyTermAndSupersampledWithTheView) {
    const std::filesystem::path dir = test::scratch_dir();
    // Without the sky term the background is black, as the sky on surfaces.
    const Views no_sky = render_both(dir, 630, kLayerDirect | kLayerIndirect, 1);
    for (std::size_t i = 0; i < no_sky.with.pixels.size(); ++i)
        ASSERT_EQ(no_sky.with.pixels[i], no_sky.without.pixels[i]) << "value " << i;
    // `sunlapse render`'s supersampling draws the background at the
    // supersampled size too: away from silhouettes it is the 1-sample one.
    const Views one = render_both(dir, 700, kLayerAll, 1);
    const Views six = render_both(dir, 700, kLayerAll, 6);
    const GltfScene scene = load_gltf(dir / "atlas.gltf");
    int compared = 0;
    float worst = 0;
    for (int y = 3; y + 3 < one.h; ++y)
        for (int x = 3; x + 3 < one.w; ++x) {
            const bool far_from_surfaces = sky_around(scene, one.view, one.w, one.h, x, y, 3);
            const glm::vec3 d = test::view_ray(one.view.eye_m, one.view.target_m, one.view.yfov_deg,
                                               one.w, one.h, x, y);
            if (!far_from_surfaces || near_face_edge(d, 0.05f)) continue;
            ++compared;
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, std::abs(six.with.at(x, y, c) - one.with.at(x, y, c)) /
                                            one.with.at(x, y, c));
        }
    // The pixel filter (3 px across) averages the environment over about a
    // quarter of a texel here; bilinear light is linear within a texel, so the
    // symmetric filter keeps its value except across texel rows and columns
    // (kinks of at most 1 % of these ramps' values over the filter).
    std::printf("supersampled background: %d pixels, max relative difference %.2g\n", compared,
                double(worst));
    EXPECT_GT(compared, one.w * one.h / 10);
    EXPECT_LT(worst, 0.01f);
}

}  // namespace
}  // namespace sunlapse
