#include "sunlapse/tonemap.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sunlapse/error.h"

namespace sunlapse {

float aces_tone(float x) {
    return (x * (2.51f * x + 0.03f)) / (x * (2.43f * x + 0.59f) + 0.14f);
}

float aces_tone_inverse(float level) {
    // tone(x) = y  <=>  (2.51 - 2.43 y) x^2 + (0.03 - 0.59 y) x - 0.14 y = 0;
    // for y in [0, 1) the leading coefficient is positive and the constant
    // term is not, so the larger root is the one non-negative solution.
    const double y = std::clamp(double(level), 0.0, 0.999999);
    const double a = 2.51 - 2.43 * y;
    const double b = 0.03 - 0.59 * y;
    const double c = -0.14 * y;
    return float((-b + std::sqrt(b * b - 4.0 * a * c)) / (2.0 * a));
}

namespace {

float encode_display(float linear_value, float exposure) {
    float x = exposure * linear_value;
    if (!(x > 0.0f)) x = 0.0f;  // negatives and NaN are black
    if (std::isinf(x)) return 1.0f;
    const float tone = std::clamp(aces_tone(x), 0.0f, 1.0f);
    return std::pow(tone, 1.0f / kDisplayGamma);
}

}  // namespace

Image display_from_linear(const Image& linear, float exposure) {
    Image display = linear;
    const bool has_alpha = linear.channels == 4;
    const int colour_channels = has_alpha ? 3 : linear.channels;
    const std::size_t n = linear.pixel_count();
    for (std::size_t i = 0; i < n; ++i) {
        float* p = display.pixels.data() + i * std::size_t(linear.channels);
        for (int c = 0; c < colour_channels; ++c) p[c] = encode_display(p[c], exposure);
        if (has_alpha) p[3] = std::isnan(p[3]) ? 0.0f : std::clamp(p[3], 0.0f, 1.0f);
    }
    return display;
}

float auto_exposure(const Image& linear, double percentile) {
    if (!(percentile > 0.0 && percentile <= 1.0))
        throw Error("auto exposure: percentile " + format_number(percentile) +
                    " is outside (0, 1]");
    const std::size_t n = linear.pixel_count();
    if (n == 0 || linear.channels <= 0) throw Error("auto exposure: the image is empty");
    std::vector<float> values(n);
    for (std::size_t i = 0; i < n; ++i) {
        const float* p = linear.pixels.data() + i * std::size_t(linear.channels);
        float y = linear.channels >= 3 ? luminance(p[0], p[1], p[2]) : p[0];
        if (!(y > 0.0f)) y = 0.0f;
        values[i] = y;
    }
    // Nearest-rank percentile: the smallest value with at least that share of
    // pixels at or below it.
    const std::size_t rank = std::size_t(std::ceil(percentile * double(n)));
    const std::size_t index = std::min(n - 1, rank == 0 ? 0 : rank - 1);
    std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(index), values.end());
    const float level = values[index];
    if (!(level > 0.0f) || std::isinf(level)) return 1.0f;
    return aces_tone_inverse(kAutoExposureToneLevel) / level;
}

}  // namespace sunlapse
