// The GL renderer against the CPU compositor and against analytic light
// (headless EGL; Mesa llvmpipe on CPU machines).
#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <memory>
#include <random>

#include "gl_fixture.h"
#include "sunlapse/compositor.h"
#include "sunlapse/error.h"
#include "sunlapse/gl_context.h"
#include "sunlapse/reconstruct.h"
#include "sunlapse/renderer.h"
#include "sunlapse/tonemap.h"
#include "test_support.h"

namespace sunlapse {
namespace {

constexpr float kPi = 3.14159265358979f;

class RendererGLTest : public test::HeadlessGlTest {};

// A quad in the plane y = height, from (x0, z0) to (x1, z1), facing up.
GltfMesh quad(float x0, float z0, float x1, float z1, float height, int material) {
    GltfMesh m;
    m.positions = {{x0, height, z0}, {x1, height, z0}, {x1, height, z1}, {x0, height, z1}};
    m.normals.assign(4, glm::vec3(0, 1, 0));
    m.uv0 = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    m.indices = {0, 2, 1, 0, 3, 2};
    m.material = material;
    return m;
}

// An axis-aligned box, six outward faces.
GltfMesh box(glm::vec3 lo, glm::vec3 hi, int material) {
    GltfMesh m;
    m.material = material;
    auto face = [&](glm::vec3 n, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
        const unsigned base = unsigned(m.positions.size());
        for (const glm::vec3& p : {a, b, c, d}) {
            m.positions.push_back(p);
            m.normals.push_back(n);
            m.uv0.push_back({0, 0});
        }
        for (unsigned i : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(base + i);
    };
    face({0, 1, 0}, {lo.x, hi.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z});
    face({0, -1, 0}, {lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, lo.y, hi.z},
         {lo.x, lo.y, hi.z});
    face({1, 0, 0}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, hi.y, hi.z}, {hi.x, lo.y, hi.z});
    face({-1, 0, 0}, {lo.x, lo.y, lo.z}, {lo.x, hi.y, lo.z}, {lo.x, hi.y, hi.z},
         {lo.x, lo.y, hi.z});
    face({0, 0, 1}, {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z});
    face({0, 0, -1}, {lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z},
         {lo.x, hi.y, lo.z});
    return m;
}

// A camera 10 m above the origin looking straight down, north (-Z) up in the image.
GltfCamera top_camera(float yfov = 0.9f) {
    GltfCamera c;
    c.name = "Camera";
    c.yfov_radians = yfov;
    c.world = glm::translate(glm::mat4(1.0f), glm::vec3(0, 10, 0)) *
              glm::rotate(glm::mat4(1.0f), -kPi / 2, glm::vec3(1, 0, 0));
    return c;
}

// The pixel (column, row from the top) where a world point lands, from the
// standard GL projection: an independent check of the renderer's camera.
glm::ivec2 pixel_of(const GltfCamera& cam, int w, int h, glm::vec3 world) {
    const glm::mat4 vp = glm::perspective(cam.yfov_radians, float(w) / float(h), 0.1f, 100.0f) *
                         glm::inverse(cam.world);
    const glm::vec4 clip = vp * glm::vec4(world, 1.0f);
    const glm::vec2 ndc = glm::vec2(clip) / clip.w;
    return {int((ndc.x * 0.5f + 0.5f) * float(w)), int((0.5f - 0.5f * ndc.y) * float(h))};
}

Image random_image(int w, int h, std::mt19937& rng, float lo, float hi) {
    std::uniform_real_distribution<float> u(lo, hi);
    Image im(w, h, 3);
    for (float& v : im.pixels) v = u(rng);
    round_to_half(im);  // the pack stores half floats
    return im;
}

// A pack of K random components (half-rounded, as read_pack returns them),
// a mean, a sky and three keyframes at 600, 660 and 780.
Pack random_pack(int w, int h, int K, unsigned seed) {
    std::mt19937 rng(seed);
    Pack p;
    p.width = w;
    p.height = h;
    p.camera = "Camera";
    p.keyframe_minutes = {600, 660, 780};
    std::uniform_real_distribution<float> c(-1.0f, 1.0f);
    for (int i = 0; i < K * 3; ++i) p.coefficients.push_back(c(rng));
    p.variance.assign(3, 1.0f);
    for (int k = 0; k < K; ++k) p.basis.push_back(random_image(w, h, rng, -0.5f, 0.5f));
    p.mean = random_image(w, h, rng, 0.0f, 1.0f);
    p.sky = random_image(w, h, rng, 0.0f, 2.0f);
    for (int m : {600, 660, 720, 780}) {
        PackSunSample s;
        s.minute = m;
        s.direction = glm::normalize(glm::vec3(0.5f, 1.0f, 0.2f * float(m - 690) / 90.0f));
        s.irradiance = glm::vec3(900, 850, 800);
        s.sky_scale = 0.5f + float(m - 600) / 360.0f;
        p.sun.push_back(s);
    }
    return p;
}

GltfScene floor_scene(glm::vec4 albedo) {
    GltfScene s;
    GltfMaterial mat;
    mat.base_color = albedo;
    s.materials.push_back(mat);
    s.meshes.push_back(quad(-8, -8, 8, 8, 0, 0));
    s.cameras.push_back(top_camera());
    return s;
}

// The added-object tests: a 1 m box whose origin is its bottom's centre, put
// at `position`, and a light grey floor under a 1024^2 shadow map.
DynamicObject box_object(glm::vec3 position) {
    DynamicObject object;
    object.scene.materials.push_back({});
    object.scene.meshes.push_back(box({-0.5f, 0, -0.5f}, {0.5f, 1, 0.5f}, 0));
    object.position_m = position;
    object.scale = 1.0f;
    return object;
}
Renderer floor_with_shadows(const Pack& pack, const GltfCamera& camera) {
    RendererSettings settings;
    settings.shadow_map_size = 1024;
    return Renderer(pack, floor_scene({0.8f, 0.8f, 0.8f, 1}), camera, settings);
}

struct Stats {
    double max = 0, mean = 0;
};
Stats abs_diff(const Image& a, const Image& b) {
    Stats s;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) {
        const double d = std::abs(double(a.pixels[i]) - double(b.pixels[i]));
        s.max = std::max(s.max, d);
        s.mean += d;
    }
    s.mean /= double(a.pixels.size());
    return s;
}

TEST_F(RendererGLTest, ContextIsOpenGL45Core) {
    EXPECT_GE(context()->info().major * 10 + context()->info().minor, 45)
        << context()->info().gl_version;
    EXPECT_FALSE(context()->info().gl_renderer.empty());
}

// The GLSL compiler's std140 offsets are the C++ structs' (uniforms.h).
TEST_F(RendererGLTest, UniformBlocksMatchTheCppStructs) {
    const std::string source = "#version 450 core\n" + gl::shader_text("scene_common.glsl") +
                               IndirectLight::glsl_include() +
                               "out vec4 o;\nvoid main() { o = vec4(sunlapse_indirect(vec2(0.5)), "
                               "view_projection[0][0] + frame_pad0 + float(draw_pad1) + "
                               "base_color.r); }\n";
    GLuint fs = glCreateShader(GL_FRAGMENT_SHADER);
    const char* ptr = source.c_str();
    glShaderSource(fs, 1, &ptr, nullptr);
    glCompileShader(fs);
    GLint ok = 0;
    glGetShaderiv(fs, GL_COMPILE_STATUS, &ok);
    ASSERT_TRUE(ok);
    GLuint prog = glCreateProgram();
    glAttachShader(prog, fs);
    glProgramParameteri(prog, GL_PROGRAM_SEPARABLE, GL_TRUE);
    glLinkProgram(prog);
    glGetProgramiv(prog, GL_LINK_STATUS, &ok);
    ASSERT_TRUE(ok);
    auto offset_of = [&](const char* name) {
        const GLuint index = glGetProgramResourceIndex(prog, GL_UNIFORM, name);
        EXPECT_NE(index, GL_INVALID_INDEX) << name;
        const GLenum prop = GL_OFFSET;
        GLint offset = -1;
        glGetProgramResourceiv(prog, GL_UNIFORM, index, 1, &prop, 1, nullptr, &offset);
        return std::size_t(offset);
    };
    auto block_size = [&](const char* name) {
        const GLuint index = glGetProgramResourceIndex(prog, GL_UNIFORM_BLOCK, name);
        const GLenum prop = GL_BUFFER_DATA_SIZE;
        GLint size = -1;
        glGetProgramResourceiv(prog, GL_UNIFORM_BLOCK, index, 1, &prop, 1, nullptr, &size);
        return std::size_t(size);
    };
    EXPECT_EQ(offset_of("sunlapse_layer_count"), offsetof(SunlapseIndirectUniforms, layer_count));
    EXPECT_EQ(offset_of("sunlapse_frame_b"), offsetof(SunlapseIndirectUniforms, frame_b));
    EXPECT_EQ(offset_of("sunlapse_sky_scale"), offsetof(SunlapseIndirectUniforms, sky_scale));
    EXPECT_EQ(offset_of("sunlapse_frame_alpha"), offsetof(SunlapseIndirectUniforms, frame_alpha));
    EXPECT_EQ(offset_of("sunlapse_packed_layers"),
              offsetof(SunlapseIndirectUniforms, packed_layers));
    EXPECT_EQ(offset_of("sunlapse_bilinear"), offsetof(SunlapseIndirectUniforms, bilinear));
    EXPECT_EQ(block_size("SunlapseIndirect"), sizeof(SunlapseIndirectUniforms));
    EXPECT_EQ(offset_of("light_view_projection"),
              offsetof(SceneFrameUniforms, light_view_projection));
    EXPECT_EQ(offset_of("light_normal_matrix"), offsetof(SceneFrameUniforms, light_normal_matrix));
    EXPECT_EQ(offset_of("sun_irradiance"), offsetof(SceneFrameUniforms, sun_irradiance));
    EXPECT_EQ(offset_of("viewport"), offsetof(SceneFrameUniforms, viewport));
    EXPECT_EQ(offset_of("shadow_size_texels"), offsetof(SceneFrameUniforms, shadow_size_texels));
    EXPECT_EQ(offset_of("sun_tan_half_angle"), offsetof(SceneFrameUniforms, sun_tan_half_angle));
    EXPECT_EQ(offset_of("shadow_filter"), offsetof(SceneFrameUniforms, shadow_filter));
    EXPECT_EQ(offset_of("terms"), offsetof(SceneFrameUniforms, terms));
    EXPECT_EQ(offset_of("shadow_bias_texels"), offsetof(SceneFrameUniforms, shadow_bias_texels));
    EXPECT_EQ(offset_of("exposure"), offsetof(SceneFrameUniforms, exposure));
    EXPECT_EQ(offset_of("specular_exponent"), offsetof(SceneFrameUniforms, specular_exponent));
    EXPECT_EQ(block_size("SceneFrame"), sizeof(SceneFrameUniforms));
    EXPECT_EQ(offset_of("has_albedo_texture"), offsetof(DrawUniforms, has_albedo_texture));
    EXPECT_EQ(offset_of("dynamic_object"), offsetof(DrawUniforms, dynamic_object));
    EXPECT_EQ(block_size("Draw"), sizeof(DrawUniforms));
    glDeleteProgram(prog);
    glDeleteShader(fs);
}

// GPU and CPU compositors on the same inputs: the GPU's own direct light,
// the same half-float basis, weights, sky scale.
TEST_F(RendererGLTest, GpuCompositeMatchesCpuCompositor) {
    const int w = 48, h = 32;
    const Pack pack = random_pack(w, h, 5, 7);
    // A floor smaller than the view, so the background pass is checked too.
    GltfScene scene;
    scene.materials.push_back({});
    scene.materials[0].base_color = {0.7f, 0.6f, 0.5f, 1.0f};
    scene.meshes.push_back(quad(-3, -2, 3, 2, 0, 0));
    scene.meshes.push_back(box({-0.5f, 0, -0.5f}, {0.5f, 1, 0.5f}, 0));
    Renderer renderer(pack, scene, top_camera());
    for (double minute : {630.0, 700.0, 780.0}) {
        FrameInputs in = frame_inputs_at(pack, minute, kLayerDirect);
        renderer.render(in);
        const Image direct = renderer.read_linear();
        in.terms = kLayerAll;
        renderer.render(in);
        const Image gpu = renderer.read_linear();
        const Image cpu = composite(pack, direct, in);
        const Stats d = abs_diff(gpu, cpu);
        // Both sum the same half-exact values in float32; only the order of
        // the 7 additions differs (and fused multiply-adds): a few ulp of
        // values below ~8, i.e. < 1e-5. 1e-4 leaves room, and one texel of
        // wrong lookup would be off by ~0.1 (the basis spread), so it fails.
        EXPECT_LT(d.max, 1e-4) << "minute " << minute;
        EXPECT_LT(d.mean, 1e-5) << "minute " << minute;
    }
}

// A white-ish Lambert floor under a sun at 40 degrees: E/pi * albedo * cos(theta).
TEST_F(RendererGLTest, DirectLightOfAPlaneIsLambert) {
    const int w = 40, h = 30;
    Pack pack = random_pack(w, h, 1, 3);
    const glm::vec4 albedo(0.8f, 0.5f, 0.2f, 1.0f);
    Renderer renderer(pack, floor_scene(albedo), top_camera(0.6f));
    FrameInputs in;
    in.weights = {0.0f};
    in.terms = kLayerDirect;
    const float elevation = glm::radians(40.0f);
    in.sun_direction = {std::cos(elevation), std::sin(elevation), 0.0f};
    in.sun_irradiance = {1000, 900, 800};
    renderer.render(in);
    const Image img = renderer.read_linear();
    const glm::vec3 expected = in.sun_irradiance / kPi * glm::vec3(albedo) * std::sin(elevation);
    double max_rel = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                max_rel = std::max(max_rel, std::abs(img.at(x, y, c) / expected[c] - 1.0));
    // Float shading of a constant: ~1e-6; any self-shadowing (acne) or a
    // missing 1/pi would be far beyond 1e-3.
    EXPECT_LT(max_rel, 1e-3);
}

// A plane under a low sun is a receiver sloped steeply in the sun's depth.
// PCSS compares each of its taps against the receiver's plane at the tap
// (receiver plane depth bias); a wrong slope there would shadow the plane
// with itself. Nothing occludes it, so every pixel must be Lambert.
TEST_F(RendererGLTest, APlaneUnderALowSunDoesNotShadowItself) {
    const int w = 40, h = 30;
    Pack pack = random_pack(w, h, 1, 3);
    for (float degrees : {20.0f, 8.0f}) {
        Renderer renderer(pack, floor_scene({0.8f, 0.8f, 0.8f, 1.0f}), top_camera(0.6f));
        FrameInputs in;
        in.weights = {0.0f};
        in.terms = kLayerDirect;
        const float elevation = glm::radians(degrees);
        in.sun_direction = {std::cos(elevation), std::sin(elevation), 0.0f};
        in.sun_irradiance = {1000, 1000, 1000};
        renderer.render(in);
        const Image img = renderer.read_linear();
        const float expected = 1000.0f / kPi * 0.8f * std::sin(elevation);
        float darkest = expected;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) darkest = std::min(darkest, img.at(x, y, 0));
        // Float shading of a constant, ~1e-6; one tap of 37 in shadow is 2.7e-2.
        EXPECT_GT(darkest, (1.0f - 1e-3f) * expected) << degrees << " degrees";
    }
}

