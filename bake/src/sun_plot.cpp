#include "sunlapse/sun_plot.h"

#include <cstdio>

#include "sunlapse/clock.h"
#include "sunlapse/error.h"
#include "sunlapse/plan.h"
#include "sunlapse/svg_plot.h"

namespace sunlapse {

std::string sun_plot_svg(const BakeSpec& spec, const Manifest& manifest) {
    std::vector<double> minutes, elevation, red, green, blue, sky;
    for (const ManifestFrame& f : manifest.frames) {
        minutes.push_back(f.minute);
        elevation.push_back(f.sun_elevation_deg);
        red.push_back(f.sun_irradiance.x);
        green.push_back(f.sun_irradiance.y);
        blue.push_back(f.sun_irradiance.z);
        sky.push_back(f.sky_scale);
    }
    char where_text[96], offset_text[32];
    std::snprintf(where_text, sizeof where_text, "%s, lat %.4g, lon %.4g", spec.date.c_str(),
                  spec.location.latitude_deg, spec.location.longitude_deg);
    std::snprintf(offset_text, sizeof offset_text, "local time (UTC%+g)",
                  spec.location.utc_offset_hours);
    const std::string where = where_text;
    const double span = spec.last_minute - spec.first_minute;
    auto chart = [&](std::string title, std::string y_label) {
        SvgPlot p;
        p.title = std::move(title);
        p.x_label = offset_text;
        p.y_label = std::move(y_label);
        p.x_min = spec.first_minute;
        p.x_max = std::max<double>(spec.last_minute, spec.first_minute + 1);
        p.x_tick_step = span > 720 ? 120 : span > 240 ? 60 : span > 60 ? 15 : 5;
        p.x_tick_format = clock_text;
        return p;
    };
    SvgPlot elev = chart("Sun elevation (apparent), " + where, "elevation (deg)");
    elev.add({"elevation", "#ff7f0e", minutes, elevation});
    elev.add({"horizon", "#666", {elev.x_min.value(), elev.x_max.value()}, {0, 0}, true});
    SvgPlot irr = chart("Direct-normal irradiance, clear sky", "irradiance (W/m^2)");
    irr.add({"red", "#d62728", minutes, red});
    irr.add({"green", "#2ca02c", minutes, green});
    irr.add({"blue", "#1f77b4", minutes, blue});
    SvgPlot sky_chart = chart("Sky scale s(t) (1 at sun elevation 45 deg)", "sky scale");
    sky_chart.add({"sky scale", "#9467bd", minutes, sky});
    return svg_document({elev, irr, sky_chart}, 900, 300);
}

void write_sun_plot(const std::filesystem::path& path, const BakeSpec& spec,
                    const Manifest& manifest) {
    write_svg_file(path, sun_plot_svg(spec, manifest));
}

}  // namespace sunlapse
