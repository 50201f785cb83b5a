// The cubemap and atlas lookups on the GPU (headless EGL), with packs made
// here (no bake): constant faces seen along each axis, a smooth strip seen
// across face edges and a cube corner (no seams), an atlas on a tiny
// lightmapped glTF seen from two eyes, each against the CPU compositor
// (compositor.h) and against the analytic light; and the view rules per mode.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "gl_fixture.h"
#include "mini_gltf.h"
#include "sunlapse/compositor.h"
#include "sunlapse/cubemap.h"
#include "sunlapse/error.h"
#include "sunlapse/lookup_modes.h"
#include "sunlapse/renderer.h"
#include "test_support.h"

namespace sunlapse {
namespace {

using RendererModesGLTest = test::HeadlessGlTest;

// A pack of `mode` with K basis images, a mean and a sky filled by fill(layer,
// x, y) (layer 0..K-1 basis, K mean, K+1 sky), half-rounded as read_pack
// returns them; keyframes at 600 and 720 with coefficients `c` (K x 2).
template <class Fill>
Pack make_pack(const std::string& mode, int w, int h, int K, const std::vector<float>& c,
               const Fill& fill) {
    Pack p;
    p.mode = mode;
    p.width = w;
    p.height = h;
    p.camera = "Camera";
    p.keyframe_minutes = {600, 720};
    p.coefficients = c;
    p.variance = {2.0f, 1.0f};
    auto image = [&](int layer) {
        Image im(w, h, 3);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const glm::vec3 v = fill(layer, x, y);
                for (int ch = 0; ch < 3; ++ch) im.at(x, y, ch) = v[ch];
            }
        round_to_half(im);
        return im;
    };
    for (int k = 0; k < K; ++k) p.basis.push_back(image(k));
    p.mean = image(K);
    p.sky = image(K + 1);
    for (int m : {600, 660, 720}) {
        PackSunSample s;
        s.minute = m;
        s.direction = glm::normalize(glm::vec3(0.3f, 1.0f, 0.2f));
        s.irradiance = glm::vec3(700.0f);
        s.sky_scale = 0.5f + float(m - 600) / 240.0f;
        p.sun.push_back(s);
    }
    return p;
}

GltfCamera camera_at(glm::vec3 eye, glm::vec3 target, float yfov_rad = 0.9f) {
    GltfCamera c;
    c.name = "Camera";
    c.yfov_radians = yfov_rad;
    CameraView v;
    v.eye_m = eye;
    v.target_m = target;
    c.world = camera_to_world(v);
    return c;
}

// A floor far below: the cubemap tests look at the light pass, which covers
// every pixel whatever the geometry.
GltfScene floor_only() {
    GltfScene s;
    s.materials.push_back({});
    GltfMesh m;
    m.name = "Floor";
    m.positions = {{-50, -20, -50}, {50, -20, -50}, {50, -20, 50}, {-50, -20, 50}};
    m.normals.assign(4, glm::vec3(0, 1, 0));
    m.indices = {0, 2, 1, 0, 3, 2};
    m.material = 0;
    s.meshes.push_back(m);
    return s;
}

// The world ray through pixel (x, y) (row 0 at the top) of a view, from the
// perspective projection's definition: an independent check of the
// renderer's camera and of its per-pixel direction.
glm::vec3 pixel_ray(const CameraView& view, int w, int h, int x, int y) {
    const glm::mat4 world = camera_to_world(view);
    const float tan_y = std::tan(0.5f * glm::radians(view.yfov_deg));
    const float tan_x = tan_y * float(w) / float(h);
    const float nx = (float(x) + 0.5f) / float(w) * 2.0f - 1.0f;
    const float ny = 1.0f - (float(y) + 0.5f) / float(h) * 2.0f;
    return glm::normalize(nx * tan_x * glm::vec3(world[0]) + ny * tan_y * glm::vec3(world[1]) -
                          glm::vec3(world[2]));
}

constexpr glm::vec3 kEye{1.0f, 2.0f, 3.0f};

// Face i's constant colours: distinct in every channel, exact in half floats.
glm::vec3 face_colour(int face, int layer) {
    return glm::vec3(float(face + 1), 0.5f * float(6 - face), 0.25f * float(face * face)) +
           glm::vec3(float(layer) * 8.0f);
}

TEST_F(RendererModesGLTest, CubemapFacesAreSeenAlongTheirAxes) {
    const int n = 8, K = 1;
    // Basis 0 is zero, so indirect = the mean; the mean and the sky are
    // constant per face with different constants.
    const Pack pack = make_pack("cubemap", n, 6 * n, K, {0.0f, 0.0f}, [&](int layer, int, int y) {
        return layer == 0 ? glm::vec3(0.0f) : face_colour(y / n, layer - K);
    });
    Renderer renderer(pack, floor_only(), camera_at(kEye, kEye + glm::vec3(0, 0, -1)));
    renderer.set_output_size(16, 12);  // any aspect: a cubemap is not the screen
    FrameInputs in = frame_inputs_at(pack, 660.0);
    for (int face = 0; face < kCubeFaces; ++face) {
        // 30 degrees: every pixel's ray stays well inside the face looked at.
        renderer.set_view(kEye, kEye + glm::vec3(kCubeFaceAxes[std::size_t(face)].forward), 30.0f);
        for (int terms : {int(kLayerIndirect), int(kLayerSky)}) {
            in.terms = terms;
            renderer.render(in);
            const Image img = renderer.read_linear();
            const glm::vec3 expected = terms == kLayerIndirect
                                           ? face_colour(face, 0)
                                           : in.sky_scale * face_colour(face, 1);
            float worst = 0;
            for (int y = 0; y < img.height; ++y)
                for (int x = 0; x < img.width; ++x)
                    for (int c = 0; c < 3; ++c)
                        worst = std::max(worst, std::abs(img.at(x, y, c) - expected[c]));
            // Bilinear weights of four equal texels: exact but for float
            // rounding (values below 20: ~1e-6). Another face's colour would
            // be off by 0.25 at least.
            EXPECT_LT(worst, 1e-4f) << "face " << face << " terms " << terms;
        }
    }
}

// Linear functions of the direction per layer: continuous across face edges,
// so any seam is the lookup's.
glm::vec3 smooth_of(int layer, const glm::vec3& d) {
    const glm::mat3 a[4] = {
        glm::mat3(0.5f, -0.2f, 0.1f, 0.3f, 0.4f, -0.3f, -0.2f, 0.1f, 0.5f),
        glm::mat3(-0.3f, 0.2f, 0.4f, 0.1f, -0.5f, 0.2f, 0.4f, 0.3f, -0.1f),
        glm::mat3(0.4f, 0.3f, 0.2f, -0.3f, 0.2f, 0.4f, 0.2f, -0.4f, 0.3f),  // mean
        glm::mat3(0.6f, 0.1f, -0.2f, 0.2f, 0.5f, 0.1f, -0.1f, 0.2f, 0.4f),  // sky
    };
    const glm::vec3 offset =
        layer == 2 ? glm::vec3(1.5f, 1.2f, 1.0f) : (layer == 3 ? glm::vec3(2.0f) : glm::vec3(0.0f));
    return offset + a[layer] * d;
}

TEST_F(RendererModesGLTest, CubemapGradientHasNoSeamAcrossFacesAndMatchesCpu) {
    const int n = 16, K = 2;
    const std::vector<float> c = {0.8f, 0.4f, -0.6f, 0.9f};  // c_k(t_i) at [k * 2 + i]
    const Pack pack = make_pack("cubemap", n, 6 * n, K, c, [&](int layer, int x, int y) {
        return smooth_of(layer, glm::vec3(cube_face_direction(y / n, x, y % n, n)));
    });
    Renderer renderer(pack, floor_only(), camera_at(kEye, kEye + glm::vec3(0, 0, -1)));
    const int w = 64, h = 48;
    renderer.set_output_size(w, h);
    const FrameInputs in = frame_inputs_at(pack, 650.0, kLayerSky | kLayerIndirect);
    // The light is linear in d per channel: a_c . d with a_c the weighted sum
    // of every layer's coefficients; its gradient along the sphere is at most |a_c|.
    const glm::vec3 ex(1, 0, 0), ey(0, 1, 0), ez(0, 0, 1);
    const float layer_weight[4] = {in.weights[0], in.weights[1], 1.0f, in.sky_scale};
    float gradient = 0;
    for (int ch = 0; ch < 3; ++ch) {
        glm::vec3 a(0.0f);
        for (int l = 0; l < 4; ++l) {
            const float o = smooth_of(l, glm::vec3(0))[ch];
            a += layer_weight[l] * glm::vec3(smooth_of(l, ex)[ch] - o, smooth_of(l, ey)[ch] - o,
                                             smooth_of(l, ez)[ch] - o);
        }
        gradient = std::max(gradient, glm::length(a));
    }
    // Yaw 45: the edge between the north (-Z) and east (+X) faces down the
    // middle; yaw 45 pitch 35.26: the cube's corner +X +Y -Z in the middle;
    // pitch 90 with a wide view: the top face and its four edges.
    struct Turn {
        double yaw, pitch;
        float yfov;
    };
    for (const Turn& t : {Turn{45, 0, 60}, Turn{45, 35.26, 60}, Turn{0, 90, 120}}) {
        const glm::vec3 d(yaw_pitch_direction(t.yaw, t.pitch));
        renderer.set_view(kEye, kEye + d, t.yfov);
        renderer.render(in);
        const Image gpu = renderer.read_linear();
        std::vector<glm::vec3> rays;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) rays.push_back(pixel_ray(renderer.view(), w, h, x, y));
        const Image cpu = composite_cubemap(pack, Image(w, h, 3, 0.0f), in, rays);
        float worst_cpu = 0, worst_truth = 0, peak = 0;
        double squared = 0;
        int off_cpu = 0;
        for (int p = 0; p < w * h; ++p) {
            const glm::vec3 d_p = rays[std::size_t(p)];
            const glm::vec3 truth = in.sky_scale * smooth_of(3, d_p) +
                                    glm::max(smooth_of(2, d_p) + in.weights[0] * smooth_of(0, d_p) +
                                                 in.weights[1] * smooth_of(1, d_p),
                                             glm::vec3(0.0f));
            for (int ch = 0; ch < 3; ++ch) {
                const float g = gpu.pixels[std::size_t(p) * 3 + std::size_t(ch)];
                const float e = std::abs(g - cpu.pixels[std::size_t(p) * 3 + std::size_t(ch)]);
                worst_cpu = std::max(worst_cpu, e);
                // 1e-4: a hundred times the float difference of the same
                // arithmetic on GPU and CPU (~1e-6 of values ~1), so only a
                // different face or texel picked at an edge counts.
                off_cpu += e > 1e-4f;
                worst_truth = std::max(worst_truth, std::abs(g - truth[ch]));
                squared += double(g - truth[ch]) * double(g - truth[ch]);
                peak = std::max(peak, truth[ch]);
            }
        }
        // The texels hold the light at their centres' directions; between
        // centres bilinear is off by ~h^2/8 |f''| (h = 2/N: < 0.01 here), and
        // in the half texel at a face's edge the clamp holds the edge texel:
        // off by |gradient| x that half texel's angle, at most 1/N radian
        // (sqrt 2 / N in a corner). A seam (a neighbour face of the strip
        // bled in, or a wrong face or orientation) is off by a sizeable
        // fraction of the faces' difference, ~0.5.
        const float bound = gradient * std::sqrt(2.0f) / float(n) + 0.01f;
        const double psnr =
            10.0 * std::log10(double(peak) * double(peak) / (squared / double(w * h * 3)));
        std::printf(
            "yaw %g pitch %g: |GPU - truth| max %.4f (PSNR %.1f dB), |GPU - CPU| max "
            "%.2g (%d of %d samples over 1e-4), bound %.3f\n",
            t.yaw, t.pitch, double(worst_truth), psnr, double(worst_cpu), off_cpu, w * h * 3,
            double(bound));
        EXPECT_LT(worst_truth, bound) << "yaw " << t.yaw << " pitch " << t.pitch;
        // GPU and CPU do the same float arithmetic; the pixels whose ray is on
        // a face edge to within float rounding may pick the neighbouring
        // face (a one-pixel line, < 2 % of the samples), and those two faces
        // differ there by the clamp's error at most, the bound above.
        EXPECT_LT(worst_cpu, bound) << "yaw " << t.yaw << " pitch " << t.pitch;
        EXPECT_LT(off_cpu, w * h * 3 / 50) << "yaw " << t.yaw << " pitch " << t.pitch;
    }
}