// The fraction of the sun's disc (angular radius rho) below elevation alpha,
// for a disc centred at elevation e: the straight edge's visibility.
double disc_fraction_below(double alpha, double e, double rho) {
    const double d = std::clamp((alpha - e) / rho, -1.0, 1.0);
    return (d * std::sqrt(1.0 - d * d) + std::asin(d) + 0.5 * kPi) / kPi;
}

// A plate's straight edge 4 m above the floor, the sun at 45 degrees across
// it: the penumbra on the floor is the sun disc's own profile, ~7 cm wide.
// Under that sun the floor is sloped in the sun's depth, one texel of depth
// per texel across, and the penumbra's filter is ~5 texels wide: compared
// against the centre's depth, the floor's own taps towards the sun count as
// occluders, unless each tap compares against the receiver's plane there.
TEST_F(RendererGLTest, PenumbraOfAStraightEdgeIsTheSunDiscsProfile) {
    const int w = 96, h = 24;
    Pack pack = random_pack(w, h, 1, 6);
    GltfScene scene = floor_scene({0.8f, 0.8f, 0.8f, 1.0f});
    const float height = 4.0f;
    scene.meshes.push_back(box({-8.0f, height, -8.0f}, {0.0f, height + 0.1f, 8.0f}, 0));
    const float elevation = glm::radians(45.0f);
    const float edge_x = -height / std::tan(elevation);  // the shadow edge on the floor
    GltfCamera cam;  // 1 m above the shadow edge, looking down, 4 mm a pixel
    cam.name = "Camera";
    cam.yfov_radians = 2.0f * std::atan(0.5f * 0.004f * float(h));
    cam.world = glm::translate(glm::mat4(1.0f), glm::vec3(edge_x, 1.0f, 0.0f)) *
                glm::rotate(glm::mat4(1.0f), -kPi / 2, glm::vec3(1, 0, 0));
    RendererSettings settings;  // PCSS, the default
    Renderer renderer(pack, scene, cam, settings);
    FrameInputs in;
    in.weights = {0.0f};
    in.terms = kLayerDirect;
    in.sun_direction = {std::cos(elevation), std::sin(elevation), 0.0f};
    in.sun_irradiance = {1000, 1000, 1000};
    renderer.render(in);
    const Image img = renderer.read_linear();
    const double lit = 1000.0 / kPi * 0.8 * std::sin(elevation);
    const double rho = glm::radians(0.5 * settings.sun_angular_diameter_deg);
    double worst = 0;
    int in_penumbra = 0;
    for (int x = 0; x < w; ++x) {
        // The pixel centre's floor position along x (the camera looks down,
        // image x = world x).
        const double world_x = edge_x + (double(x) + 0.5 - 0.5 * w) * 0.004;
        const double alpha = std::atan2(double(height), 0.0 - world_x);  // the edge seen from there
        const double expected = disc_fraction_below(alpha, elevation, rho);
        const double got = img.at(x, h / 2, 0) / lit;
        if (expected > 0.05 && expected < 0.95) ++in_penumbra;
        worst = std::max(worst, std::abs(got - expected));
    }
    // The penumbra covers ~17 pixels; the check means nothing without it.
    EXPECT_GT(in_penumbra, 10);
    // Measured 0.027 of the sun: the shadow map's texel (~1 cm here) against
    // a ~7 cm penumbra, 37 bilinear taps. The square kernel compared at the
    // centre's depth was 0.11 off; 0.05 lies between with room for drivers.
    EXPECT_LT(worst, 0.05);
}

