#include "sunlapse/plan.h"

#include <cmath>
#include <cstdio>

#include "sunlapse/cubemap.h"
#include "sunlapse/error.h"
#include "sunlapse/gltf.h"
#include "sunlapse/probes.h"

namespace sunlapse {

std::string clock_hh_mm(double minutes) {
    const int m = ((int(std::lround(minutes)) % 1440) + 1440) % 1440;
    char text[16];
    std::snprintf(text, sizeof text, "%02d:%02d", m / 60, m % 60);
    return text;
}

ManifestFrame plan_frame(const BakeSpec& spec, int index, int minute) {
    const SunPosition sun = sun_position(spec.location, spec.year, spec.month, spec.day, minute);
    ManifestFrame f;
    f.index = index;
    f.minute = minute;
    f.sun_elevation_deg = sun.elevation_deg;
    f.sun_azimuth_deg = sun.azimuth_deg;
    f.sun_direction = sun.direction;
    f.sun_irradiance = direct_normal_irradiance_w_m2(sun.elevation_deg);
    f.sky_scale = sky_scale(sun.elevation_deg);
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
                           clock_hh_mm(spec.first_minute) + " to " + clock_hh_mm(spec.last_minute) +
                           "); every frame is dark");
    }
    return warnings;
}

}  // namespace sunlapse
