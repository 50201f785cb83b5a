// Everything that changes from one minute to the next, in one GL-free struct:
// the renderer turns it into uniforms (nothing is re-uploaded), the CPU
// compositor takes the same struct, so both see identical inputs.
#pragma once

#include <glm/vec3.hpp>
#include <vector>

#include "sunlapse/pack.h"
#include "sunlapse/uniforms.h"

namespace sunlapse {

struct FrameInputs {
    double minute = 720;               // local clock minutes since midnight
    glm::vec3 sun_direction{0, 1, 0};  // unit, toward the sun, world (glTF axes)
    glm::vec3 sun_irradiance{0};       // linear RGB W/m^2 on a surface facing the sun
    float sky_scale = 0;               // s(t), the factor on the pack's sky image
    std::vector<float> weights;        // c_k(t), one per basis image (K)
    float mean_weight = 1;             // the mean image's (KeyframeBlend::keyframe_share())
    int terms = kLayerAll;             // LayerBits: which terms are drawn
};

// The pack's inputs at `minute` (weights_at and sun_at, see weights.h).
FrameInputs frame_inputs_at(const Pack& pack, double minute, int terms = kLayerAll);

// The minute of `minutes` with the most sunlight (the luminance of its
// irradiance), or with the brightest sky (s(t)) where the sun is down at all
// of them; the middle one when none has either. What a whole sequence is
// exposed for, so that it does not flicker and its bright frames do not clip,
// as the importer's judge exposes a day. `minutes` must not be empty.
double brightest_minute(const Pack& pack, const std::vector<double>& minutes);

// Every source frame's minute in the pack's sun table (the whole baked day).
std::vector<double> sun_table_minutes(const Pack& pack);

}  // namespace sunlapse