// The scene's direct light alone under a sun straight overhead (1000 W/m^2
// white), seen by the top camera: an albedo's Lambert radiance is 1000 / pi
// times it.
Image direct_light_from_overhead(const Pack& pack, const GltfScene& scene) {
    Renderer renderer(pack, scene, top_camera(0.6f));
    FrameInputs in;
    in.weights = {0.0f};
    in.terms = kLayerDirect;
    in.sun_direction = {0, 1, 0};
    in.sun_irradiance = {1000, 1000, 1000};
    renderer.render(in);
    return renderer.read_linear();
}

// Base colour textures are sRGB-encoded; the renderer decodes them.
TEST_F(RendererGLTest, AlbedoTextureIsSrgbDecoded) {
    const int w = 32, h = 24;
    Pack pack = random_pack(w, h, 1, 4);
    GltfScene scene = floor_scene({1.0f, 1.0f, 0.5f, 1.0f});
    Image tex(4, 4, 3, 128.0f / 255.0f);
    scene.textures.push_back(tex);
    scene.materials[0].base_color_texture = 0;
    const Image img = direct_light_from_overhead(pack, scene);
    const double v = 128.0 / 255.0;
    const double decoded = std::pow((v + 0.055) / 1.055, 2.4);  // the sRGB curve
    // GL decodes 8-bit sRGB to within 0.6 of an 8-bit step; relative to 0.216,
    // 0.5 %. No decoding at all would be 0.502, 130 % off.
    EXPECT_NEAR(img.at(w / 2, h / 2, 0), 1000.0 / kPi * decoded, 1000.0 / kPi * decoded * 5e-3);
    EXPECT_NEAR(img.at(w / 2, h / 2, 2), 0.5 * 1000.0 / kPi * decoded,
                0.5 * 1000.0 / kPi * decoded * 5e-3);
}

