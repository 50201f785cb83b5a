#include "sunlapse/weights.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cassert>
#include <cmath>

namespace sunlapse {

namespace {

// The bracketing pair for `minute` in an increasing sequence of `count` values:
// i with value(i) <= minute <= value(i + 1), and the fraction a between them.
// Returns false when minute lies outside [value(0), value(count - 1)].
template <typename ValueAt>
bool bracket(int count, double minute, ValueAt value, int* i, double* a) {
    if (count == 0 || !(minute >= value(0)) || !(minute <= value(count - 1))) return false;
    if (count == 1) {
        *i = 0;
        *a = 0.0;
        return true;
    }
    // First index whose value exceeds minute, then step back into the interval.
    int lo = 0, hi = count - 1;
    while (hi - lo > 1) {
        const int mid = (lo + hi) / 2;
        if (value(mid) <= minute)
            lo = mid;
        else
            hi = mid;
    }
    *i = lo;
    const double span = value(hi) - value(lo);
    *a = span > 0 ? std::clamp((minute - value(lo)) / span, 0.0, 1.0) : 0.0;
    return true;
}

}  // namespace

std::vector<float> weights_at(const Pack& pack, double minute) {
    const int K = pack.components();
    const int T = pack.keyframes();
    assert(pack.coefficients.size() == std::size_t(K) * std::size_t(T) &&
           "weights_at: coefficients must be K x T");
    std::vector<float> weights(std::size_t(K), 0.0f);
    int i = 0;
    double a = 0;
    if (!bracket(
            T, minute, [&](int t) { return double(pack.keyframe_minutes[t]); }, &i, &a))
        return weights;
    const int j = std::min(i + 1, T - 1);
    for (int k = 0; k < K; ++k) {
        const double c0 = pack.coefficients[std::size_t(k) * T + i];
        const double c1 = pack.coefficients[std::size_t(k) * T + j];
        weights[k] = float((1.0 - a) * c0 + a * c1);
    }
    return weights;
}

PackSunSample sun_at(const Pack& pack, double minute) {
    const auto& table = pack.sun;
    const int n = int(table.size());
    PackSunSample sample;
    sample.minute = int(std::lround(minute));
    if (n == 0) return sample;
    int i = 0;
    double a = 0;
    if (!bracket(
            n, minute, [&](int s) { return double(table[s].minute); }, &i, &a)) {
        sample.direction =
            minute < table.front().minute ? table.front().direction : table.back().direction;
        sample.irradiance = glm::vec3(0.0f);
        sample.sky_scale = 0.0f;
        return sample;
    }
    const PackSunSample& s0 = table[i];
    const PackSunSample& s1 = table[std::min(i + 1, n - 1)];
    const float af = float(a);
    const glm::vec3 d = (1.0f - af) * s0.direction + af * s1.direction;
    const float length = glm::length(d);
    // Opposite directions (never within one bake step) would cancel; keep the nearer one.
    sample.direction = length > 1e-6f ? d / length : (af < 0.5f ? s0.direction : s1.direction);
    sample.irradiance = (1.0f - af) * s0.irradiance + af * s1.irradiance;
    sample.sky_scale = (1.0f - af) * s0.sky_scale + af * s1.sky_scale;
    return sample;
}

}  // namespace sunlapse
