// Atlas packs' background (docs/atlas.md "The sky in atlas views"): the
// pack's sky_environment (a cubemap strip of the sky-only background at
// scale 1) drawn x s(t) by view direction where the frame has no surface, as
// Cycles shows its world there. Private to sunlapse_gl.
#pragma once

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>

#include "gl/gl_program.h"

namespace sunlapse::gl {

class AtlasBackground {
  public:
    // Builds the pass's program. The strip itself is IndirectLight's (the host
    // include's sunlapse_sky_environment() reads it), bound with it.
    AtlasBackground();

    // Draws into the bound framebuffer, at its current viewport, where the
    // depth buffer still holds 1.0 (the caller's depth test must be LEQUAL,
    // and its blending adds the pass). view_ray: the world ray through NDC
    // (x, y) as view_ray * (x, y, 1); ndc_shift: how far a jittered pass
    // moved the geometry, in NDC (RendererSettings::jitter_passes). s(t), the
    // strip and the terms come from the bound IndirectLight and SceneFrame block.
    void draw(const glm::mat3& view_ray, glm::vec2 ndc_shift = glm::vec2(0.0f)) const;

  private:
    GlName program_, vao_;
};

}  // namespace sunlapse::gl
