// The cubemap and atlas lookups' pure parts (lookup_modes.h, reconstruct.h,
// compositor.h): the strip's inverse mapping, the CPU samplers, and the view
// and scene rules per mode with their messages.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "sunlapse/compositor.h"
#include "sunlapse/cubemap.h"
#include "sunlapse/error.h"
#include "sunlapse/lookup_modes.h"
#include "sunlapse/reconstruct.h"
#include "test_support.h"

namespace sunlapse {
namespace {

using test::error_of;

bool has(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

// cube_face_position is the exact inverse of the contract's
// cube_face_direction: every pixel centre of every face comes back.
TEST(LookupModesTest, CubeFacePositionInvertsTheContract) {
    const int n = 12;
    float worst = 0;
    for (int face = 0; face < kCubeFaces; ++face)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const glm::vec3 d(cube_face_direction(face, x, y, n));
                const CubeFacePosition p = cube_face_position(d, n);
                ASSERT_EQ(p.face, face) << x << "," << y;
                worst = std::max(worst, glm::length(p.position - glm::vec2(x + 0.5f, y + 0.5f)));
            }
    // Float division of unit vectors: ~1e-6 of a face; a wrong axis or sign
    // would be off by whole pixels.
    EXPECT_LT(worst, 1e-4f);
}

TEST(LookupModesTest, YawPitchRoundTrip) {
    for (double yaw : {0.0, 45.0, 90.0, 200.0, 359.0})
        for (double pitch : {-80.0, -10.0, 0.0, 30.0, 89.0}) {
            const glm::vec2 back =
                yaw_pitch_of_direction(glm::vec3(yaw_pitch_direction(yaw, pitch)));
            EXPECT_NEAR(back.x, yaw, 1e-3) << yaw << " " << pitch;
            EXPECT_NEAR(back.y, pitch, 1e-3) << yaw << " " << pitch;
        }
    // The contract's compass: yaw 0 north (-Z), 90 east (+X).
    EXPECT_NEAR(yaw_pitch_direction(0, 0).z, -1.0, 1e-12);
    EXPECT_NEAR(yaw_pitch_direction(90, 0).x, 1.0, 1e-12);
}

TEST(LookupModesTest, CameraToWorldLooksAtTheTarget) {
    for (glm::vec3 target : {glm::vec3(3, 1, -2), glm::vec3(0, 9, 0), glm::vec3(0, -9, 0)}) {
        CameraView v;
        v.eye_m = {0, 1, 0};
        v.target_m = target;
        const glm::mat4 world = camera_to_world(v);
        const glm::vec3 forward = -glm::vec3(world[2]);
        EXPECT_NEAR(glm::dot(forward, glm::normalize(target - v.eye_m)), 1.0f, 1e-5f);
        EXPECT_NEAR(glm::length(glm::vec3(world[3]) - v.eye_m), 0.0f, 1e-5f);
    }
    // Straight up and down use the cube faces' up (+Z up, -Z down): no NaNs.
    CameraView up;
    up.eye_m = {0, 0, 0};
    up.target_m = {0, 1, 0};
    EXPECT_NEAR(camera_to_world(up)[1].z, 1.0f, 1e-5f);
}

TEST(LookupModesTest, SamplersInterpolateAndClamp) {
    Image im(4, 2, 3);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 4; ++x)
            for (int c = 0; c < 3; ++c) im.at(x, y, c) = float(10 * y + x + c);
    // At a texel centre, that texel; halfway between two, their mean.
    EXPECT_FLOAT_EQ(sample_bilinear(im, {1.5f, 0.5f}, {0, 0}, {3, 1}).x, 1.0f);
    EXPECT_FLOAT_EQ(sample_bilinear(im, {2.0f, 1.0f}, {0, 0}, {3, 1}).x, 6.5f);
    // Beyond the rectangle's edge, the edge texel: clamp, not wrap.
    EXPECT_FLOAT_EQ(sample_bilinear(im, {0.1f, 0.5f}, {0, 0}, {3, 1}).x, 0.0f);
    EXPECT_FLOAT_EQ(sample_bilinear(im, {2.0f, 0.5f}, {0, 0}, {1, 1}).x, 1.0f);
    // Atlas: texel (x, y) at uv ((x+0.5)/W, (y+0.5)/H), row 0 at the top.
    EXPECT_FLOAT_EQ(atlas_sample(im, {2.5f / 4, 1.5f / 2}).y, 13.0f);
}

TEST(LookupModesTest, CubemapSampleStaysInItsFace) {
    const int n = 4;
    Image strip(n, 6 * n, 3);
    for (int y = 0; y < 6 * n; ++y)
        for (int x = 0; x < n; ++x)
            for (int c = 0; c < 3; ++c) strip.at(x, y, c) = float(y / n);
    for (int face = 0; face < kCubeFaces; ++face) {
        // The face's corner pixel, and a direction just inside its corner.
        const glm::vec3 corner(cube_face_direction(face, -0.45, n - 0.55, n));
        EXPECT_FLOAT_EQ(cubemap_sample(strip, corner).x, float(face)) << face;
    }
}

Pack pack_of(const std::string& mode, int w, int h) {
    Pack p;
    p.mode = mode;
    p.width = w;
    p.height = h;
    p.camera = "Camera";
    p.sky = Image(w, h, 3, 2.0f);
    p.mean = Image(w, h, 3, 1.0f);
    return p;
}

TEST(LookupModesTest, AtlasCompositeIsAlbedoTimesLightAndNothingUncovered) {
    const Pack pack = pack_of("atlas", 4, 4);
    FrameInputs in;
    in.sky_scale = 0.5f;
    in.terms = kLayerSky | kLayerIndirect;
    std::vector<AtlasFragment> f(2);
    f[0].covered = true;
    f[0].uv1 = {0.3f, 0.6f};
    f[0].albedo = {0.5f, 0.25f, 1.0f};
    const Image out = composite_atlas(pack, Image(2, 1, 3, 0.0f), in, f);
    // albedo x (s 2 + 1) = albedo x 2.
    EXPECT_FLOAT_EQ(out.at(0, 0, 0), 1.0f);
    EXPECT_FLOAT_EQ(out.at(0, 0, 1), 0.5f);
    EXPECT_FLOAT_EQ(out.at(1, 0, 2), 0.0f);
    EXPECT_TRUE(has(error_of([&] {
                        composite_cubemap(pack, Image(1, 1, 3), in, {{1, 0, 0}});
                    }),
                    "mode is atlas"));
}

TEST(LookupModesTest, AtlasBackgroundIsTheSkyEnvironmentTimesTheSkyScaleWhereNothingIsCovered) {
    Pack pack = pack_of("atlas", 4, 4);
    const int n = 2;
    Image strip(n, kCubeFaces * n, 3, 0.0f);
    for (int y = 0; y < strip.height; ++y)
        for (int x = 0; x < n; ++x)
            for (int c = 0; c < 3; ++c) strip.at(x, y, c) = float(1 + y * n + x) + 0.1f * float(c);
    pack.sky_environment = strip;
    FrameInputs in;
    in.sky_scale = 0.5f;
    in.terms = kLayerSky | kLayerIndirect;
    std::vector<AtlasFragment> f(3);
    // Texel (1, 0) of face 4 (+Z): its centre's direction, unnormalised (the
    // compositor normalises), so the bilinear lookup is that texel alone.
    f[0].view_direction = glm::vec3(3.0 * cube_face_direction(4, 1, 0, n));
    f[1] = f[0];
    f[1].covered = true;  // a surface there: its own light, not the background
    f[2] = f[0];
    const Image direct(3, 1, 3, 0.0f);
    const Image out = composite_atlas(pack, direct, in, f);
    const float texel = strip.at(1, 4 * n + 0, 1);
    EXPECT_FLOAT_EQ(out.at(0, 0, 1), 0.5f * texel);
    EXPECT_FLOAT_EQ(out.at(1, 0, 1), 2.0f);  // albedo 1 x (s 2 + 1), as above
    // Without the sky term, or without an environment, nothing where nothing is covered.
    in.terms = kLayerIndirect;
    EXPECT_FLOAT_EQ(composite_atlas(pack, direct, in, f).at(2, 0, 1), 0.0f);
    in.terms = kLayerSky;
    pack.sky_environment = Image(2, 2 * kCubeFaces + 1, 3);
    EXPECT_TRUE(has(error_of([&] { composite_atlas(pack, direct, in, f); }),
                    "the sky environment is 2x13 with 3 channels, not an RGB cubemap strip"));
    pack.sky_environment.reset();
    EXPECT_FLOAT_EQ(composite_atlas(pack, direct, in, f).at(2, 0, 1), 0.0f);
}

GltfCamera named_camera() {
    GltfCamera c;
    c.name = "Camera";
    c.yfov_radians = 0.8f;
    c.world = glm::translate(glm::mat4(1.0f), glm::vec3(1, 2, 3));
    return c;
}

TEST(LookupModesTest, ViewRulesPerMode) {
    const GltfCamera cam = named_camera();
    const CameraView own = view_of_camera(cam);
    CameraView turned = own;
    turned.target_m = own.eye_m + glm::vec3(1, 0, 0);
    CameraView moved = turned;
    moved.eye_m += glm::vec3(0, 0, 2);
    for (const CameraView& v : {own, turned, moved}) check_view_for_mode("atlas", cam, v);
    check_view_for_mode("cubemap", cam, turned);
    check_view_for_mode("screen", cam, own);
    EXPECT_TRUE(has(error_of([&] { check_view_for_mode("cubemap", cam, moved); }),
                    "may turn there but not move; the eye 1,2,5 is 2"));
    EXPECT_TRUE(has(error_of([&] { check_view_for_mode("screen", cam, turned); }),
                    "holds renders of camera 'Camera' and draws only that view"));
    CameraView wide = turned;
    wide.yfov_deg = 180;
    EXPECT_TRUE(has(error_of([&] { check_view_for_mode("atlas", cam, wide); }),
                    "expected more than 0 and less than 180"));
    CameraView nowhere = own;
    nowhere.target_m = nowhere.eye_m;
    EXPECT_TRUE(has(error_of([&] { check_view_for_mode("atlas", cam, nowhere); }),
                    "no direction to look in"));
}

TEST(LookupModesTest, AtlasSceneNeedsTexcoord1) {
    GltfScene scene;
    GltfMesh with, without;
    with.name = "Floor";
    with.positions.assign(3, glm::vec3(0));
    with.uv1.assign(3, glm::vec2(0));
    without.name = "Statue";
    without.positions.assign(3, glm::vec3(0));
    scene.meshes = {with, without};
    check_scene_for_mode("screen", scene, "hall.glb");
    EXPECT_TRUE(has(error_of([&] { check_scene_for_mode("atlas", scene, "hall.glb"); }),
                    "hall.glb: mesh 'Statue' has no TEXCOORD_1"));
}

TEST(LookupModesTest, LookupAndSizePerMode) {
    EXPECT_EQ(lookup_for_pack(pack_of("cubemap", 8, 48), IndirectLookup::ScreenPca),
              IndirectLookup::Cubemap);
    EXPECT_EQ(lookup_for_pack(pack_of("atlas", 8, 8), IndirectLookup::ScreenPca),
              IndirectLookup::Atlas);
    EXPECT_EQ(lookup_for_pack(pack_of("screen", 8, 6), IndirectLookup::ScreenTwoFrame),
              IndirectLookup::ScreenTwoFrame);
    EXPECT_TRUE(has(
        error_of([] { lookup_for_pack(pack_of("atlas", 8, 8), IndirectLookup::ScreenTwoFrame); }),
        "needs a screen-mode pack"));
    EXPECT_EQ(default_output_size(pack_of("cubemap", 8, 48)).height, 8);
    EXPECT_EQ(default_output_size(pack_of("screen", 8, 6)).height, 6);
    EXPECT_TRUE(mode_allows_any_aspect("atlas"));
    EXPECT_FALSE(mode_allows_any_aspect("screen"));
}

// The one rule render's --size and Renderer::set_output_size() both apply.
TEST(LookupModesTest, OutputSizeKeepsAScreenPacksAspectWithinOnePercent) {
    EXPECT_EQ(output_size_problem("screen", 200, 150, 400, 300), "");
    EXPECT_EQ(output_size_problem("screen", 200, 150, 401, 300), "");  // 0.25 % off
    EXPECT_EQ(output_size_problem("screen", 200, 150, 640, 360),
              "640x360 does not keep the pack's aspect (200x150): screen-mode images are "
              "renders of its camera at that shape");
    EXPECT_EQ(output_size_problem("cubemap", 32, 192, 640, 360), "");
    EXPECT_EQ(output_size_problem("atlas", 64, 64, 1280, 720), "");
    for (const auto& [w, h] : {std::pair{0, 10}, std::pair{10, -1}, std::pair{16385, 10}})
        EXPECT_TRUE(has(output_size_problem("atlas", 64, 64, w, h),
                        "is not between 1x1 and 16384x16384"))
            << w << "x" << h;
}

// Every window, down to 1 x 1, gets a frame the renderer accepts, shown
// inside the window: the viewer quit with "does not keep the pack's aspect"
// once a screen pack's window was a few dozen pixels small or thin.
TEST(LookupModesTest, EveryViewerWindowGetsAFrameTheRendererTakes) {
    for (const char* mode : {"screen", "cubemap", "atlas"})
        for (int w = 1; w <= 120; ++w)
            for (int h = 1; h <= 120; ++h) {
                const ViewerSizes s = viewer_sizes(mode, 32, 24, w, h);
                ASSERT_EQ(output_size_problem(mode, 32, 24, s.render_width, s.render_height), "")
                    << mode << " " << w << "x" << h;
                ASSERT_LE(s.display_width, w) << mode << " " << w << "x" << h;
                ASSERT_LE(s.display_height, h) << mode << " " << w << "x" << h;
                ASSERT_GE(s.display_width, 1);
                ASSERT_GE(s.display_height, 1);
            }
    // A window large enough renders at what it shows, at the pack's aspect.
    const ViewerSizes wide = viewer_sizes("screen", 32, 24, 1280, 600);
    EXPECT_EQ(wide.display_width, 800);
    EXPECT_EQ(wide.display_height, 600);
    EXPECT_EQ(wide.render_width, 800);
    EXPECT_EQ(wide.render_height, 600);
    const ViewerSizes tiny = viewer_sizes("screen", 32, 24, 30, 600);
    EXPECT_EQ(tiny.display_width, 30);
    EXPECT_EQ(tiny.display_height, 23);  // 22.5, not within 1 % of 4:3 ...
    EXPECT_EQ(tiny.render_width, 32);    // ... so rendered at the pack's size
    EXPECT_EQ(tiny.render_height, 24);
    const ViewerSizes cube = viewer_sizes("cubemap", 8, 48, 1000, 20);
    EXPECT_EQ(cube.render_width, 1000);
    EXPECT_EQ(cube.render_height, 20);
}

}  // namespace
}  // namespace sunlapse
