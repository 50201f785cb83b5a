#include "sunlapse/compositor.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <string>

#include "sunlapse/cubemap.h"
#include "sunlapse/error.h"
#include "sunlapse/reconstruct.h"

namespace sunlapse {
namespace {

// out += scale * term, for an RGB `out` and an RGB(A) `term` of the same size.
void add_scaled(Image& out, const Image& term, float scale, const std::string& what) {
    if (!term.same_size(out) || term.channels < 3)
        throw Error("composite: the " + what + " image is " + size_and_channels_text(term) +
                    ", expected " + size_text(out) + " RGB");
    for (std::size_t p = 0; p < out.pixel_count(); ++p)
        for (int c = 0; c < 3; ++c)
            out.pixels[p * 3 + c] += scale * term.pixels[p * std::size_t(term.channels) + c];
}

// One weight per component, or an Error naming both counts.
void check_weights(const Pack& pack, const FrameInputs& inputs) {
    if (int(inputs.weights.size()) != pack.components())
        throw Error("composite: " + std::to_string(inputs.weights.size()) +
                    " weights for a pack of " + std::to_string(pack.components()) + " components");
}

// The unclamped sum mean + sum c_k B_k at the pack's size, for lookups that
// interpolate before clamping (as the shader does).
Image raw_indirect(const Pack& pack, const FrameInputs& inputs) {
    check_weights(pack, inputs);
    return indirect_from_weights(pack, inputs.weights, false, inputs.mean_weight);
}

// The direct term, and the sky and indirect terms per output pixel from
// `sky_and_indirect(p, image)`.
template <class Lookup>
Image composite_by_lookup(const Pack& pack, const Image& direct, const FrameInputs& inputs,
                          std::size_t pixels, const Lookup& sky_and_indirect) {
    if (direct.pixel_count() != pixels || direct.channels < 3)
        throw Error("composite: the direct image is " + size_and_channels_text(direct) +
                    ", expected " + std::to_string(pixels) + " RGB pixels (one per lookup)");
    Image out(direct.width, direct.height, 3, 0.0f);
    if (inputs.terms & kLayerDirect) add_scaled(out, direct, 1.0f, "direct");
    const Image raw = inputs.terms & kLayerIndirect ? raw_indirect(pack, inputs) : Image();
    for (std::size_t p = 0; p < pixels; ++p) {
        const glm::vec3 light = sky_and_indirect(p, raw);
        for (int c = 0; c < 3; ++c) out.pixels[p * 3 + std::size_t(c)] += light[c];
    }
    return out;
}

}  // namespace

Image composite_cubemap(const Pack& pack, const Image& direct, const FrameInputs& inputs,
                        const std::vector<glm::vec3>& view_directions) {
    if (pack.mode != "cubemap") throw Error("composite_cubemap: the pack's mode is " + pack.mode);
    return composite_by_lookup(
        pack, direct, inputs, view_directions.size(), [&](std::size_t p, const Image& raw) {
            glm::vec3 light(0.0f);
            if (inputs.terms & kLayerSky)
                light += inputs.sky_scale * cubemap_sample(pack.sky, view_directions[p]);
            if (inputs.terms & kLayerIndirect)
                light += glm::max(cubemap_sample(raw, view_directions[p]), glm::vec3(0.0f));
            return light;
        });
}

Image composite_atlas(const Pack& pack, const Image& direct, const FrameInputs& inputs,
                      const std::vector<AtlasFragment>& fragments) {
    if (pack.mode != "atlas") throw Error("composite_atlas: the pack's mode is " + pack.mode);
    if (const auto& strip = pack.sky_environment;
        strip && (strip->width <= 0 || strip->height != kCubeFaces * strip->width ||
                  strip->channels < 3))
        throw Error("composite_atlas: the sky environment is " + size_and_channels_text(*strip) +
                    ", not an RGB cubemap strip (N x 6N)");
    return composite_by_lookup(
        pack, direct, inputs, fragments.size(), [&](std::size_t p, const Image& raw) {
            const AtlasFragment& f = fragments[p];
            glm::vec3 light(0.0f);
            if (!f.covered) {
                if ((inputs.terms & kLayerSky) && pack.sky_environment)
                    light = inputs.sky_scale *
                            cubemap_sample(*pack.sky_environment, glm::normalize(f.view_direction));
                return light;
            }
            if (inputs.terms & kLayerSky) light += inputs.sky_scale * atlas_sample(pack.sky, f.uv1);
            if (inputs.terms & kLayerIndirect)
                light += glm::max(atlas_sample(raw, f.uv1), glm::vec3(0.0f));
            return f.albedo * light;
        });
}

Image composite(const Pack& pack, const Image& direct, const FrameInputs& inputs) {
    Image out(pack.width, pack.height, 3, 0.0f);
    if (inputs.terms & kLayerDirect) add_scaled(out, direct, 1.0f, "direct");
    if (inputs.terms & kLayerSky) add_scaled(out, pack.sky, inputs.sky_scale, "sky");
    if (inputs.terms & kLayerIndirect) {
        check_weights(pack, inputs);
        for (const Image& b : pack.basis)
            if (!b.same_size(out) || b.channels != 3)
                throw Error("composite: a basis image is " + size_and_channels_text(b) +
                            ", the pack is " + size_text(pack));
        add_scaled(out, indirect_from_weights(pack, inputs.weights, true, inputs.mean_weight), 1.0f,
                   "indirect");
    }
    return out;
}

}  // namespace sunlapse
