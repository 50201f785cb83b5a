// Branch-free float math for the metric's per-pixel loops: plain arithmetic,
// selects and integer bit moves only, so the compiler can vectorize a loop
// that calls them (a libm call would keep it scalar). Accuracy: a few ulp,
// which moves only pixels that sit on a threshold to the last bit.
#pragma once

#include <bit>
#include <cstdint>

namespace sunlapse::pdiff::detail {

// Plain selects, not std::max/min: those return references, and GCC's -O2
// vectorizer then sees control flow. With NaN in a, both return b.
[[gnu::always_inline]] inline float max_inline(float a, float b) {
    return a > b ? a : b;
}
[[gnu::always_inline]] inline float min_inline(float a, float b) {
    return a < b ? a : b;
}

// 2^x. Saturates: x <= -126 gives 2^-126, x >= 127 gives about 2^127.
[[gnu::always_inline]] inline float exp2_inline(float x) {
    x = min_inline(max_inline(x, -126.0f), 127.0f);  // NaN becomes -126
    // Adding 1.5 * 2^23 rounds x to the nearest integer in the low mantissa
    // bits (valid for |x| < 2^22), giving n and the remainder f in [-0.5, 0.5].
    const float shifter = 12582912.0f;
    const float t = x + shifter;
    const std::int32_t n = std::bit_cast<std::int32_t>(t) - std::bit_cast<std::int32_t>(shifter);
    const float f = x - (t - shifter);
    // 2^f = e^(f ln 2) by its Taylor series to degree 7: the first term left
    // out is below 6e-9 relative for |f| <= 0.5.
    float p = 1.5252734e-5f;
    p = p * f + 1.5403530e-4f;
    p = p * f + 1.3333558e-3f;
    p = p * f + 9.6181291e-3f;
    p = p * f + 5.5504109e-2f;
    p = p * f + 2.4022651e-1f;
    p = p * f + 6.9314718e-1f;
    p = p * f + 1.0f;
    const float scale = std::bit_cast<float>((n + 127) << 23);
    return p * scale;
}

// log2(x) for x > 0; x <= 0 (and NaN) reads as the smallest normal float.
[[gnu::always_inline]] inline float log2_inline(float x) {
    const float smallest_normal = 1.17549435e-38f;
    x = max_inline(x, smallest_normal);  // NaN becomes smallest_normal
    const std::int32_t bits = std::bit_cast<std::int32_t>(x);
    std::int32_t exponent = (bits >> 23) - 127;
    float m = std::bit_cast<float>((bits & 0x007FFFFF) | 0x3F800000);  // [1, 2)
    // Centre the mantissa on 1 so that the series below converges fast.
    const bool high = m > 1.41421356f;
    m = high ? m * 0.5f : m;
    exponent = high ? exponent + 1 : exponent;
    // ln m = 2 atanh(s), s = (m - 1) / (m + 1), |s| <= 0.172: odd series to
    // s^9, the first term left out is below 1e-9.
    const float s = (m - 1.0f) / (m + 1.0f);
    const float s2 = s * s;
    float q = 1.0f / 9.0f;
    q = q * s2 + 1.0f / 7.0f;
    q = q * s2 + 1.0f / 5.0f;
    q = q * s2 + 1.0f / 3.0f;
    q = q * s2 + 1.0f;
    const float ln_m = 2.0f * s * q;
    return float(exponent) + ln_m * 1.44269504f;
}

[[gnu::always_inline]] inline float pow_inline(float x, float y) {
    return exp2_inline(y * log2_inline(x));
}

[[gnu::always_inline]] inline float exp_inline(float x) {
    return exp2_inline(x * 1.44269504f);
}

[[gnu::always_inline]] inline float sqrt_inline(float x) {
    return __builtin_sqrtf(x);
}

// Barten's CSF in Yee's form (see pdiff_parts.h), with e^(-B f) computed once:
// A f e^(-Bf) sqrt(1 + 0.06 e^(Bf)) = A f sqrt(e (e + 0.06)), e = e^(-Bf),
// which cannot overflow where e^(Bf) would. A and B depend on the adaptation
// luminance L only, so a pixel computes them once for all its bands. (Plain
// floats, not a struct: the vectorizer privatizes locals per lane and cannot
// do that for aggregates.)
[[gnu::always_inline]] inline float csf_a(float adaptation_cd_m2) {
    return 440.0f * pow_inline(1.0f + 0.7f / adaptation_cd_m2, -0.2f);
}
[[gnu::always_inline]] inline float csf_b(float adaptation_cd_m2) {
    return 0.3f * pow_inline(1.0f + 100.0f / adaptation_cd_m2, 0.15f);
}

[[gnu::always_inline]] inline float csf_inline(float cycles_per_degree, float a, float b) {
    const float e = exp_inline(-b * cycles_per_degree);
    return a * cycles_per_degree * sqrt_inline(e * (e + 0.06f));
}

// Daly's masking: (1 + (0.0153 (392.498 c)^0.7)^4)^(1/4)
//               = (1 + 2^(2.8 log2(392.498 c) + 4 log2 0.0153))^(1/4).
[[gnu::always_inline]] inline float masking_inline(float contrast) {
    const float log2_0_0153_times_4 = -24.121298f;  // 4 * log2(0.0153)
    const float t = 2.8f * log2_inline(392.498f * contrast) + log2_0_0153_times_4;
    return sqrt_inline(sqrt_inline(1.0f + exp2_inline(t)));
}

// Ward Larson's TVI (see pdiff_parts.h); the two power-law pieces share one
// pow through selects, the linear pieces use base 1 (pow gives exactly 1).
[[gnu::always_inline]] inline float tvi_inline(float adaptation_cd_m2) {
    const float log10_2 = 0.30103000f;
    const float l = log2_inline(adaptation_cd_m2) * log10_2;
    // Region by region from the top, each a float compare and select (bool
    // temporaries would give the vectorizer a byte type to fit). Below -3.94
    // the rod base may go negative: log2_inline clamps it, and -2.86 wins.
    const bool rods = l < -1.44f;
    const float base = rods ? 0.405f * l + 1.6f : 0.249f * l + 0.65f;
    const float power = pow_inline(base, rods ? 2.18f : 2.7f);
    float r = l < 1.9f ? power - 0.72f : l - 1.255f;
    r = l < -0.0184f ? l - 0.395f : r;
    r = rods ? power - 2.86f : r;
    r = l < -3.94f ? -2.86f : r;
    const float log2_10 = 3.32192809f;
    return exp2_inline(r * log2_10);
}

}  // namespace sunlapse::pdiff::detail