// A texture sampled with TEXCOORD_1 (glTF's texCoord 1) is sampled there:
// the floor's two UV sets point at a texture's black and white halves.
TEST_F(RendererGLTest, AlbedoTextureIsSampledWithItsOwnUvSet) {
    const int w = 32, h = 24;
    Pack pack = random_pack(w, h, 1, 4);
    Image tex(2, 1, 3, 0.0f);
    for (int c = 0; c < 3; ++c) tex.at(1, 0, c) = 1.0f;  // left black, right white
    for (const int set : {0, 1}) {
        SCOPED_TRACE("TEXCOORD_" + std::to_string(set));
        GltfScene scene = floor_scene({1.0f, 1.0f, 1.0f, 1.0f});
        scene.textures.push_back(tex);
        scene.materials[0].base_color_texture = 0;
        scene.materials[0].base_color_texcoord = set;
        for (GltfMesh& m : scene.meshes) {
            m.uv0.assign(m.positions.size(), glm::vec2(0.25f, 0.5f));  // the black texel's centre
            m.uv1.assign(m.positions.size(), glm::vec2(0.75f, 0.5f));  // the white one's
        }
        const Image img = direct_light_from_overhead(pack, scene);
        // At a texel's centre bilinear filtering gives that texel alone:
        // 0 or the full Lambert 1000 / pi, to a half-float's precision.
        const double expected = set == 1 ? 1000.0 / kPi : 0.0;
        EXPECT_NEAR(img.at(w / 2, h / 2, 0), expected, 1000.0 / kPi * 1e-2);
    }
}

