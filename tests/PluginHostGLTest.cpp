// A host engine using sunlapse the way docs/plugin.md shows: its own shader
// with the one GLSL include, IndirectLight for the data. The result must be
// the pack's indirect light at that minute (indirect_at, the CPU sum).
#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <memory>

#include "sunlapse/cubemap.h"
#include "sunlapse/error.h"
#include "sunlapse/gl_context.h"
#include "sunlapse/reconstruct.h"
#include "sunlapse/renderer.h"
#include "test_support.h"
#include "tiny_scene.h"

namespace sunlapse {
namespace {

GLuint compile(GLenum stage, const std::string& text) {
    GLuint s = glCreateShader(stage);
    const char* p = text.c_str();
    glShaderSource(s, 1, &p, nullptr);
    glCompileShader(s);
    return s;
}

// Draws `fragment_body` (after the include; it writes `colour`) over a w x h
// float target with the pack `light` bound, and reads the target back
// (RGBA, row 0 at the bottom as GL has it).
std::vector<float> draw_host_shader(const IndirectLight& light, const std::string& fragment_body,
                                    int w, int h) {
    const std::string fragment = "#version 450 core\n" + IndirectLight::glsl_include() +
                                 "layout(location = 0) out vec4 colour;\n" + fragment_body;
    const std::string vertex =
        "#version 450 core\nvoid main() { vec2 p = vec2((gl_VertexID << 1) & 2, "
        "gl_VertexID & 2); gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0); }\n";
    GLuint program = glCreateProgram();
    glAttachShader(program, compile(GL_VERTEX_SHADER, vertex));
    glAttachShader(program, compile(GL_FRAGMENT_SHADER, fragment));
    glLinkProgram(program);
    GLint linked = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &linked);
    EXPECT_TRUE(linked) << fragment_body;
    GLuint target = 0, fbo = 0, vao = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &target);
    glTextureStorage2D(target, 1, GL_RGBA32F, w, h);
    glCreateFramebuffers(1, &fbo);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, target, 0);
    glCreateVertexArrays(1, &vao);

    light.bind();
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, w, h);
    glUseProgram(program);
    glBindVertexArray(vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);

    std::vector<float> rgba(std::size_t(w) * std::size_t(h) * 4);
    glGetTextureImage(target, 0, GL_RGBA, GL_FLOAT, GLsizei(rgba.size() * 4), rgba.data());
    glDeleteProgram(program);
    glDeleteTextures(1, &target);
    glDeleteFramebuffers(1, &fbo);
    glDeleteVertexArrays(1, &vao);
    return rgba;
}

// The context, or nullptr with its error in `why`.
std::unique_ptr<gl::HeadlessContext> headless_context(std::string& why) {
    try {
        return std::make_unique<gl::HeadlessContext>();
    } catch (const Error& e) {
        why = e.what();
        return nullptr;
    }
}

TEST(PluginHostGLTest, HostShaderGetsThePacksIndirectLight) {
    std::string why;
    const auto context = headless_context(why);
    if (!context) SUNLAPSE_NO_GL(why);
    const auto dir = test::scratch_dir();
    test::write_tiny_scene(dir / "scene.gltf");
    const Pack pack = test::tiny_pack(40, 30, 4, dir / "scene.gltf");

    // --- the host's side, as in docs/plugin.md ---
    IndirectLight light(pack);  // uploads once
    light.set_minute(700.0);    // per frame: uniforms only
    const std::vector<float> rgba = draw_host_shader(
        light,
        "void main() { colour = vec4(sunlapse_indirect(gl_FragCoord.xy / vec2(40.0, 30.0)), 1.0); "
        "}\n",
        40, 30);
    // --- end of the host's side ---

    const Image expected = indirect_at(pack, 700.0);
    double max_diff = 0;
    for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x)
            for (int c = 0; c < 3; ++c)
                max_diff = std::max(max_diff, double(std::abs(rgba[((29 - y) * 40 + x) * 4 + c] -
                                                              expected.at(x, y, c))));
    // The pack's images here are not half-rounded but the GPU keeps them as
    // half: error <= 2^-11 relative on each of 5 terms of size <= 3.5, ~5e-3;
    // a wrong layer, weight or flipped row would be off by ~0.3 (the basis's amplitude).
    EXPECT_LT(max_diff, 5e-3);
}

