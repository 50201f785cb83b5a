// The temporal weights w_k(t) and the sun at any minute of the day, from a
// pack alone (pure: no GL). The runtime's shaders and the CPU reconstruction
// both use these, so every consumer sees the same interpolation.
//
// Weights: the pack stores c_k at T keyframes m_0 < m_1 < ... < m_{T-1}
// (minutes, possibly unevenly spaced). For m_i <= minute <= m_{i+1}:
//     a      = (minute - m_i) / (m_{i+1} - m_i)
//     w_k    = (1 - a) * c_k(m_i) + a * c_k(m_{i+1})
// Night: a sun-table sample whose sun is down (zero irradiance) has no
// indirect light, so it stands as a keyframe of zero weights wherever it lies
// nearer to `minute` than the keyframe on its side. The indirect light fades
// in from the last such sample before a sunlit run's first keyframe, and out
// to the first one after its last, as sun_at's irradiance does; a night
// between two sunlit runs holds none. Otherwise w_k = 0 for every k outside
// [m_0, m_{T-1}] (the bake did not cover that minute): a single keyframe
// without dark samples beside it gives its coefficients at exactly its minute
// and zero elsewhere.
//
// Sun: the pack's per-source-frame sun table, interpolated the same way by
// minute: direction by normalised linear interpolation (nlerp; frames are a few
// minutes apart, where nlerp and slerp agree to well under a pixel of shadow),
// irradiance and sky_scale linearly. Outside the table's span the direction is
// the nearest end's and irradiance and sky_scale are zero, matching the weights.
#pragma once

#include <string>
#include <vector>

#include "sunlapse/pack.h"

namespace sunlapse {

// K weights (pack.components()) at `minute` (local clock minutes since midnight).
std::vector<float> weights_at(const Pack& pack, double minute);

// The same interpolation of any K x T coefficients over the pack's keyframes
// and its sun table's night: the irradiance probes' own (probe_field.h) fade
// in and out with the images'.
std::vector<float> weights_at(const std::vector<int>& keyframe_minutes,
                              const std::vector<float>& coefficients, int K,
                              const std::vector<PackSunSample>& sun, double minute);

// The two ends of that interpolation at `minute`: the one before it and the
// one after, each a keyframe (its index) or -1: a dark sample of the sun
// table, whose light is zero, or no end at all where the bake did not reach
// the minute (both -1). `a` is the minute's fraction of the way from the
// first to the second. weights_at() is (1 - a) c_k(before) + a c_k(after);
// the two-frame path blends the two keyframes' full images the same way.
struct KeyframeBlend {
    int before = -1;
    int after = -1;
    double a = 0.0;
    // The share of the two ends that are keyframes: 1 between keyframes,
    // (1 - a) or a beside a dark sample, 0 where the bake did not reach. A
    // mean-centred pack's mean image takes this weight, so that its night is
    // dark as the interpolation of its keyframes is.
    double keyframe_share() const { return (before >= 0 ? 1.0 - a : 0.0) + (after >= 0 ? a : 0.0); }
};
KeyframeBlend keyframe_blend_at(const std::vector<int>& keyframe_minutes,
                                const std::vector<PackSunSample>& sun, double minute);
// weights_at()'s K weights for an interpolation already found, over K x T
// coefficients: (1 - a) c_k(before) + a c_k(after), a dark end's c_k = 0.
std::vector<float> weights_from(const KeyframeBlend& blend, const std::vector<float>& coefficients,
                                int K, int T);

// The sun at `minute`, interpolated from pack.sun (see above). An empty table
// gives the default PackSunSample (no sun) with `minute` rounded.
PackSunSample sun_at(const Pack& pack, double minute);

// Outside the pack's sun table (its first to its last frame) there is no sun,
// no sky and no indirect light: the frame is black. A warning saying which
// of `minutes` lie there ("2 of 3 minutes lie outside the pack's frames, 12:00
// to 13:00: ..."), or "" when none does; with no sun table at all, that
// every minute is black.
std::string minutes_outside_warning(const Pack& pack, const std::vector<double>& minutes);

}  // namespace sunlapse