// A box floating over the floor shadows it where the sun's ray says.
TEST_F(RendererGLTest, OccluderCastsShadowWhereTheSunSays) {
    const int w = 64, h = 48;
    Pack pack = random_pack(w, h, 1, 5);
    GltfScene scene = floor_scene({0.8f, 0.8f, 0.8f, 1.0f});
    scene.meshes.push_back(box({-0.5f, 1.0f, -0.5f}, {0.5f, 2.0f, 0.5f}, 0));
    const GltfCamera cam = top_camera();
    for (ShadowFilter filter : {ShadowFilter::Hardware, ShadowFilter::Pcf, ShadowFilter::Pcss}) {
        RendererSettings settings;
        settings.shadow_map_size = 1024;
        settings.shadow_filter = filter;
        Renderer renderer(pack, scene, cam, settings);
        FrameInputs in;
        in.weights = {0.0f};
        in.terms = kLayerDirect;
        in.sun_direction = glm::normalize(glm::vec3(1, 1, 0));  // 45 degrees from +X
        in.sun_irradiance = {1000, 1000, 1000};
        renderer.render(in);
        const Image img = renderer.read_linear();
        const float lit = 1000.0f / kPi * 0.8f * std::sqrt(0.5f);
        // The box spans heights 1..2, so its shadow falls 1..2 m towards -X:
        // x in [-2.5, -0.5], z in [-0.5, 0.5]; its centre is (-1.5, 0, 0).
        const glm::ivec2 shadow = pixel_of(cam, w, h, {-1.5f, 0, 0});
        const glm::ivec2 beside = pixel_of(cam, w, h, {-1.5f, 0, 2.0f});
        const glm::ivec2 sunward = pixel_of(cam, w, h, {2.0f, 0, 0});
        // Deep inside the umbra (~0.5 m from its edges, far more than the
        // penumbra of a 0.53 degree sun, 9 mm per metre) nothing arrives:
        // every tap of every filter is occluded, so the value is 0, and 1 %
        // of the lit floor tells a shadow from a leak with room to spare.
        EXPECT_LT(img.at(shadow.x, shadow.y, 0), 0.01f * lit) << int(filter);
        EXPECT_NEAR(img.at(beside.x, beside.y, 0), lit, 1e-3f * lit) << int(filter);
        EXPECT_NEAR(img.at(sunward.x, sunward.y, 0), lit, 1e-3f * lit) << int(filter);
    }
}

// --only: each term alone is what the equation says, and they add up.
TEST_F(RendererGLTest, TermsToggleIndependently) {
    const int w = 32, h = 24;
    const Pack pack = random_pack(w, h, 3, 11);
    Renderer renderer(pack, floor_scene({0.5f, 0.5f, 0.5f, 1}), top_camera(0.6f));
    FrameInputs in = frame_inputs_at(pack, 640.0);
    Image parts[3];
    const int bits[3] = {kLayerDirect, kLayerIndirect, kLayerSky};
    for (int i = 0; i < 3; ++i) {
        in.terms = bits[i];
        renderer.render(in);
        parts[i] = renderer.read_linear();
    }
    in.terms = kLayerAll;
    renderer.render(in);
    const Image all = renderer.read_linear();
    Image sum(w, h, 3);
    for (std::size_t i = 0; i < sum.pixels.size(); ++i)
        sum.pixels[i] = parts[0].pixels[i] + parts[1].pixels[i] + parts[2].pixels[i];
    // Three float additions in another order: well under 1e-4 at values < 400.
    EXPECT_LT(abs_diff(all, sum).max, 1e-3);
    // Sky alone is s(t) times the sky image, exactly as on the CPU.
    Image sky = pack.sky;
    for (float& v : sky.pixels) v *= in.sky_scale;
    EXPECT_LT(abs_diff(parts[2], sky).max, 1e-5);
    // Indirect alone is the clamped reconstruction.
    EXPECT_LT(abs_diff(parts[1], indirect_from_weights(pack, in.weights)).max, 1e-5);
    // Direct alone has no sky or indirect in it: the unshadowed floor is
    // Lambert's E / pi x albedo 0.5 x cos at every pixel (1e-3 relative, as
    // DirectLightOfAPlaneIsLambert: float shading of a constant).
    const float lambert = in.sun_irradiance.r / kPi * 0.5f * in.sun_direction.y;
    ASSERT_GT(lambert, 1.0f) << "the sun must be up at 10:40";
    EXPECT_NEAR(parts[0].at(3, 3, 0), lambert, 1e-3f * lambert);
    EXPECT_NEAR(parts[0].at(w - 4, h - 4, 0), lambert, 1e-3f * lambert);
}

// The paper's path (two full frames) gives the same indirect light as ours
// where PCA keeps every component: both are the linear interpolation of the
// keyframes' reconstructions.
TEST_F(RendererGLTest, TwoFramePathInterpolatesKeyframes) {
    const int w = 32, h = 24;
    const Pack pack = random_pack(w, h, 3, 13);
    RendererSettings paper;
    paper.lookup = IndirectLookup::ScreenTwoFrame;
    Renderer ours(pack, floor_scene({0.5f, 0.5f, 0.5f, 1}), top_camera(0.6f));
    Renderer two(pack, floor_scene({0.5f, 0.5f, 0.5f, 1}), top_camera(0.6f), paper);
    FrameInputs in = frame_inputs_at(pack, 700.0, kLayerIndirect);  // between 660 and 780
    ours.render(in);
    two.render(in);
    const Image a = ours.read_linear();
    const Image b = two.read_linear();
    // The two-frame path interpolates frames clamped at zero, ours clamps the
    // interpolated sum: they differ only where a keyframe's reconstruction is
    // negative. Compare against the CPU's version of the paper's path instead.
    const int T = pack.keyframes();
    auto frame = [&](int t) {
        std::vector<float> col;
        for (int k = 0; k < pack.components(); ++k) col.push_back(pack.coefficients[k * T + t]);
        return indirect_from_weights(pack, col);
    };
    const Image f1 = frame(1), f2 = frame(2);
    const float alpha = (700.0f - 660.0f) / 120.0f;
    Image expected(w, h, 3);
    for (std::size_t i = 0; i < expected.pixels.size(); ++i)
        expected.pixels[i] = (1 - alpha) * f1.pixels[i] + alpha * f2.pixels[i];
    // The frames are uploaded as half floats: half's relative step is 2^-11,
    // on values up to ~2, 1e-3; the lerp adds float rounding only.
    EXPECT_LT(abs_diff(b, expected).max, 2e-3);
    EXPECT_LT(abs_diff(a, indirect_from_weights(pack, in.weights)).max, 1e-5);
    // Memory per pixel: the paper keeps T = 3 RGBA16F frames + the sky, 32 B;
    // ours 4 layers (K = 3 + mean) x 3 channels = 12 halves in 2 RGBA32UI
    // texels + the sky, 40 B.
    EXPECT_EQ(two.indirect_texture_bytes(), std::size_t(w * h * 32));
    EXPECT_EQ(ours.indirect_texture_bytes(), std::size_t(w * h * 40));
}

