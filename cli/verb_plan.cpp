// sunlapse plan SPEC.json -o DIR [--plot FILE.svg] [--all]
// Reads and checks the bake spec, plans the day's sun and writes
// DIR/manifest.json (atomically: an existing manifest is replaced only once
// the new one is complete, and nothing is written when the spec is bad). A
// bake already in DIR is kept when it has the same spec and refused when it
// has another (check_existing_plan(), sunlapse/bake.h; docs/spec.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "sunlapse/bake.h"
#include "sunlapse/clock.h"
#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/plan.h"
#include "sunlapse/sun_plot.h"
#include "verbs.h"

namespace sunlapse::cli {
namespace {

namespace fs = std::filesystem;

struct PlanOptions {
    std::string spec;
    std::string out_dir;
    std::string plot;
    bool all_frames = false;
};

void print_table(const BakeSpec& spec, const Manifest& manifest, bool all_frames) {
    std::printf("%s  lat %.4f  lon %.4f  UTC%+g  %s  %zu frames, minutes %d..%d step %d\n",
                spec.date.c_str(), spec.location.latitude_deg, spec.location.longitude_deg,
                spec.location.utc_offset_hours, spec.mode.c_str(), manifest.frames.size(),
                spec.first_minute, spec.last_minute, spec.step_minutes);
    const SunEvents events = sun_events(spec.location, spec.year, spec.month, spec.day);
    auto event_line = [&](const char* what, const std::optional<double>& minute) {
        if (!minute) return;
        const SunPosition p = sun_position(spec.location, spec.year, spec.month, spec.day, *minute);
        // Rounded to the minute, as almanacs give sunrise and sunset.
        std::printf("%s %s (minute %.1f, azimuth %.1f deg)\n", what,
                    clock_text(std::round(*minute)).c_str(), *minute, p.azimuth_deg);
    };
    event_line("sunrise", events.sunrise_minute);
    event_line("sunset ", events.sunset_minute);
    if (events.midnight_sun) {
        // The almanac's midnight sun is its upper limb's; a frame is lit
        // when its centre is up (ManifestFrame::sun_up()).
        const auto dark = std::count_if(manifest.frames.begin(), manifest.frames.end(),
                                        [](const ManifestFrame& f) { return !f.sun_up(); });
        if (dark == 0)
            std::printf("midnight sun: the sun stays up all day\n");
        else
            std::printf(
                "midnight sun: the sun's upper limb stays up all day, but its centre dips "
                "below the horizon: %ld of %zu frames get no sunlight\n",
                long(dark), manifest.frames.size());
    }
    std::printf("%5s %6s %5s %8s %8s %27s %9s\n", "frame", "minute", "time", "elev_deg", "azim_deg",
                "irradiance_rgb_w_m2", "sky_scale");
    // Compact: every full hour, the first and last frame, and the frames
    // where the sun comes up or goes down.
    for (std::size_t i = 0; i < manifest.frames.size(); ++i) {
        const ManifestFrame& f = manifest.frames[i];
        const bool edge = i == 0 || i + 1 == manifest.frames.size();
        const bool turns =
            (i > 0 && manifest.frames[i - 1].sun_up() != f.sun_up()) ||
            (i + 1 < manifest.frames.size() && manifest.frames[i + 1].sun_up() != f.sun_up());
        if (!all_frames && !edge && !turns && f.minute % 60 != 0) continue;
        std::printf("%5d %6d %5s %8.3f %8.3f %8.2f %8.2f %8.2f %9.4f\n", f.index, f.minute,
                    clock_text(f.minute).c_str(), f.sun_elevation_deg, f.sun_azimuth_deg,
                    f.sun_irradiance.x, f.sun_irradiance.y, f.sun_irradiance.z, f.sky_scale);
    }
    std::printf("sky_irradiance at scale 1 (sun at %.0f deg): %.2f %.2f %.2f W/m^2\n",
                kSkyReferenceElevationDeg, manifest.sky_irradiance.x, manifest.sky_irradiance.y,
                manifest.sky_irradiance.z);
}

void run_plan(const PlanOptions& o) {
    if (!o.plot.empty()) check_output_path(o.plot, "--plot", ".svg", {{o.spec, "the spec"}});
    const BakeSpec spec = read_bake_spec(o.spec);
    const Manifest manifest = plan_day(spec);
    const fs::path manifest_path = fs::path(o.out_dir) / "manifest.json";
    check_output_path(manifest_path, "-o", {}, {{o.spec, "the spec"}});
    const ExistingPlan existing = check_existing_plan(o.out_dir, manifest, o.spec);
    // The plot first: one that cannot be written then leaves no manifest,
    // and a manifest that cannot be written takes a new plot away with it.
    FoldersMadeForOutput out_folders(o.out_dir);
    std::optional<FoldersMadeForOutput> plot_folders;
    bool plot_is_new = false;
    if (!o.plot.empty()) {
        plot_folders.emplace(fs::path(o.plot).parent_path());
        std::error_code ec;
        plot_is_new = !fs::exists(o.plot, ec);
        write_sun_plot(o.plot, spec, manifest);
    }
    if (!existing.keep) {
        try {
            write_manifest(manifest_path, manifest);
        } catch (const Error&) {
            std::error_code ec;
            if (plot_is_new) fs::remove(o.plot, ec);
            throw;
        }
    }
    out_folders.keep();
    if (plot_folders) plot_folders->keep();
    print_table(spec, manifest, o.all_frames);
    for (const std::string& w : plan_warnings(spec, manifest))
        std::cerr << "sunlapse: warning: " << w << "\n";
    if (existing.keep)
        std::printf("kept %s: planned from this spec already, with %zu rendered files\n",
                    manifest_path.string().c_str(), existing.rendered_files);
    else
        std::printf("wrote %s\n", manifest_path.string().c_str());
    if (!o.plot.empty()) std::printf("wrote %s\n", o.plot.c_str());
}

const Registration registration(10, [](CLI::App& app) {
    auto options = std::make_shared<PlanOptions>();
    CLI::App* verb =
        app.add_subcommand("plan", "Plan a day of sunlight: bake spec -> DIR/manifest.json");
    verb->add_option("spec", options->spec, "Bake spec (JSON, see docs/spec.md)")->required();
    verb->add_option("-o,--out", options->out_dir, "Output folder for manifest.json")->required();
    verb->add_option("--plot", options->plot,
                     "Also draw elevation, irradiance and sky scale (.svg)");
    verb->add_flag("--all", options->all_frames, "Print every frame, not just the hours");
    verb->callback([options] { run_plan(*options); });
});

}  // namespace
}  // namespace sunlapse::cli
