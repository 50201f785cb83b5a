// The indirect light of a pack at any minute, on the CPU (pure: no GL). For
// `sunlapse unpack`, the importer's closed loop and tests; the GL renderer
// computes the same sum in its shader.
//
//     I(p, minute) = max(0, mean(p) + sum_k w_k(minute) * basis[k](p))
//
// with w_k from weights_at() (zero at night and where the bake did not reach) and the mean
// term only when the pack has one, fading with them (KeyframeBlend::keyframe_share()).
// Linear RGB, the bake's units.
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <vector>

#include "sunlapse/pack.h"

namespace sunlapse {

// The clamped sum above, an RGB image of pack.width x pack.height.
Image indirect_at(const Pack& pack, double minute);

// The same sum for given weights (K of them) and the mean's weight (1 at
// and between keyframes; FrameInputs::mean_weight), unclamped when
// clamp_negative is false (the importer measures the raw reconstruction error).
Image indirect_from_weights(const Pack& pack, const std::vector<float>& weights,
                            bool clamp_negative = true, float mean_weight = 1.0f);

// ---- Lookups of the cubemap and atlas modes (what the shader does per
// fragment, docs/runtime-modes.md), on the CPU for the GPU = CPU tests ----

// Bilinear sample of an RGB(A) image at a continuous position in pixel units
// (pixel centres at +0.5, row 0 at the top), the four texels' indices
// clamped into [lo, hi] (inclusive): clamp-to-edge within that rectangle.
glm::vec3 sample_bilinear(const Image& image, glm::vec2 position, glm::ivec2 lo, glm::ivec2 hi);

// A cubemap strip (N x 6N) seen along world direction d: the face and texel
// of cube_face_position(), bilinear within that face only (clamped at its
// edges: the strip's neighbouring face is another direction).
glm::vec3 cubemap_sample(const Image& strip, const glm::vec3& direction);

// An atlas at TEXCOORD_1 uv: texel (x, y) is at ((x+0.5)/W, (y+0.5)/H), row 0
// at the top (glTF's uv origin is the image's top-left), bilinear, clamped at
// the atlas's edges.
glm::vec3 atlas_sample(const Image& atlas, const glm::vec2& uv1);

}  // namespace sunlapse