// At a night's edge the paper's path fades as ours does: between the last
// keyframe and the sun table's first dark sample after it, the end beyond is
// black (weights_at()). Without a mean and with a dark end, (1 - a) max(0, F)
// is max(0, (1 - a) F): the two paths agree exactly, up to the half upload.
TEST_F(RendererGLTest, TwoFramePathFadesAtTheNightAsOursDoes) {
    const int w = 32, h = 24;
    Pack pack = random_pack(w, h, 3, 13);
    pack.mean.reset();
    PackSunSample dark = pack.sun.back();
    dark.irradiance = glm::vec3(0.0f);
    dark.sky_scale = 0.0f;
    dark.minute = 840;  // 780 is the last keyframe
    pack.sun.push_back(dark);
    dark.minute = 570;  // 600 the first
    pack.sun.insert(pack.sun.begin(), dark);
    RendererSettings paper;
    paper.lookup = IndirectLookup::ScreenTwoFrame;
    Renderer two(pack, floor_scene({0.5f, 0.5f, 0.5f, 1}), top_camera(0.6f), paper);
    for (const double minute : {585.0, 800.0, 830.0}) {
        const FrameInputs in = frame_inputs_at(pack, minute, kLayerIndirect);
        two.render(in);
        const Image expected = indirect_from_weights(pack, in.weights);
        double brightest = 0;
        for (const float v : expected.pixels) brightest = std::max(brightest, double(v));
        ASSERT_GT(brightest, 0.1) << "the fade must hold light at " << minute;
        // As TwoFramePathInterpolatesKeyframes: half uploads of values up to
        // ~1.5 (3 weights in [-1, 1] x basis in [-0.5, 0.5]), 2^-11 relative.
        EXPECT_LT(abs_diff(two.read_linear(), expected).max, 2e-3) << minute;
    }
}

// The GPU fades a mean-centred pack's mean as the CPU does (its slot weight
// is FrameInputs::mean_weight), and draws its night black.
TEST_F(RendererGLTest, AMeanCentredPackFadesItsMeanAtTheNight) {
    const int w = 32, h = 24;
    Pack pack = random_pack(w, h, 3, 13);  // with a mean in [0, 1]
    PackSunSample dark = pack.sun.back();
    dark.irradiance = glm::vec3(0.0f);
    dark.sky_scale = 0.0f;
    dark.minute = 840;  // 780 is the last keyframe
    pack.sun.push_back(dark);
    Renderer renderer(pack, floor_scene({0.5f, 0.5f, 0.5f, 1}), top_camera(0.6f));
    for (const double minute : {800.0, 840.0}) {
        const FrameInputs in = frame_inputs_at(pack, minute, kLayerIndirect);
        renderer.render(in);
        // As TermsToggleIndependently: both sum the same half-exact values in
        // float32, a few ulp of values below ~3; 1e-4 leaves room, and a mean
        // at weight 1 in place of 0.5 is off by up to 0.5.
        EXPECT_LT(abs_diff(renderer.read_linear(),
                           indirect_from_weights(pack, in.weights, true, in.mean_weight))
                      .max,
                  1e-4)
            << minute;
    }
    renderer.render(frame_inputs_at(pack, 840.0, kLayerIndirect));
    double brightest = 0;
    for (const float v : renderer.read_linear().pixels) brightest = std::max(brightest, double(v));
    EXPECT_EQ(brightest, 0.0) << "the mean lit the night";
}

// At a frame size other than the pack's, the packed (integer, unfiltered)
// images are interpolated by hand in the shader: bilinear, texel centres at
// half-integers, edges clamped, the clamp at zero after interpolating.
TEST_F(RendererGLTest, IndirectIsInterpolatedAtOtherSizes) {
    const int w = 24, h = 18;
    const Pack pack = random_pack(w, h, 3, 37);
    Renderer renderer(pack, floor_scene({0.5f, 0.5f, 0.5f, 1}), top_camera(0.6f));
    renderer.set_output_size(2 * w, 2 * h);
    const FrameInputs in = frame_inputs_at(pack, 700.0, kLayerIndirect);
    renderer.render(in);
    const Image gpu = renderer.read_linear();
    const Image raw = indirect_from_weights(pack, in.weights, false);
    Image expected(2 * w, 2 * h, 3);
    for (int y = 0; y < 2 * h; ++y)
        for (int x = 0; x < 2 * w; ++x) {
            const float px = (float(x) + 0.5f) / 2.0f - 0.5f, py = (float(y) + 0.5f) / 2.0f - 0.5f;
            const int x0 = int(std::floor(px)), y0 = int(std::floor(py));
            const float fx = px - float(x0), fy = py - float(y0);
            auto at = [&](int xx, int yy, int c) {
                return raw.at(std::clamp(xx, 0, w - 1), std::clamp(yy, 0, h - 1), c);
            };
            for (int c = 0; c < 3; ++c) {
                const float top = (1 - fx) * at(x0, y0, c) + fx * at(x0 + 1, y0, c);
                const float bottom = (1 - fx) * at(x0, y0 + 1, c) + fx * at(x0 + 1, y0 + 1, c);
                expected.at(x, y, c) = std::max(0.0f, (1 - fy) * top + fy * bottom);
            }
        }
    // Float lerps of sums below ~3: well under 1e-4. Nearest lookups instead
    // of interpolation would be off by a quarter of a texel step, ~0.05.
    EXPECT_LT(abs_diff(gpu, expected).max, 1e-4);
}

