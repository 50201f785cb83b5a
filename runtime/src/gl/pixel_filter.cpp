#include "gl/pixel_filter.h"

#include "sunlapse/error.h"
#include "sunlapse/uniforms.h"

namespace sunlapse::gl {

PixelFilter::PixelFilter()
    : program_(make_program(build_program("fullscreen.vert", "pixel_filter.frag"))),
      vao_(make_vertex_array()) {}

void PixelFilter::resolve(GLuint supersampled, int factor, GLuint target, int width, int height) {
    const int between_h = factor * height;
    if (between_w_ != width || between_h_ != between_h) {
        // Half floats: direct light is at most a few hundred W/(m^2 sr) and
        // the vertical pass sums it again in float.
        between_ = make_texture(GL_TEXTURE_2D);
        glTextureStorage2D(between_.get(), 1, GL_RGBA16F, width, between_h);
        between_fbo_ = make_framebuffer();
        glNamedFramebufferTexture(between_fbo_.get(), GL_COLOR_ATTACHMENT0, between_.get(), 0);
        if (glCheckNamedFramebufferStatus(between_fbo_.get(), GL_FRAMEBUFFER) !=
            GL_FRAMEBUFFER_COMPLETE)
            throw Error("the pixel filter's framebuffer is incomplete");
        between_w_ = width;
        between_h_ = between_h;
    }
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    glUseProgram(program_.get());
    glBindVertexArray(vao_.get());
    glBindSampler(kLinearImageUnit, 0);
    glProgramUniform1i(program_.get(), 0, factor);

    glBindFramebuffer(GL_FRAMEBUFFER, between_fbo_.get());
    glViewport(0, 0, width, between_h);
    glBindTextureUnit(kLinearImageUnit, supersampled);
    glProgramUniform2i(program_.get(), 1, 1, 0);
    glDrawArrays(GL_TRIANGLES, 0, 3);

    glBindFramebuffer(GL_FRAMEBUFFER, target);
    glViewport(0, 0, width, height);
    glBindTextureUnit(kLinearImageUnit, between_.get());
    glProgramUniform2i(program_.get(), 1, 0, 1);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glEnable(GL_DEPTH_TEST);
}

std::size_t PixelFilter::texture_bytes() const {
    return std::size_t(between_w_) * std::size_t(between_h_) * 8;
}

}  // namespace sunlapse::gl
