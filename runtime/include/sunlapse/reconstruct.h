// The indirect light of a pack at any minute, on the CPU (pure: no GL). For
// `sunlapse unpack`, the importer's closed loop and tests; the GL renderer
// computes the same sum in its shader.
//
//     I(p, minute) = max(0, mean(p) + sum_k w_k(minute) * basis[k](p))
//
// with w_k from weights_at() (zero outside the keyframe span) and the mean
// term only when the pack has one. Linear RGB, the bake's units.
#pragma once

#include <vector>

#include "sunlapse/pack.h"

namespace sunlapse {

// The clamped sum above, an RGB image of pack.width x pack.height.
Image indirect_at(const Pack& pack, double minute);

// The same sum for given weights (K of them), unclamped when clamp_negative
// is false (the importer measures the raw reconstruction error).
Image indirect_from_weights(const Pack& pack, const std::vector<float>& weights,
                            bool clamp_negative = true);

}  // namespace sunlapse
