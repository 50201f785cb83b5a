#include "sunlapse/basis_quantization.h"

#include <algorithm>
#include <cmath>

namespace sunlapse {

BasisQuantization quantized_basis(const Pack& pack, double max_change) {
    BasisQuantization out{pack, 0};
    if (!(max_change > 0)) return out;
    const int T = pack.keyframes();
    for (int k = 0; k < pack.components(); ++k) {
        float* c = out.pack.coefficients.data() + std::size_t(k) * std::size_t(T);
        double c_max = 0;
        for (int t = 0; t < T; ++t) c_max = std::max(c_max, std::abs(double(c[t])));
        Image& b = out.pack.basis[std::size_t(k)];
        double peak = 0;
        for (float v : b.pixels) peak = std::max(peak, std::abs(double(v)));
        if (c_max == 0 || peak == 0) continue;
        const double step = max_change / c_max;
        if (peak / step > kHalfExactIntegers) continue;
        for (float& v : b.pixels)
            v = float(std::round(double(v) / step) / double(kHalfExactIntegers));
        for (int t = 0; t < T; ++t) c[t] = float(double(c[t]) * step * kHalfExactIntegers);
        ++out.quantized_components;
    }
    return out;
}

}  // namespace sunlapse
