// Atlas packs' background (docs/atlas.md "The sky in atlas views"): the
// pack's sky_environment (a cubemap strip of the sky-only background at
// scale 1) drawn x s(t) by view direction where the frame has no surface, as
// Cycles shows its world there. Private to sunlapse_gl.
#pragma once

#include <cstddef>
#include <glm/mat3x3.hpp>

#include "gl/gl_program.h"
#include "sunlapse/image.h"

namespace sunlapse::gl {

class AtlasBackground {
  public:
    // Uploads the strip (RGB, N x 6N) and builds the pass's program.
    explicit AtlasBackground(const Image& strip);

    // Draws into the bound framebuffer, at its current viewport, where the
    // depth buffer still holds 1.0 (the caller's depth test must be LEQUAL,
    // and its blending adds the pass). view_ray: the world ray through NDC
    // (x, y) as view_ray * (x, y, 1). s(t) and the terms come from the bound
    // SunlapseIndirect and SceneFrame blocks.
    void draw(const glm::mat3& view_ray) const;

    std::size_t texture_bytes() const { return bytes_; }

  private:
    GlName texture_, program_, vao_;
    std::size_t bytes_ = 0;
};

}  // namespace sunlapse::gl
