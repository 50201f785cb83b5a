#include "sunlapse/frame_inputs.h"

#include "sunlapse/weights.h"

namespace sunlapse {

FrameInputs frame_inputs_at(const Pack& pack, double minute, int terms) {
    FrameInputs in;
    in.minute = minute;
    const PackSunSample sun = sun_at(pack, minute);
    in.sun_direction = sun.direction;
    in.sun_irradiance = sun.irradiance;
    in.sky_scale = sun.sky_scale;
    in.weights = weights_at(pack, minute);
    in.terms = terms;
    return in;
}

}  // namespace sunlapse
