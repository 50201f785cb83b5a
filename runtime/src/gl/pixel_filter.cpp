#include "gl/pixel_filter.h"

#include "sunlapse/error.h"
#include "sunlapse/uniforms.h"

namespace sunlapse::gl {

PixelFilter::PixelFilter()
    : program_(make_program(build_program("fullscreen.vert", "pixel_filter.frag"))),
      vao_(make_vertex_array()) {}

namespace {
// pixel_filter.frag's uniforms.
constexpr GLint kFactorLocation = 0, kAxisLocation = 1, kShiftLocation = 2, kWeightLocation = 3;
}  // namespace

void PixelFilter::resolve(GLuint supersampled, int factor, GLuint target, int width, int height,
                          const FilterPass& pass) {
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
    glProgramUniform1i(program_.get(), kFactorLocation, factor);

    glBindFramebuffer(GL_FRAMEBUFFER, between_fbo_.get());
    glViewport(0, 0, width, between_h);
    glBindTextureUnit(kLinearImageUnit, supersampled);
    glProgramUniform2i(program_.get(), kAxisLocation, 1, 0);
    glProgramUniform1f(program_.get(), kShiftLocation, pass.shift.x);
    glProgramUniform1f(program_.get(), kWeightLocation, 1.0f);
    glDrawArrays(GL_TRIANGLES, 0, 3);

    glBindFramebuffer(GL_FRAMEBUFFER, target);
    glViewport(0, 0, width, height);
    glBindTextureUnit(kLinearImageUnit, between_.get());
    glProgramUniform2i(program_.get(), kAxisLocation, 0, 1);
    glProgramUniform1f(program_.get(), kShiftLocation, pass.shift.y);
    glProgramUniform1f(program_.get(), kWeightLocation, pass.weight);
    if (pass.accumulate) {
        glEnable(GL_BLEND);
        glBlendFunc(GL_ONE, GL_ONE);
    }
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glDisable(GL_BLEND);
    glEnable(GL_DEPTH_TEST);
}

std::size_t PixelFilter::texture_bytes() const {
    return std::size_t(between_w_) * std::size_t(between_h_) * 8;
}

}  // namespace sunlapse::gl
