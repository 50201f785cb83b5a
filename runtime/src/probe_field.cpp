#include "sunlapse/probe_field.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "sunlapse/uniforms.h"
#include "sunlapse/weights.h"

namespace sunlapse {

ProbeField probe_field_at(const Pack& pack, double minute) {
    assert(pack.probes && "probe_field_at: the pack has no probes");
    const PackProbes& probes = *pack.probes;
    ProbeField field;
    field.origin = probes.origin;
    field.spacing_m = probes.spacing_m;
    field.counts = probes.counts;
    const int P = probes.count();
    // The probes' coefficients, interpolated as the images' are: between the
    // keyframes, fading to zero at the night beside a sunlit run.
    const std::vector<float> w = weights_at(pack.keyframe_minutes, probes.coefficients,
                                            probes.components(), pack.sun, minute);
    const float s = sun_at(pack, minute).sky_scale;
    field.indirect.assign(std::size_t(P), ShCoefficients{});
    field.sky.assign(std::size_t(P), ShCoefficients{});
    field.valid.assign(std::size_t(P), 0.0f);
    for (int p = 0; p < P; ++p)
        for (int i = 0; i < kProbeShCoefficients; ++i)
            for (int c = 0; c < 3; ++c)
                if (probes.sky.at(i, p, c) != 0.0f) field.valid[std::size_t(p)] = 1.0f;
    for (int p = 0; p < P; ++p)
        for (int i = 0; i < kProbeShCoefficients; ++i) {
            glm::vec3 sum(0.0f);
            for (std::size_t k = 0; k < w.size(); ++k)
                sum += w[k] * glm::vec3(probes.basis[k].at(i, p, 0), probes.basis[k].at(i, p, 1),
                                        probes.basis[k].at(i, p, 2));
            field.indirect[std::size_t(p)][std::size_t(i)] = sum;
            field.sky[std::size_t(p)][std::size_t(i)] =
                s *
                glm::vec3(probes.sky.at(i, p, 0), probes.sky.at(i, p, 1), probes.sky.at(i, p, 2));
        }
    return field;
}

glm::vec3 probe_radiance(const ProbeField& field, const glm::vec3& position_m,
                         const glm::vec3& normal, int terms) {
    // Grid coordinates, clamped so that outside the grid the nearest probes light it.
    int base[3];
    float frac[3];
    for (int a = 0; a < 3; ++a) {
        const float g = std::clamp((position_m[a] - field.origin[a]) / field.spacing_m[a], 0.0f,
                                   float(field.counts[a] - 1));
        base[a] = std::min(int(std::floor(g)), std::max(field.counts[a] - 2, 0));
        frac[a] = field.counts[a] > 1 ? g - float(base[a]) : 0.0f;
    }
    ShCoefficients indirect{}, sky{};
    float total = 0.0f;
    for (int corner = 0; corner < 8; ++corner) {
        float weight = 1.0f;
        int index[3];
        for (int a = 0; a < 3; ++a) {
            const int step = (corner >> a) & 1;
            index[a] = std::min(base[a] + step, field.counts[a] - 1);
            weight *= step ? frac[a] : 1.0f - frac[a];
        }
        const std::size_t p =
            std::size_t(index[0] + field.counts[0] * (index[1] + field.counts[1] * index[2]));
        weight *= field.valid[p];
        if (weight == 0.0f) continue;
        total += weight;
        for (int i = 0; i < kProbeShCoefficients; ++i) {
            indirect[std::size_t(i)] += weight * field.indirect[p][std::size_t(i)];
            sky[std::size_t(i)] += weight * field.sky[p][std::size_t(i)];
        }
    }
    glm::vec3 out(0.0f);
    if (total == 0.0f) return out;  // every probe around is inside geometry
    for (int i = 0; i < kProbeShCoefficients; ++i) {
        indirect[std::size_t(i)] /= total;
        sky[std::size_t(i)] /= total;
    }
    if (terms & kLayerIndirect) out += glm::max(sh_evaluate(indirect, normal), glm::vec3(0.0f));
    if (terms & kLayerSky) out += glm::max(sh_evaluate(sky, normal), glm::vec3(0.0f));
    return out;
}

}  // namespace sunlapse