TEST_F(RendererModesGLTest, CubemapTurnsButDoesNotMove) {
    const int n = 4;
    const Pack pack =
        make_pack("cubemap", n, 6 * n, 1, {0, 0}, [](int, int, int) { return glm::vec3(1.0f); });
    Renderer renderer(pack, floor_only(), camera_at(kEye, kEye + glm::vec3(0, 0, -1)));
    renderer.set_view(kEye, kEye + glm::vec3(1, 0.2f, 0), 50.0f);  // turning and zooming: fine
    const std::string moved =
        test::error_of([&] { renderer.set_view(kEye + glm::vec3(0.5f, 0, 0), kEye, 50.0f); });
    EXPECT_NE(moved.find("may turn there but not move"), std::string::npos) << moved;
    EXPECT_NE(moved.find("0.5"), std::string::npos) << moved;  // how far it moved
}

TEST_F(RendererModesGLTest, ScreenPackTakesNoOtherView) {
    const Pack pack =
        make_pack("screen", 8, 6, 1, {0, 0}, [](int, int, int) { return glm::vec3(1.0f); });
    const GltfCamera cam = camera_at(kEye, glm::vec3(0));
    Renderer renderer(pack, floor_only(), cam);
    renderer.set_view(view_of_camera(cam));  // its own view is no change
    const std::string e =
        test::error_of([&] { renderer.set_view(kEye, glm::vec3(1, 0, 0), 50.0f); });
    EXPECT_NE(e.find("draws only that view"), std::string::npos) << e;
}

