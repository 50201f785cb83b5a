#include "sunlapse/reconstruct.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "sunlapse/lookup_modes.h"
#include "sunlapse/weights.h"

namespace sunlapse {

Image indirect_from_weights(const Pack& pack, const std::vector<float>& weights,
                            bool clamp_negative, float mean_weight) {
    assert(weights.size() == pack.basis.size() &&
           "indirect_from_weights: one weight per basis image");
    Image out = pack.mean ? *pack.mean : Image(pack.width, pack.height, 3, 0.0f);
    if (pack.mean && mean_weight != 1.0f)
        for (float& v : out.pixels) v *= mean_weight;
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

glm::vec3 sample_bilinear(const Image& image, glm::vec2 position, glm::ivec2 lo, glm::ivec2 hi) {
    assert(image.channels >= 3 && "sample_bilinear: an RGB(A) image");
    const glm::vec2 p = position - 0.5f;
    const int x0 = int(std::floor(p.x)), y0 = int(std::floor(p.y));
    const float fx = p.x - float(x0), fy = p.y - float(y0);
    auto at = [&](int x, int y) {
        x = std::clamp(x, lo.x, hi.x);
        y = std::clamp(y, lo.y, hi.y);
        const std::size_t i = (std::size_t(y) * std::size_t(image.width) + std::size_t(x)) *
                              std::size_t(image.channels);
        return glm::vec3(image.pixels[i], image.pixels[i + 1], image.pixels[i + 2]);
    };
    const glm::vec3 top = (1.0f - fx) * at(x0, y0) + fx * at(x0 + 1, y0);
    const glm::vec3 bottom = (1.0f - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1);
    return (1.0f - fy) * top + fy * bottom;
}

glm::vec3 cubemap_sample(const Image& strip, const glm::vec3& direction) {
    const int n = strip.width;
    assert(strip.height == kCubeFaces * n && "cubemap_sample: a strip of 6 square faces");
    const CubeFacePosition f = cube_face_position(direction, n);
    const int top = f.face * n;
    return sample_bilinear(strip, f.position + glm::vec2(0.0f, float(top)), {0, top},
                           {n - 1, top + n - 1});
}

glm::vec3 atlas_sample(const Image& atlas, const glm::vec2& uv1) {
    return sample_bilinear(atlas, uv1 * glm::vec2(float(atlas.width), float(atlas.height)), {0, 0},
                           {atlas.width - 1, atlas.height - 1});
}

Image indirect_at(const Pack& pack, double minute) {
    const KeyframeBlend blend = keyframe_blend_at(pack.keyframe_minutes, pack.sun, minute);
    return indirect_from_weights(
        pack, weights_from(blend, pack.coefficients, pack.components(), pack.keyframes()), true,
        float(blend.keyframe_share()));
}

}  // namespace sunlapse