// The GPU tone map is tonemap.h's display_from_linear.
TEST_F(RendererGLTest, GpuToneMapMatchesCpu) {
    const int w = 32, h = 24;
    const Pack pack = random_pack(w, h, 2, 17);
    Renderer renderer(pack, floor_scene({0.6f, 0.6f, 0.6f, 1}), top_camera(0.6f));
    FrameInputs in = frame_inputs_at(pack, 700.0);
    renderer.render(in);
    for (float exposure : {0.002f, 0.01f, 0.5f}) {
        const Image gpu = renderer.read_display(exposure);
        const Image cpu = display_from_linear(renderer.read_linear(), exposure);
        // GLSL pow is exp2(log2) in float on llvmpipe: ~1e-6 relative. 1e-4 is
        // 1/40 of an 8-bit step, so PNGs agree but for rounding ties.
        EXPECT_LT(abs_diff(gpu, cpu).max, 1e-4) << exposure;
    }
}

// An --add object casts a shadow on the scene and takes its indirect light
// from the screen-space images behind it.
TEST_F(RendererGLTest, AddedObjectCastsShadowAndTakesScreenIndirect) {
    const int w = 64, h = 48;
    const Pack pack = random_pack(w, h, 2, 19);
    const GltfCamera cam = top_camera();
    Renderer renderer = floor_with_shadows(pack, cam);
    FrameInputs in = frame_inputs_at(pack, 700.0);
    in.sun_direction = glm::normalize(glm::vec3(1, 1, 0));
    in.terms = kLayerDirect;
    renderer.render(in);
    const Image before = renderer.read_linear();
    in.terms = kLayerIndirect;
    renderer.render(in);
    const Image indirect_before = renderer.read_linear();

    renderer.add_object(box_object({0.0f, 1.0f, 0.0f}));  // spans 1..2 m up
    in.terms = kLayerDirect;
    renderer.render(in);
    const Image after = renderer.read_linear();
    in.terms = kLayerIndirect;
    renderer.render(in);
    const Image indirect_after = renderer.read_linear();

    const glm::ivec2 shadow = pixel_of(cam, w, h, {-1.5f, 0, 0});
    EXPECT_GT(before.at(shadow.x, shadow.y, 0), 100.0f);
    // In the added box's umbra: 0, as in OccluderCastsShadowWhereTheSunSays; 1 % of the lit
    // value is the same test of a shadow against a leak.
    EXPECT_LT(after.at(shadow.x, shadow.y, 0), 0.01f * before.at(shadow.x, shadow.y, 0));
    // On the box's top, the indirect light is what the floor had at that pixel.
    const glm::ivec2 top = pixel_of(cam, w, h, {0.0f, 2.0f, 0.0f});
    for (int c = 0; c < 3; ++c)
        EXPECT_FLOAT_EQ(indirect_after.at(top.x, top.y, c), indirect_before.at(top.x, top.y, c));
}

// The shadow map is kept while the sun and the geometry stay as they were,
// and drawn again when an object is added: here the second box lies inside
// the first one's bounds, so the sun's fitted projection does not change and
// only the added geometry says the map is stale.
TEST_F(RendererGLTest, AnObjectAddedBetweenFramesCastsItsShadowAtTheSameMinute) {
    const int w = 64, h = 48;
    const Pack pack = random_pack(w, h, 2, 19);
    const GltfCamera cam = top_camera();
    Renderer renderer = floor_with_shadows(pack, cam);
    renderer.add_object(box_object({3.0f, 1.0f, 3.0f}));  // spans 1..2 m up
    FrameInputs in = frame_inputs_at(pack, 700.0, kLayerDirect);
    in.sun_direction = glm::normalize(glm::vec3(1, 1, 0));
    renderer.render(in);
    const Image before = renderer.read_linear();
    renderer.render(in);  // the same minute again: the map as it was
    const Image again = renderer.read_linear();
    renderer.add_object(box_object({0.0f, 1.0f, 0.0f}));
    renderer.render(in);
    const Image after = renderer.read_linear();

    const glm::ivec2 shadow = pixel_of(cam, w, h, {-1.5f, 0, 0});  // the second box's umbra
    EXPECT_GT(before.at(shadow.x, shadow.y, 0), 100.0f);
    EXPECT_EQ(again.pixels, before.pixels);
    // As AddedObjectCastsShadowAndTakesScreenIndirect: 1 % of the lit value
    // tells a shadow from a leak (a stale map leaves it fully lit).
    EXPECT_LT(after.at(shadow.x, shadow.y, 0), 0.01f * before.at(shadow.x, shadow.y, 0));
}

