// Cycles' pixel filter for the runtime's supersampled direct light
// (docs/runtime.md, "Anti-aliasing"), private to sunlapse_gl.
//
// Cycles integrates every pixel with a Blackman-Harris filter 3 pixels across
// (filter_width 1.5, doubled by Cycles for this filter). The renderer draws
// the direct light at S x S samples per output pixel and this resolves it to
// the output with that filter, in two separable passes (S * 3 taps each, not
// (S * 3)^2). Sky and indirect light are NOT drawn through it: the pack's
// images are Cycles renders, already filtered once.
#pragma once

#include <glm/vec2.hpp>

#include "gl/gl_program.h"

namespace sunlapse::gl {

// Where one pass's samples sit and what its resolve contributes.
struct FilterPass {
    // The pass's geometry was drawn shifted by this many supersampled
    // pixels (x right, y up), so its sample k lies at k + 0.5 - shift.
    glm::vec2 shift{0.0f};
    float weight = 1.0f;      // the filtered image is scaled by it
    bool accumulate = false;  // added to the target instead of replacing it
};

class PixelFilter {
  public:
    PixelFilter();

    // Filters `supersampled` (factor * width x factor * height, RGBA) into the
    // colour attachment of `target` (width x height). Leaves blending off,
    // the depth test on and `target` bound with its viewport.
    void resolve(GLuint supersampled, int factor, GLuint target, int width, int height,
                 const FilterPass& pass = FilterPass{});

    // Bytes of the intermediate image (width x factor * height, RGBA16F).
    std::size_t texture_bytes() const;

  private:
    GlName program_, vao_;
    GlName between_, between_fbo_;  // after the horizontal pass
    int between_w_ = 0, between_h_ = 0;
};

}  // namespace sunlapse::gl