// ---- Atlas ----

// What the camera sees at a pixel, found by intersecting its ray with the
// quads: the CPU's own "rasterizer". `label` is the quad's index or -1.
struct Hit {
    int label = -1;
    AtlasFragment fragment;
};
Hit trace(const std::vector<test::AtlasQuad>& quads, glm::vec3 eye, glm::vec3 ray) {
    Hit best;
    best.fragment.view_direction = ray;  // the background's lookup where nothing is hit
    float nearest = 1e30f;
    for (std::size_t i = 0; i < quads.size(); ++i) {
        const test::AtlasQuad& q = quads[i];
        // eye + t ray = o + s a + u b: three equations, Cramer's rule.
        const glm::mat3 m(q.edge_a, q.edge_b, -ray);
        const float det = glm::determinant(m);
        if (std::abs(det) < 1e-9f) continue;
        const glm::vec3 sol = glm::inverse(m) * (eye - q.origin);
        const float s = sol.x, u = sol.y, t = sol.z;
        if (s < 0 || s > 1 || u < 0 || u > 1 || t <= 0 || t >= nearest) continue;
        nearest = t;
        best.label = int(i);
        best.fragment.covered = true;
        best.fragment.uv1 = q.uv1_origin + s * q.uv1_a + u * q.uv1_b;
        best.fragment.albedo = q.albedo;
    }
    return best;
}

