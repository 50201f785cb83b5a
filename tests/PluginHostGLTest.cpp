// A host engine using sunlapse the way docs/plugin.md shows: its own shader
// with the one GLSL include, IndirectLight for the data. The result must be
// the pack's indirect light at that minute (indirect_at, the CPU sum).
#include <epoxy/gl.h>
#include <gtest/gtest.h>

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

TEST(PluginHostGLTest, HostShaderGetsThePacksIndirectLight) {
    std::unique_ptr<gl::HeadlessContext> context;
    try {
        context = std::make_unique<gl::HeadlessContext>();
    } catch (const Error& e) {
        GTEST_SKIP() << "no headless OpenGL 4.5: " << e.what();
    }
    const auto dir = test::scratch_dir();
    test::write_tiny_scene(dir / "scene.gltf");
    const Pack pack = test::tiny_pack(40, 30, 4, dir / "scene.gltf");

    // --- the host's side, as in docs/plugin.md ---
    IndirectLight light(pack);  // uploads once
    const std::string fragment = "#version 450 core\n" + IndirectLight::glsl_include() +
                                 "layout(location = 0) out vec4 colour;\n"
                                 "void main() { colour = vec4(sunlapse_indirect(gl_FragCoord.xy / "
                                 "vec2(40.0, 30.0)), 1.0); }\n";
    const std::string vertex =
        "#version 450 core\nvoid main() { vec2 p = vec2((gl_VertexID << 1) & 2, "
        "gl_VertexID & 2); gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0); }\n";
    GLuint program = glCreateProgram();
    glAttachShader(program, compile(GL_VERTEX_SHADER, vertex));
    glAttachShader(program, compile(GL_FRAGMENT_SHADER, fragment));
    glLinkProgram(program);
    GLint linked = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &linked);
    ASSERT_TRUE(linked);
    GLuint target = 0, fbo = 0, vao = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &target);
    glTextureStorage2D(target, 1, GL_RGBA32F, 40, 30);
    glCreateFramebuffers(1, &fbo);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, target, 0);
    glCreateVertexArrays(1, &vao);

    light.set_minute(700.0);  // per frame: uniforms only
    light.bind();
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, 40, 30);
    glUseProgram(program);
    glBindVertexArray(vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    // --- end of the host's side ---

    std::vector<float> rgba(40 * 30 * 4);
    glGetTextureImage(target, 0, GL_RGBA, GL_FLOAT, GLsizei(rgba.size() * 4), rgba.data());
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
    glDeleteProgram(program);
    glDeleteTextures(1, &target);
    glDeleteFramebuffers(1, &fbo);
    glDeleteVertexArrays(1, &vao);
}

}  // namespace
}  // namespace sunlapse
