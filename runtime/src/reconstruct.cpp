#include "sunlapse/reconstruct.h"

#include <algorithm>
#include <cassert>

#include "sunlapse/weights.h"

namespace sunlapse {

Image indirect_from_weights(const Pack& pack, const std::vector<float>& weights,
                            bool clamp_negative) {
    assert(weights.size() == pack.basis.size() &&
           "indirect_from_weights: one weight per basis image");
    Image out = pack.mean ? *pack.mean : Image(pack.width, pack.height, 3, 0.0f);
    for (std::size_t k = 0; k < pack.basis.size(); ++k) {
        const float w = weights[k];
        if (w == 0.0f) continue;
        const std::vector<float>& b = pack.basis[k].pixels;
        for (std::size_t i = 0; i < out.pixels.size(); ++i) out.pixels[i] += w * b[i];
    }
    if (clamp_negative)
        for (float& v : out.pixels) v = std::max(v, 0.0f);
    return out;
}

Image indirect_at(const Pack& pack, double minute) {
    return indirect_from_weights(pack, weights_at(pack, minute));
}

}  // namespace sunlapse