TEST_F(RendererModesGLTest, AtlasLightIsAlbedoTimesTheAtlasFromAnyEye) {
    const std::filesystem::path dir = test::scratch_dir();
    const std::vector<test::AtlasQuad> quads = test::atlas_test_quads();
    const glm::vec3 named_eye(0.0f, 1.5f, 4.0f), named_target(0.0f, 0.5f, 0.0f);
    test::write_atlas_gltf(dir / "atlas.gltf", quads, "Camera", named_eye, named_target);
    const GltfScene scene = load_gltf(dir / "atlas.gltf");  // TEXCOORD_1 through the loader
    const GltfCamera* camera = scene.find_camera("Camera");
    ASSERT_NE(camera, nullptr);
    const int aw = 32, ah = 16, K = 2;
    const std::vector<float> c = {0.7f, -0.2f, 0.3f, 0.6f};
    // Smooth but not affine in uv (so texel positions matter), distinct per layer.
    Pack pack = make_pack("atlas", aw, ah, K, c, [&](int layer, int x, int y) {
        const float u = (float(x) + 0.5f) / float(aw), v = (float(y) + 0.5f) / float(ah);
        const float l = float(layer);
        return glm::vec3(0.2f + l * 0.5f + std::sin(6.0f * u + l), 0.5f + 0.8f * v * v * (1.0f + l),
                         0.4f + 0.3f * std::cos(9.0f * u * v + l));
    });
    // A sky environment with a distinct value per texel: where no surface
    // is, the background (s(t) x its lookup along the view ray) is compared too.
    Image strip(4, kCubeFaces * 4, 3);
    for (int y = 0; y < strip.height; ++y)
        for (int x = 0; x < strip.width; ++x)
            for (int ch = 0; ch < 3; ++ch)
                strip.at(x, y, ch) = 0.3f + 0.21f * float((x * 5 + y * 3 + ch) % 13);
    pack.sky_environment = strip;
    Renderer renderer(pack, scene, *camera);
    const int w = 80, h = 60;
    renderer.set_output_size(w, h);
    // The named camera, and an eye the bake never used: low, to the side,
    // looking across both charts.
    CameraView other;
    other.eye_m = {1.6f, 0.4f, 1.5f};
    other.target_m = {-1.0f, 0.6f, -2.0f};
    other.yfov_deg = 70.0f;
    for (const CameraView& view : {view_of_camera(*camera), other}) {
        renderer.set_view(view);
        FrameInputs in = frame_inputs_at(pack, 630.0, kLayerDirect);
        renderer.render(in);
        const Image direct = renderer.read_linear();
        in.terms = kLayerAll;
        renderer.render(in);
        const Image gpu = renderer.read_linear();
        std::vector<Hit> hits;
        std::vector<AtlasFragment> fragments;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                hits.push_back(trace(quads, view.eye_m, pixel_ray(view, w, h, x, y)));
                fragments.push_back(hits.back().fragment);
            }
        const Image cpu = composite_atlas(pack, direct, in, fragments);
        // Compare where the CPU's 3x3 neighbourhood is one surface: at a
        // silhouette the rasterizer's and the ray's coverage may differ by a pixel.
        int compared = 0, seen[3] = {0, 0, 0};
        float worst = 0;
        for (int y = 1; y + 1 < h; ++y)
            for (int x = 1; x + 1 < w; ++x) {
                const int label = hits[std::size_t(y * w + x)].label;
                bool interior = true;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx)
                        interior &= hits[std::size_t((y + dy) * w + x + dx)].label == label;
                if (!interior) continue;
                ++compared;
                ++seen[label + 1];
                for (int ch = 0; ch < 3; ++ch)
                    worst = std::max(worst, std::abs(gpu.at(x, y, ch) - cpu.at(x, y, ch)));
            }
        // The GPU interpolates uv1 perspective-correctly in float (~1e-6 of
        // the atlas, a few 1e-5 of the light's values near 3); the light per
        // texel changes by ~0.2, so one texel (or half a texel: texel centres
        // at +0.5) of error would be ~0.05, and a missing albedo ~1.
        std::printf("eye %g,%g,%g: |GPU - CPU| max %.2g over %d interior pixels (%d background)\n",
                    double(view.eye_m.x), double(view.eye_m.y), double(view.eye_m.z), double(worst),
                    compared, seen[0]);
        EXPECT_LT(worst, 2e-3f) << "eye " << view.eye_m.x;
        EXPECT_GT(seen[0], 100) << "the background is in view";
        EXPECT_GT(seen[1], 200) << "the floor is in view";
        EXPECT_GT(seen[2], 200) << "the wall is in view";
        EXPECT_GT(compared, w * h / 2);
    }
}

TEST_F(RendererModesGLTest, AtlasRefusesAMeshWithoutLightmapUvs) {
    const std::filesystem::path dir = test::scratch_dir();
    std::vector<test::AtlasQuad> quads = test::atlas_test_quads();
    quads[1].has_uv1 = false;
    test::write_atlas_gltf(dir / "plain.gltf", quads, "Camera", {0, 1.5f, 4}, {0, 0.5f, 0});
    const GltfScene scene = load_gltf(dir / "plain.gltf");
    const Pack pack =
        make_pack("atlas", 8, 4, 1, {0, 0}, [](int, int, int) { return glm::vec3(1.0f); });
    const std::string e =
        test::error_of([&] { Renderer r(pack, scene, *scene.find_camera("Camera")); });
    EXPECT_NE(e.find("mesh 'Wall' has no TEXCOORD_1"), std::string::npos) << e;
}

}  // namespace
}  // namespace sunlapse
