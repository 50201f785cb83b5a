#include "sunlapse/basis_quantization.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sunlapse/error.h"

namespace sunlapse {

namespace {

// Floyd-Steinberg over one image in units of the step: n = round(v / step +
// carried error), the remainder to the right (7/16) and the row below (3, 5, 1 / 16).
void diffuse_to_steps(Image& b, double step) {
    const int w = b.width, h = b.height, channels = b.channels;
    std::vector<double> carry(std::size_t(w + 2) * 2 * std::size_t(channels), 0.0);
    auto at = [&](int row, int x, int c) -> double& {
        return carry[(std::size_t(row & 1) * std::size_t(w + 2) + std::size_t(x + 1)) *
                         std::size_t(channels) +
                     std::size_t(c)];
    };
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < channels; ++c) at(y + 1, x, c) = 0;
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < channels; ++c) {
                const double target = double(b.at(x, y, c)) / step + at(y, x, c);
                const double n = std::clamp(std::round(target), double(-kHalfExactIntegers),
                                            double(kHalfExactIntegers));
                const double e = target - n;
                if (x + 1 < w) at(y, x + 1, c) += e * 7.0 / 16.0;
                at(y + 1, x - 1, c) += e * 3.0 / 16.0;
                at(y + 1, x, c) += e * 5.0 / 16.0;
                at(y + 1, x + 1, c) += e * 1.0 / 16.0;
                b.at(x, y, c) = float(n / double(kHalfExactIntegers));
            }
    }
}

}  // namespace

BasisQuantization quantized_basis(const Pack& pack, double change, BasisRounding rounding) {
    BasisQuantization out{pack, 0};
    if (!(change > 0)) return out;
    const int T = pack.keyframes();
    for (int k = 0; k < pack.components(); ++k) {
        float* c = out.pack.coefficients.data() + std::size_t(k) * std::size_t(T);
        double c_squares = 0;
        for (int t = 0; t < T; ++t) c_squares += double(c[t]) * double(c[t]);
        const double c_rms = std::sqrt(c_squares / double(T));
        Image& b = out.pack.basis[std::size_t(k)];
        double peak = 0;
        for (float v : b.pixels) peak = std::max(peak, std::abs(double(v)));
        if (c_rms == 0 || peak == 0) continue;
        const double step = change / c_rms;
        if (peak / step > kHalfExactIntegers) continue;
        if (rounding == BasisRounding::Diffused)
            diffuse_to_steps(b, step);
        else
            for (float& v : b.pixels)
                v = float(std::round(double(v) / step) / double(kHalfExactIntegers));
        for (int t = 0; t < T; ++t) c[t] = float(double(c[t]) * step * kHalfExactIntegers);
        ++out.quantized_components;
    }
    return out;
}

Image quantized_sky(const Image& sky, double step) {
    int exponent = 0;
    if (!(step > 0) || std::frexp(step, &exponent) != 0.5)
        throw Error("quantized_sky: the step must be a power of two, got " + std::to_string(step));
    Image out = sky;
    for (float& v : out.pixels) v = float(std::round(double(v) / step) * step);
    return out;
}

}  // namespace sunlapse
