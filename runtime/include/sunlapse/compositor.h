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

#include "sunlapse/frame_inputs.h"
#include "sunlapse/image.h"
#include "sunlapse/pack.h"

namespace sunlapse {

// The whole equation for the terms in inputs.terms. `direct` is the direct
// light image (pack size, RGB or RGBA; alpha ignored); it may be empty when
// the terms leave out kLayerDirect. Returns RGB. Throws Error on size
// mismatches or a weight count that is not the pack's K.
Image composite(const Pack& pack, const Image& direct, const FrameInputs& inputs);

}  // namespace sunlapse
