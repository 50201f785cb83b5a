#include "sunlapse/frame_inputs.h"

#include <utility>

#include "sunlapse/tonemap.h"
#include "sunlapse/weights.h"

namespace sunlapse {

FrameInputs frame_inputs_at(const Pack& pack, double minute, int terms) {
    FrameInputs in;
    in.minute = minute;
    const PackSunSample sun = sun_at(pack, minute);
    in.sun_direction = sun.direction;
    in.sun_irradiance = sun.irradiance;
    in.sky_scale = sun.sky_scale;
    // One search for the keyframes around the minute, for both weights.
    const KeyframeBlend blend = keyframe_blend_at(pack.keyframe_minutes, pack.sun, minute);
    in.weights = weights_from(blend, pack.coefficients, pack.components(), pack.keyframes());
    in.mean_weight = float(blend.keyframe_share());
    in.terms = terms;
    return in;
}

double brightest_minute(const Pack& pack, const std::vector<double>& minutes) {
    const auto light = [&](double minute) {
        const PackSunSample sun = sun_at(pack, minute);
        const glm::vec3 e = sun.irradiance;
        return std::pair(luminance(e.x, e.y, e.z), sun.sky_scale);
    };
    double best = minutes[minutes.size() / 2];
    auto most = light(best);
    for (double m : minutes)
        if (const auto l = light(m); l > most) best = m, most = l;
    return best;
}

std::vector<double> sun_table_minutes(const Pack& pack) {
    std::vector<double> minutes;
    minutes.reserve(pack.sun.size());
    for (const PackSunSample& s : pack.sun) minutes.push_back(s.minute);
    return minutes;
}

}  // namespace sunlapse
