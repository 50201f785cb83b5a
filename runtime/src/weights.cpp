#include "sunlapse/weights.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <optional>

#include "sunlapse/clock.h"
#include "sunlapse/render_options.h"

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

bool sun_down(const PackSunSample& s) {
    return s.irradiance == glm::vec3(0.0f);
}

// The minute of the latest dark sample at or before `minute` and later than
// `bound` (the keyframe on that side), if any; the table is in minute order.
std::optional<double> dark_before(const std::vector<PackSunSample>& sun, double minute,
                                  double bound) {
    auto s = std::upper_bound(sun.begin(), sun.end(), minute,
                              [](double x, const PackSunSample& e) { return x < e.minute; });
    while (s != sun.begin() && double((s - 1)->minute) > bound) {
        --s;
        if (sun_down(*s)) return double(s->minute);
    }
    return std::nullopt;
}

// The earliest dark sample at or after `minute` and earlier than `bound`.
std::optional<double> dark_after(const std::vector<PackSunSample>& sun, double minute,
                                 double bound) {
    for (auto s = std::lower_bound(sun.begin(), sun.end(), minute,
                                   [](const PackSunSample&e, double x) { return e.minute < x; });
         s != sun.end() && double(s->minute) < bound; ++s)
        if (sun_down(*s)) return double(s->minute);
    return std::nullopt;
}

// One end of the interpolation around a minute: a keyframe, or (keyframe -1)
// a dark sample, whose weights are zero.
struct End {
    double minute = 0;
    int keyframe = -1;
};

}  // namespace

std::vector<float> weights_at(const Pack& pack, double minute) {
    return weights_at(pack.keyframe_minutes, pack.coefficients, pack.components(), pack.sun,
                      minute);
}

KeyframeBlend keyframe_blend_at(const std::vector<int>& keys, const std::vector<PackSunSample>& sun,
                                double minute) {
    KeyframeBlend blend;
    const int T = int(keys.size());
    if (T == 0 || !std::isfinite(minute)) return blend;
    // The keyframes on either side: the last at or before `minute` and the
    // first at or after it (one and the same at a keyframe's own minute).
    const int after = int(
        std::lower_bound(keys.begin(), keys.end(), minute, [](int m, double x) { return m < x; }) -
        keys.begin());
    const int before = after < T && keys[after] == minute ? after : after - 1;
    constexpr double kNone = std::numeric_limits<double>::infinity();
    // A dark sample nearer than the keyframe on its side is that side's end.
    std::optional<End> left, right;
    if (const auto d = dark_before(sun, minute, before >= 0 ? keys[before] : -kNone))
        left = End{*d, -1};
    else if (before >= 0)
        left = End{double(keys[before]), before};
    if (const auto d = dark_after(sun, minute, after < T ? keys[after] : kNone))
        right = End{*d, -1};
    else if (after < T)
        right = End{double(keys[after]), after};
    if (!left || !right) return blend;  // the bake did not reach this minute
    const double span = right->minute - left->minute;
    blend.before = left->keyframe;
    blend.after = right->keyframe;
    blend.a = span > 0 ? std::clamp((minute - left->minute) / span, 0.0, 1.0) : 0.0;
    return blend;
}

std::vector<float> weights_from(const KeyframeBlend& blend, const std::vector<float>& coefficients,
                                int K, int T) {
    assert(coefficients.size() == std::size_t(K) * std::size_t(T) &&
           "weights_from: coefficients must be K x T");
    std::vector<float> weights(std::size_t(K), 0.0f);
    const auto coefficient = [&](int keyframe, int k) {
        return keyframe < 0
                   ? 0.0
                   : double(coefficients[std::size_t(k) * std::size_t(T) + std::size_t(keyframe)]);
    };
    for (int k = 0; k < K; ++k)
        weights[std::size_t(k)] = float((1.0 - blend.a) * coefficient(blend.before, k) +
                                        blend.a * coefficient(blend.after, k));
    return weights;
}

std::vector<float> weights_at(const std::vector<int>& keys, const std::vector<float>& coefficients,
                              int K, const std::vector<PackSunSample>& sun, double minute) {
    return weights_from(keyframe_blend_at(keys, sun, minute), coefficients, K, int(keys.size()));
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

std::string minutes_outside_warning(const Pack& pack, const std::vector<double>& minutes) {
    if (pack.sun.empty())
        return minutes.empty() ? std::string()
                               : "the pack's sun table is empty: no frame to light, so every "
                                 "minute is drawn black";
    const double first = pack.sun.front().minute, last = pack.sun.back().minute;
    std::size_t outside = 0;
    double example = 0;
    for (double m : minutes)
        if (m < first || m > last) {
            if (outside++ == 0) example = m;
        }
    if (outside == 0) return {};
    const std::string which =
        minutes.size() == 1
            ? "minute " + clock_text(example) + " lies"
            : std::to_string(outside) + " of the " + std::to_string(minutes.size()) +
                  " minutes (first " + clock_text(example) + ") " + (outside == 1 ? "lies" : "lie");
    return which + " outside the pack's frames, " + clock_text(first) + " to " + clock_text(last) +
           ": no sun, sky or indirect light there, drawn black";
}

}  // namespace sunlapse
