// The pack's irradiance probes at a minute, and the light they give an added
// object (pure: no GL). The GL path (runtime/src/gl/probe_light.cpp with
// shaders/sunlapse_probes.glsl) uploads probe_field_at()'s result and
// evaluates probe_radiance() in the fragment shader; tests compare the two.
//
// At minute m, probe p's SH (order 2, of E/pi; sunlapse/probes.h):
//     indirect_p = sum_k w_k(m) basis_k(., p)   (w_k interpolated like weights_at)
//     sky_p      = s(m) sky(., p)
// At a point x with unit normal n: trilinear interpolation of the 8 probes
// around x (clamped to the grid: outside it the nearest face's probes),
// leaving out probes inside geometry and renormalising the others' weights
// (a probe is inside geometry when its sky light is exactly zero: any point
// that light from outside reaches sees the sky, bounced if not directly;
// a coarse grid puts some probes in pillars and walls), then
//     radiance per unit albedo = max(0, indirect(x) . Y(n)) + max(0, sky(x) . Y(n))
// in the bake's units (W m^-2 sr^-1 per unit albedo, like the images); the
// renderer multiplies by the object's albedo.
#pragma once

#include <array>
#include <glm/vec3.hpp>
#include <vector>

#include "sunlapse/pack.h"

namespace sunlapse {

struct ProbeField {
    glm::vec3 origin{0.0f};
    glm::vec3 spacing_m{1.0f};
    std::array<int, 3> counts{1, 1, 1};
    std::vector<ShCoefficients> indirect;  // per probe, at the minute
    std::vector<ShCoefficients> sky;       // per probe, times s(minute)
    std::vector<float> valid;              // per probe: 1, or 0 inside geometry
};

// The pack's probes at `minute`. Asserts pack.probes.
ProbeField probe_field_at(const Pack& pack, double minute);

// The probes' light at `position_m` for `normal` (unit), per unit albedo;
// `terms` (LayerBits) picks kLayerIndirect and/or kLayerSky.
glm::vec3 probe_radiance(const ProbeField& field, const glm::vec3& position_m,
                         const glm::vec3& normal, int terms);

}  // namespace sunlapse
