#include "sunlapse/compositor.h"

#include <string>

#include "sunlapse/error.h"
#include "sunlapse/reconstruct.h"

namespace sunlapse {
namespace {

std::string size_text(const Image& image) {
    return std::to_string(image.width) + "x" + std::to_string(image.height) + "x" +
           std::to_string(image.channels);
}

// out += scale * term, for an RGB `out` and an RGB(A) `term` of the same size.
void add_scaled(Image& out, const Image& term, float scale, const std::string& what) {
    if (!term.same_size(out) || term.channels < 3)
        throw Error("composite: the " + what + " image is " + size_text(term) + ", expected " +
                    std::to_string(out.width) + "x" + std::to_string(out.height) + " RGB");
    for (std::size_t p = 0; p < out.pixel_count(); ++p)
        for (int c = 0; c < 3; ++c)
            out.pixels[p * 3 + c] += scale * term.pixels[p * std::size_t(term.channels) + c];
}

}  // namespace

Image composite(const Pack& pack, const Image& direct, const FrameInputs& inputs) {
    Image out(pack.width, pack.height, 3, 0.0f);
    if (inputs.terms & kLayerDirect) add_scaled(out, direct, 1.0f, "direct");
    if (inputs.terms & kLayerSky) add_scaled(out, pack.sky, inputs.sky_scale, "sky");
    if (inputs.terms & kLayerIndirect) {
        if (int(inputs.weights.size()) != pack.components())
            throw Error("composite: " + std::to_string(inputs.weights.size()) +
                        " weights for a pack of " + std::to_string(pack.components()) +
                        " components");
        for (const Image& b : pack.basis)
            if (!b.same_size(out) || b.channels != 3)
                throw Error("composite: a basis image is " + size_text(b) + ", the pack is " +
                            std::to_string(pack.width) + "x" + std::to_string(pack.height));
        add_scaled(out, indirect_from_weights(pack, inputs.weights), 1.0f, "indirect");
    }
    return out;
}

}  // namespace sunlapse
