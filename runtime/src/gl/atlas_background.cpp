#include "gl/atlas_background.h"

#include <glm/gtc/type_ptr.hpp>

#include "sunlapse/uniforms.h"

namespace sunlapse::gl {

namespace {
constexpr GLint kNdcPerPixelLocation = 1, kNdcShiftLocation = 2;  // atlas_background.frag
}  // namespace

AtlasBackground::AtlasBackground() {
    program_ = make_program(build_program("atlas_background.vert", "atlas_background.frag"));
    vao_ = make_vertex_array();
}

void AtlasBackground::draw(const glm::mat3& view_ray, glm::vec2 ndc_shift) const {
    GLint viewport[4] = {0, 0, 1, 1};
    glGetIntegerv(GL_VIEWPORT, viewport);
    glUseProgram(program_.get());
    glProgramUniformMatrix3fv(program_.get(), kViewRayLocation, 1, GL_FALSE,
                              glm::value_ptr(view_ray));
    glProgramUniform2f(program_.get(), kNdcPerPixelLocation, 2.0f / float(viewport[2]),
                       2.0f / float(viewport[3]));
    glProgramUniform2f(program_.get(), kNdcShiftLocation, ndc_shift.x, ndc_shift.y);
    glBindVertexArray(vao_.get());
    glDrawArrays(GL_TRIANGLES, 0, 3);
}

}  // namespace sunlapse::gl
