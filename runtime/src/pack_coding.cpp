#include "sunlapse/pack_coding.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "sunlapse/error.h"

namespace sunlapse {

namespace {

// Half floats are the integers themselves, spaced by one, in [1024, 2048)
// (the range ZIP's predictor follows), and exact integers from 0 up.
constexpr int kCodedLow = 1024;
constexpr int kCodedSpan = 1024;
constexpr int kCodedEnd = 2048;  // stored values in [0, 2048)
// Colour ratios are sixteenths in [-16, 16]: exact in float, and a product
// with any |n_G| < 2^24 is exact in int64.
constexpr int kRatioDenominator = 16;
constexpr float kMaxRatio = 16.0f;
// q's exponent range: far beyond any step a pack quantises to (1/2048 for a
// basis, 1/16 .. 1/4096 for a sky), and n q stays a normal float.
constexpr int kMinStepExponent = -40;
constexpr int kMaxStepExponent = 20;
// |n| below 2^24: exact in float, so n q is exact too.
constexpr std::int64_t kMaxInteger = std::int64_t(1) << 24;
constexpr std::size_t kCodingSize = 6;

// round(i n / 16), half away from zero, in integers (writer and reader must
// agree to the last bit).
std::int64_t predicted(int ratio_sixteenths, std::int64_t n_green) {
    const std::int64_t p = std::int64_t(ratio_sixteenths) * n_green;
    const std::int64_t magnitude = (std::llabs(p) + kRatioDenominator / 2) / kRatioDenominator;
    return p < 0 ? -magnitude : magnitude;
}

// The exponent of the largest power of two that divides v (v != 0, finite).
int lowest_bit_exponent(float v) {
    int e = 0;
    const float f = std::frexp(std::abs(v), &e);  // v = f 2^e, f in [0.5, 1)
    auto m = std::uint32_t(std::ldexp(f, 24));    // exact: float has 24 bits
    int zeros = 0;
    while ((m & 1u) == 0) {
        m >>= 1;
        ++zeros;
    }
    return e - 24 + zeros;
}

// The offset of a channel whose coded integers span [lo, hi] (hi - lo <
// 2048). Within 1024 values: zero at 1024 + 128 + 256 j where the span fits
// around it, so that small integers of either sign share the half's high
// byte, else the span's low end at 1024. Wider: the high end at 2047, the
// low end below 1024.
std::int64_t offset_for(std::int64_t lo, std::int64_t hi) {
    if (hi - lo >= kCodedSpan) return kCodedEnd - 1 - hi;
    for (int zero = 128; zero < kCodedSpan; zero += 256)
        if (lo + zero >= 0 && hi + zero < kCodedSpan) return kCodedLow + zero;
    return kCodedLow - lo;
}

// "pixel (x, y)" of pixel index p in an image `width` wide, as errors name it.
std::string pixel_name(std::size_t p, int width) {
    return "pixel (" + std::to_string(p % std::size_t(width)) + ", " +
           std::to_string(p / std::size_t(width)) + ")";
}

}  // namespace

std::optional<IntegerCodedImage> integer_coded(const Image& image) {
    if (image.channels != 3 || image.pixels.empty()) return std::nullopt;
    int exponent = kMaxStepExponent;
    for (float v : image.pixels) {
        if (!std::isfinite(v)) return std::nullopt;
        if (v != 0.0f) exponent = std::min(exponent, lowest_bit_exponent(v));
    }
    if (exponent < kMinStepExponent) return std::nullopt;

    const std::size_t P = image.pixel_count();
    std::vector<std::int64_t> n(image.pixels.size());
    for (std::size_t i = 0; i < n.size(); ++i) {
        n[i] = std::llround(std::ldexp(image.pixels[i], -exponent));  // exact
        if (std::llabs(n[i]) >= kMaxInteger) return std::nullopt;
    }

    // Least-squares ratios of red and blue to green, in sixteenths.
    double gg = 0, rg = 0, bg = 0;
    for (std::size_t p = 0; p < P; ++p) {
        const double g = double(n[3 * p + 1]);
        gg += g * g;
        rg += double(n[3 * p]) * g;
        bg += double(n[3 * p + 2]) * g;
    }
    auto sixteenths = [&](double cross) {
        if (gg == 0) return 0;
        const double a = std::clamp(cross / gg, -double(kMaxRatio), double(kMaxRatio));
        return int(std::lround(a * kRatioDenominator));
    };
    const std::array<int, 3> ratio = {sixteenths(rg), 0, sixteenths(bg)};

    std::vector<std::int64_t> residual(n.size());
    std::array<std::int64_t, 3> lo{}, hi{};
    lo.fill(kMaxInteger);
    hi.fill(-kMaxInteger);
    for (std::size_t p = 0; p < P; ++p)
        for (int c = 0; c < 3; ++c) {
            const std::int64_t r = n[3 * p + c] - (c == 1 ? 0 : predicted(ratio[c], n[3 * p + 1]));
            residual[3 * p + c] = r;
            lo[c] = std::min(lo[c], r);
            hi[c] = std::max(hi[c], r);
        }
    for (int c = 0; c < 3; ++c)
        if (hi[c] - lo[c] >= kCodedEnd) return std::nullopt;

    // The integers' sign: m = sign n. Negating them negates every residual
    // (the prediction rounds symmetrically), and a channel wider than 1024
    // values keeps its high end in [1024, 2048): the sign that puts more
    // values there (a sky's many dark pixels rather than its few bright ones).
    auto offsets_for = [&](int sign) {
        std::array<std::int64_t, 3> offset{};
        for (int c = 0; c < 3; ++c)
            offset[c] = sign > 0 ? offset_for(lo[c], hi[c]) : offset_for(-hi[c], -lo[c]);
        return offset;
    };
    auto below_linear = [&](int sign) {
        const std::array<std::int64_t, 3> offset = offsets_for(sign);
        std::size_t count = 0;
        for (std::size_t i = 0; i < residual.size(); ++i)
            count += sign * residual[i] + offset[i % 3] < kCodedLow;
        return count;
    };
    const int sign = below_linear(-1) < below_linear(+1) ? -1 : +1;
    const std::array<std::int64_t, 3> offset = offsets_for(sign);
    for (std::int64_t o : offset)
        if (std::llabs(o) > kMaxInteger) return std::nullopt;  // as the reader bounds it

    IntegerCodedImage coded;
    coded.stored = Image(image.width, image.height, 3);
    for (std::size_t i = 0; i < residual.size(); ++i)
        coded.stored.pixels[i] = float(sign * residual[i] + offset[i % 3]);
    coded.coding = {float(sign) * std::ldexp(1.0f, exponent),
                    float(ratio[0]) / kRatioDenominator,
                    float(ratio[2]) / kRatioDenominator,
                    float(offset[0]),
                    float(offset[1]),
                    float(offset[2])};
    return coded;
}

Image integer_decoded(const Image& stored, const std::vector<float>& coding,
                      const std::string& where) {
    auto fail = [&](const std::string& what) -> void {
        throw Error(where + ": integer coding " + what);
    };
    if (coding.size() != kCodingSize)
        fail("has " + std::to_string(coding.size()) + " values, expected " +
             std::to_string(kCodingSize) + " (q, a_R, a_B, o_R, o_G, o_B)");
    for (float v : coding)
        if (!std::isfinite(v)) fail("has a non-finite value");
    const float q = coding[0];  // +-2^e: the sign is the integers'
    int exponent = 0;
    if (q == 0 || std::frexp(std::abs(q), &exponent) != 0.5f || exponent - 1 < kMinStepExponent ||
        exponent - 1 > kMaxStepExponent)
        fail("step " + format_number(q) + " is not a power of two (or its negative) in 2^" +
             std::to_string(kMinStepExponent) + "..2^" + std::to_string(kMaxStepExponent));
    std::array<int, 3> ratio{};
    for (int c : {0, 2}) {
        const float a = coding[c == 0 ? 1 : 2];
        const float scaled = a * kRatioDenominator;
        if (std::abs(a) > kMaxRatio || scaled != std::floor(scaled))
            fail("colour ratio " + format_number(a) + " is not a sixteenth in [-16, 16]");
        ratio[c] = int(scaled);
    }
    std::array<std::int64_t, 3> offset{};
    for (int c = 0; c < 3; ++c) {
        const float o = coding[3 + c];
        if (o != std::floor(o) || std::abs(o) > float(kMaxInteger))
            fail("offset " + format_number(o) + " is not an integer within 2^24");
        offset[c] = std::int64_t(o);
    }
    if (stored.channels != 3)
        fail("on a part with " + std::to_string(stored.channels) + " channels");

    Image image(stored.width, stored.height, 3);
    for (std::size_t p = 0; p < stored.pixel_count(); ++p) {
        std::array<std::int64_t, 3> r{};
        for (int c = 0; c < 3; ++c) {
            const float s = stored.pixels[3 * p + c];
            const bool integer = s >= 0 && s < kCodedEnd && s == float(int(s));
            if (!integer)
                throw Error(where + ": coded value " + format_number(s) + " at " +
                            pixel_name(p, stored.width) + " is not an integer in [0, 2048)");
            r[c] = std::int64_t(s) - offset[c];
        }
        const std::int64_t green = r[1];
        for (int c = 0; c < 3; ++c) {
            const std::int64_t n = c == 1 ? green : r[c] + predicted(ratio[c], green);
            if (std::llabs(n) >= kMaxInteger)
                throw Error(where + ": coded value at " + pixel_name(p, stored.width) +
                            " decodes beyond 2^24 steps");
            // Exact: q is +-a power of two; a zero is +0 whatever q's sign, as
            // the writer stores zeros.
            image.pixels[3 * p + c] = n == 0 ? 0.0f : float(n) * q;
        }
    }
    return image;
}

}  // namespace sunlapse