// An atlas pack's background through the include: sunlapse_sky_environment(d)
// is s(t) x the strip's bilinear lookup along d, as composite_atlas draws
// where no surface is (the CPU reference's cubemap_sample); 0 without a strip.
TEST(PluginHostGLTest, HostShaderGetsTheAtlasSkyEnvironment) {
    std::string why;
    const auto context = headless_context(why);
    if (!context) SUNLAPSE_NO_GL(why);
    const auto dir = test::scratch_dir();
    test::write_tiny_scene(dir / "scene.gltf");
    Pack pack = test::tiny_pack(8, 8, 2, dir / "scene.gltf");
    pack.mode = "atlas";
    const int n = 4;
    Image strip(n, kCubeFaces * n, 3);
    for (int y = 0; y < strip.height; ++y)
        for (int x = 0; x < n; ++x)
            for (int c = 0; c < 3; ++c)
                strip.at(x, y, c) = 0.5f + 0.37f * float((x * 7 + y * 3 + c * 5) % 11);
    pack.sky_environment = strip;

    // Output pixel (x, y): face x / g, at (u, v) on a g x g grid inside the
    // face (|u|, |v| <= 0.9: no direction within rounding of a face edge).
    const int g = 8, w = kCubeFaces * g, h = g;
    const std::string body =
        "void main() {\n"
        "    ivec2 p = ivec2(gl_FragCoord.xy);\n"
        "    int face = p.x / 8;\n"
        "    float u = (float(p.x % 8) + 0.5) / 8.0 * 1.8 - 0.9;\n"
        "    float v = (float(p.y) + 0.5) / 8.0 * 1.8 - 0.9;\n"
        "    vec3 d = sunlapse_face_forward[face] + u * sunlapse_face_right[face] +\n"
        "             v * sunlapse_face_up[face];\n"
        "    colour = vec4(sunlapse_sky_environment(normalize(d)), 1.0);\n"
        "}\n";
    for (const bool with_strip : {true, false}) {
        if (!with_strip) pack.sky_environment.reset();
        IndirectLight light(pack);
        light.set_minute(700.0);
        const float s = light.uniforms().sky_scale;
        ASSERT_GT(s, 0.0f);
        const std::vector<float> rgba = draw_host_shader(light, body, w, h);
        double max_diff = 0, largest = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const CubeFace& f = kCubeFaceAxes[std::size_t(x / g)];
                const float u = (float(x % g) + 0.5f) / float(g) * 1.8f - 0.9f;
                const float v = (float(y) + 0.5f) / float(g) * 1.8f - 0.9f;
                const glm::vec3 d = glm::normalize(glm::vec3(f.forward) + u * glm::vec3(f.right()) +
                                                   v * glm::vec3(f.up));
                const glm::vec3 expected =
                    with_strip ? s * cubemap_sample(strip, d) : glm::vec3(0.0f);
                for (int c = 0; c < 3; ++c) {
                    const double got = rgba[(std::size_t(y) * w + x) * 4 + std::size_t(c)];
                    max_diff = std::max(max_diff, std::abs(got - double(expected[c])));
                    largest = std::max(largest, got);
                }
            }
        // Both sides weigh 32-bit texels in float: ~1e-6 relative of values
        // <= 4.2 s. Neighbouring texels differ by >= 0.37 s, so half a texel of
        // misplacement or a wrong face would be off by ~0.1 s and more.
        EXPECT_LT(max_diff, 1e-4) << (with_strip ? "with" : "without") << " a strip";
        if (with_strip) {
            EXPECT_GT(largest, 0.5 * s);  // not trivially black
        }
    }
}

}  // namespace
}  // namespace sunlapse
