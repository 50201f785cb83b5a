#include "gl/atlas_background.h"

#include <glm/gtc/type_ptr.hpp>
#include <vector>

#include "sunlapse/uniforms.h"

namespace sunlapse::gl {

namespace {
constexpr GLint kNdcPerPixelLocation = 1;  // atlas_background.frag
}  // namespace

AtlasBackground::AtlasBackground(const Image& strip) {
    std::vector<float> rgba(strip.pixel_count() * 4, 0.0f);
    for (std::size_t p = 0; p < strip.pixel_count(); ++p)
        for (int c = 0; c < 3; ++c)
            rgba[p * 4 + std::size_t(c)] =
                strip.pixels[p * std::size_t(strip.channels) + std::size_t(c)];
    texture_ = make_texture(GL_TEXTURE_2D);
    // Float: the pack stores halves; 32 bits keep the lookup the CPU's.
    glTextureStorage2D(texture_.get(), 1, GL_RGBA32F, strip.width, strip.height);
    glTextureSubImage2D(texture_.get(), 0, 0, 0, strip.width, strip.height, GL_RGBA, GL_FLOAT,
                        rgba.data());
    bytes_ = rgba.size() * sizeof(float);
    program_ = make_program(build_program("atlas_background.vert", "atlas_background.frag"));
    vao_ = make_vertex_array();
}

void AtlasBackground::draw(const glm::mat3& view_ray) const {
    GLint viewport[4] = {0, 0, 1, 1};
    glGetIntegerv(GL_VIEWPORT, viewport);
    glUseProgram(program_.get());
    glProgramUniformMatrix3fv(program_.get(), kViewRayLocation, 1, GL_FALSE,
                              glm::value_ptr(view_ray));
    glProgramUniform2f(program_.get(), kNdcPerPixelLocation, 2.0f / float(viewport[2]),
                       2.0f / float(viewport[3]));
    glBindTextureUnit(kSkyEnvironmentUnit, texture_.get());
    glBindSampler(kSkyEnvironmentUnit, 0);
    glBindVertexArray(vao_.get());
    glDrawArrays(GL_TRIANGLES, 0, 3);
}

}  // namespace sunlapse::gl