// render()'s pass callback (render's progress bar for slow stills): once per
// direct-light pass, in order, after the GPU finished it; the frame is the
// one drawn without it.
TEST_F(RendererGLTest, ThePassCallbackCountsTheDirectLightPasses) {
    const Pack pack = random_pack(32, 24, 2, 19);
    RendererSettings settings;
    settings.supersampling = 2;
    settings.jitter_passes = 4;
    Renderer renderer(pack, floor_scene({0.8f, 0.8f, 0.8f, 1}), top_camera(), settings);
    const FrameInputs in = frame_inputs_at(pack, 700.0);
    renderer.render(in);
    const Image quiet = renderer.read_linear();
    std::vector<std::pair<int, int>> calls;
    renderer.render(in, [&](int done, int passes) { calls.emplace_back(done, passes); });
    EXPECT_EQ(calls, (std::vector<std::pair<int, int>>{{1, 4}, {2, 4}, {3, 4}, {4, 4}}));
    EXPECT_EQ(renderer.read_linear().pixels, quiet.pixels);
    // No direct light, nothing to supersample: one pass.
    calls.clear();
    renderer.render(frame_inputs_at(pack, 700.0, kLayerIndirect),
                    [&](int done, int passes) { calls.emplace_back(done, passes); });
    EXPECT_EQ(calls, (std::vector<std::pair<int, int>>{{1, 1}}));
}

// The demo hall through load_gltf: drawn from its own camera, sunlit where
// the sun gets in, and never brighter than a white surface facing the sun.
TEST_F(RendererGLTest, DrawsTheDemoHall) {
    const auto path = test::source_root() / "scenes" / "hall.glb";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is missing";
    const GltfScene hall = load_gltf(path);
    const GltfCamera* camera = hall.find_camera("ViewCamera");
    ASSERT_NE(camera, nullptr);
    Pack pack = random_pack(80, 60, 1, 31);
    Renderer renderer(pack, hall, *camera);
    FrameInputs in;
    in.weights = {0.0f};
    in.terms = kLayerDirect;
    in.sun_direction = glm::normalize(glm::vec3(0.3f, 0.6f, 0.6f));
    in.sun_irradiance = {800, 800, 800};
    renderer.render(in);
    const Image img = renderer.read_linear();
    // Kept for a look: build-*/tests/scratch/RendererGLTest.DrawsTheDemoHall/direct.png
    write_png(test::scratch_dir() / "direct.png", display_from_linear(img, 0.01f));
    int lit = 0;
    float brightest = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            brightest = std::max(brightest, img.at(x, y, 0));
            lit += img.at(x, y, 0) > 1.0f;
        }
    std::printf("sunlit pixels: %d of %d, brightest %.1f\n", lit, img.width * img.height,
                brightest);
    // Measured 198 of 4800 pixels (2026-12-14): the patches on the floor
    // and the walls. 20 says the sun gets in at all (a shadow map that
    // shadows everything leaves 0); the bound below checks the shading.
    EXPECT_GT(lit, 20) << "no sunlit pixel in the hall";
    // Lambert's upper bound, E/pi, plus float rounding.
    EXPECT_LE(brightest, 800.0f / kPi * 1.0001f);
}

TEST_F(RendererGLTest, OutputSizeMustKeepTheAspect) {
    const Pack pack = random_pack(32, 24, 1, 23);
    Renderer renderer(pack, floor_scene({1, 1, 1, 1}), top_camera());
    renderer.set_output_size(64, 48);
    EXPECT_EQ(renderer.width(), 64);
    try {
        renderer.set_output_size(64, 64);
        FAIL() << "no error for a square output of a 4:3 pack";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("aspect"), std::string::npos) << e.what();
    }
}

// Cubemap and atlas packs are drawn (RendererModesGLTest); a mode the
// runtime does not know is refused, naming it.
// The largest pack the runtime takes (kMaxIndirectLayers - 1 components and
// the mean) draws what the CPU compositor computes, the last layers included.
TEST_F(RendererGLTest, GpuCompositeMatchesCpuAtTheMostComponents) {
    const int w = 16, h = 12;
    const Pack pack = random_pack(w, h, kMaxIndirectLayers - 1, 31);
    GltfScene scene;
    scene.materials.push_back({});
    scene.meshes.push_back(quad(-8, -8, 8, 8, 0, 0));
    Renderer renderer(pack, scene, top_camera());
    FrameInputs in = frame_inputs_at(pack, 700.0, kLayerDirect);
    renderer.render(in);
    const Image direct = renderer.read_linear();
    in.terms = kLayerAll;
    renderer.render(in);
    const Stats d = abs_diff(renderer.read_linear(), composite(pack, direct, in));
    // 128 products of half-exact values of |B| <= 0.5 and |c| <= 1, summed in
    // float32 in a different order on each side: the sums stay below ~16, so a
    // few ulp are ~1e-5; 1e-4 leaves room. A layer dropped or its weight taken
    // from the wrong slot is off by up to 0.5 at some pixel, so it fails.
    EXPECT_LT(d.max, 1e-4);
    EXPECT_LT(d.mean, 1e-5);
}

TEST_F(RendererGLTest, APackWithMoreComponentsThanTheRuntimeTakesIsRefused) {
    const Pack pack = random_pack(4, 3, kMaxIndirectLayers, 37);  // + the mean: one too many
    try {
        IndirectLight light(pack);
        FAIL() << "a pack of " << pack.components() << " components and a mean was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("at most " + std::to_string(kMaxIndirectLayers - 1)),
                  std::string::npos)
            << e.what();
    }
}

TEST_F(RendererGLTest, UnknownModePackIsRefused) {
    Pack pack = random_pack(16, 12, 1, 29);
    pack.mode = "sphere";
    try {
        IndirectLight light(pack);
        FAIL() << "a 'sphere' pack was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("sphere"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace sunlapse
