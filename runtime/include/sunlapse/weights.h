// The temporal weights w_k(t) and the sun at any minute of the day, from a
// pack alone (pure: no GL). The runtime's shaders and the CPU reconstruction
// both use these, so every consumer sees the same interpolation.
//
// Weights: the pack stores c_k at T keyframes m_0 < m_1 < ... < m_{T-1}
// (minutes, possibly unevenly spaced). For m_i <= minute <= m_{i+1}:
//     a      = (minute - m_i) / (m_{i+1} - m_i)
//     w_k    = (1 - a) * c_k(m_i) + a * c_k(m_{i+1})
// and w_k = 0 for every k outside [m_0, m_{T-1}] (no keyframe there: the sun is
// down, or the bake did not cover that minute). With a single keyframe the
// weights are its coefficients at exactly that minute and zero elsewhere.
//
// Sun: the pack's per-source-frame sun table, interpolated the same way by
// minute: direction by normalised linear interpolation (nlerp; frames are a few
// minutes apart, where nlerp and slerp agree to well under a pixel of shadow),
// irradiance and sky_scale linearly. Outside the table's span the direction is
// the nearest end's and irradiance and sky_scale are zero, matching the weights.
#pragma once

#include <vector>

#include "sunlapse/pack.h"

namespace sunlapse {

// K weights (pack.components()) at `minute` (local clock minutes since midnight).
std::vector<float> weights_at(const Pack& pack, double minute);

// The sun at `minute`, interpolated from pack.sun (see above). An empty table
// gives the default PackSunSample (no sun) with `minute` rounded.
PackSunSample sun_at(const Pack& pack, double minute);

}  // namespace sunlapse
