#include "sunlapse/plan.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>

#include "sunlapse/clock.h"
#include "sunlapse/cubemap.h"
#include "sunlapse/error.h"
#include "sunlapse/gltf.h"
#include "sunlapse/probes.h"

namespace sunlapse {

ManifestFrame planned_sun(const Location& where, const CivilDate& date, int minute) {
    const SunPosition sun = sun_position(where, date.year, date.month, date.day, minute);
    ManifestFrame f;
    f.minute = minute;
    f.sun_elevation_deg = sun.elevation_deg;
    f.sun_azimuth_deg = sun.azimuth_deg;
    f.sun_direction = sun.direction;
    f.sun_irradiance = direct_normal_irradiance_w_m2(sun.elevation_deg);
    f.sky_scale = sky_scale(sun.elevation_deg);
    return f;
}

ManifestFrame plan_frame(const BakeSpec& spec, int index, int minute) {
    ManifestFrame f = planned_sun(spec.location, {spec.year, spec.month, spec.day}, minute);
    f.index = index;
    return f;
}

Manifest plan_day(const BakeSpec& spec) {
    Manifest m;
    m.format_version = kManifestFormatVersion;
    m.spec_hash = spec_hash(spec);
    m.scene = spec.scene.string();
    m.camera = spec.camera;
    m.mode = spec.mode;
    m.location = spec.location;
    m.date = spec.date;
    m.width = spec.width;
    // A cubemap's images are strips of its six N x N faces, one under another
    // (docs/cubemap.md): the manifest's size is what every image file holds.
    m.height = spec.mode == "cubemap" ? kCubeFaces * spec.height : spec.height;
    m.renderer = spec.renderer;
    m.samples = spec.samples;
    m.bounces = spec.bounces;
    m.sky_samples = spec.sky_samples.value_or(
        default_sky_samples(spec.samples, int(spec.frame_minutes().size())));
    m.sky_irradiance = sky_irradiance_at_scale_one_w_m2();
    if (spec.mode == "atlas") {
        // The bake writes it before any frame (bake_scripts/blender_atlas.py).
        m.atlas_scene = kAtlasScenePath;
        m.atlas_texels_per_meter = spec.atlas_texels_per_meter.value_or(0.0);
    }
    if (spec.probe_spacing_m) {  // the grid fills the scene's bounds (docs/probes.md)
        const GltfScene scene = load_gltf(spec.scene, /*geometry=*/false);
        m.probes = probe_grid_in_bounds(scene.bounds_min, scene.bounds_max, *spec.probe_spacing_m);
    }
    const std::vector<int> minutes = spec.frame_minutes();
    for (std::size_t i = 0; i < minutes.size(); ++i)
        m.frames.push_back(plan_frame(spec, int(i), minutes[i]));
    return m;
}

namespace {

// The runtime's sun between two frames is the normalised interpolation of
// their directions (weights.h, sun_at()), a great circle where the sun keeps
// to its day's small circle: close for a step of minutes, not of hours.
// Beyond 1 degree (two sun diameters; a shadow 3 m from its caster moves
// 5 cm) the plan says so, naming the worst minute.
constexpr double kSunPathWarningDeg = 1.0;

std::string sun_path_warning(const BakeSpec& spec, const Manifest& manifest) {
    double worst_deg = 0, worst_minute = 0;
    for (std::size_t i = 1; i < manifest.frames.size(); ++i) {
        const ManifestFrame& a = manifest.frames[i - 1];
        const ManifestFrame& b = manifest.frames[i];
        if (!a.sun_up() || !b.sun_up()) continue;
        for (const double t : {0.25, 0.5, 0.75}) {
            const double minute = a.minute + t * (b.minute - a.minute);
            const glm::dvec3 blend = (1 - t) * a.sun_direction + t * b.sun_direction;
            if (glm::length(blend) < 1e-9) continue;
            const glm::dvec3 truth =
                sun_position(spec.location, spec.year, spec.month, spec.day, minute).direction;
            const double cosine = std::clamp(glm::dot(glm::normalize(blend), truth), -1.0, 1.0);
            const double deg = std::acos(cosine) * 180.0 / M_PI;
            if (deg > worst_deg) worst_deg = deg, worst_minute = minute;
        }
    }
    if (worst_deg <= kSunPathWarningDeg) return {};
    char text[64];
    std::snprintf(text, sizeof text, "%.1f", worst_deg);
    return "minutes.step " + std::to_string(spec.step_minutes) +
           ": between frames the runtime's sun, interpolated from them, strays up to " + text +
           " degrees from the sun's path (worst at " + clock_text(worst_minute) +
           "); a smaller step keeps it closer";
}

}  // namespace

std::vector<std::string> plan_warnings(const BakeSpec& spec, const Manifest& manifest) {
    std::vector<std::string> warnings;
    bool any_up = false;
    for (const ManifestFrame& f : manifest.frames) any_up = any_up || f.sun_up();
    const SunEvents events = sun_events(spec.location, spec.year, spec.month, spec.day);
    if (events.polar_night) {
        warnings.push_back("polar night: the sun does not rise on " + spec.date + " at latitude " +
                           format_number(spec.location.latitude_deg) +
                           "; every frame is dark (no sun, no sky)");
    } else if (!any_up) {
        warnings.push_back("the sun is below the horizon in every frame (minutes " +
                           clock_text(spec.first_minute) + " to " + clock_text(spec.last_minute) +
                           "); every frame is dark");
    }
    if (const std::string stray = sun_path_warning(spec, manifest); !stray.empty())
        warnings.push_back(stray);
    return warnings;
}

}  // namespace sunlapse
