// The CPU reference compositor: the runtime's equation (paper eq. 2, with the
// two interpolated frames replaced by the PCA reconstruction), per pixel:
//
//     L(t) = L_direct(t) + s(t) * L_sky + max(0, mean + sum_k c_k(t) * B_k)
//
// All terms are linear RGB radiance in the bake's units (W/(m^2 sr) per
// channel; a white Lambert surface facing a sun of irradiance E has E/pi).
// The clamp is per channel: negatives are PCA ringing and Monte Carlo noise,
// never light. The indirect term is indirect_from_weights() (reconstruct.h),
// so this, `unpack` and the importer's closed loop share one sum. This is
// what the GL renderer is tested against.
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <vector>

#include "sunlapse/frame_inputs.h"
#include "sunlapse/image.h"
#include "sunlapse/pack.h"

namespace sunlapse {

// The whole equation for the terms in inputs.terms. `direct` is the direct
// light image (pack size, RGB or RGBA; alpha ignored); it may be empty when
// the terms leave out kLayerDirect. Returns RGB. Throws Error on size
// mismatches or a weight count that is not the pack's K.
Image composite(const Pack& pack, const Image& direct, const FrameInputs& inputs);

// The same equation for packs that are not screen images: what each output
// pixel (row 0 at the top, w x h = direct's size) looks up is given per pixel.
// Cubemap: the pixel's world view direction; sky and indirect are
// cubemap_sample()s of the sky strip and of the unclamped sum, clamped after.
Image composite_cubemap(const Pack& pack, const Image& direct, const FrameInputs& inputs,
                        const std::vector<glm::vec3>& view_directions);

// Atlas: the visible surface's TEXCOORD_1 and albedo per pixel; L_sky =
// albedo s(t) Sky(uv1), L_indirect = albedo max(0, mean + sum c_k B_k(uv1)).
// Where no surface is seen (covered = false) there is no indirect light, and
// the sky term is the background: s(t) cubemap_sample(sky_environment,
// view_direction) when the pack has a sky_environment (docs/atlas.md "The sky
// in atlas views"; what the GL renderer's background pass draws), else none.
struct AtlasFragment {
    bool covered = false;
    glm::vec2 uv1{0.0f};
    glm::vec3 albedo{1.0f};
    glm::vec3 view_direction{0.0f, 0.0f, -1.0f};  // world, from the eye; read where not covered
};
Image composite_atlas(const Pack& pack, const Image& direct, const FrameInputs& inputs,
                      const std::vector<AtlasFragment>& fragments);

}  // namespace sunlapse
