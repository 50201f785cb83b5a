// The day's sun as a picture: elevation, RGB irradiance and sky scale over
// the planned minutes (`sunlapse plan --plot`).
#pragma once

#include <filesystem>
#include <string>

#include "sunlapse/manifest.h"
#include "sunlapse/spec.h"

namespace sunlapse {

// Three stacked charts over local time: sun elevation (deg), direct-normal
// irradiance per channel (W/m^2), sky scale.
std::string sun_plot_svg(const BakeSpec& spec, const Manifest& manifest);

void write_sun_plot(const std::filesystem::path& path, const BakeSpec& spec,
                    const Manifest& manifest);

}  // namespace sunlapse
