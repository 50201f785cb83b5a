// Planning a day: frames and their sun, the manifest's JSON round trip and
// its errors, warnings for polar night, and the plot.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <glm/geometric.hpp>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "mini_gltf.h"
#include "sunlapse/clock.h"
#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/plan.h"
#include "sunlapse/svg_plot.h"
#include "test_support.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json day_spec(double latitude, double longitude, double utc_offset, const std::string& date,
              int step = 5) {
    return {{"scene", "room.gltf"},
            {"camera", "ViewCamera"},
            {"location",
             {{"latitude", latitude}, {"longitude", longitude}, {"utc_offset_hours", utc_offset}}},
            {"date", date},
            {"minutes", {{"first", 0}, {"last", 1435}, {"step", step}}},
            {"image", {{"width", 64}, {"height", 48}}},
            {"render", {{"renderer", "povray"}, {"samples", 4}, {"bounces", 1}}},
            {"mode", "screen"}};
}

BakeSpec parse(const json& j) {
    return parse_bake_spec(j.dump(), "/scenes", "spec.json", /*check_scene=*/false);
}

BakeSpec kolding_solstice() {
    return parse(day_spec(55.49, 9.47, 2, "2024-06-21"));
}

// PyEphem's sunrise and sunset for a place and date (tests/data/sunrise_reference.tsv).
std::pair<double, double> reference_sun_events(double latitude, const std::string& date) {
    std::ifstream in(test::source_root() / "tests" / "data" / "sunrise_reference.tsv");
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream s(line);
        double lat, lon, offset;
        std::string d, rise, set;
        if (!(s >> lat >> lon >> offset >> d >> rise >> set)) continue;
        if (std::abs(lat - latitude) < 1e-3 && d == date) return {std::stod(rise), std::stod(set)};
    }
    ADD_FAILURE() << "no reference row for " << latitude << " " << date;
    return {0, 0};
}

TEST(Plan, OneFramePerStepWithTheSpecsEssentials) {
    const BakeSpec spec = kolding_solstice();
    const Manifest m = plan_day(spec);
    ASSERT_EQ(m.frames.size(), 288u);  // 0, 5, ..., 1435
    for (std::size_t i = 0; i < m.frames.size(); ++i) {
        EXPECT_EQ(m.frames[i].index, int(i));
        EXPECT_EQ(m.frames[i].minute, int(i) * 5);
        EXPECT_NEAR(glm::length(m.frames[i].sun_direction), 1.0, 1e-12);
        EXPECT_TRUE(m.frames[i].direct.empty());
    }
    EXPECT_EQ(m.format_version, kManifestFormatVersion);
    EXPECT_EQ(m.spec_hash, spec_hash(spec));
    EXPECT_EQ(m.scene, "/scenes/room.gltf");
    EXPECT_EQ(m.camera, "ViewCamera");
    EXPECT_EQ(m.date, "2024-06-21");
    EXPECT_EQ(m.width, 64);
    EXPECT_EQ(m.height, 48);
    EXPECT_EQ(m.renderer, "povray");
    EXPECT_EQ(m.mode, "screen");
    EXPECT_DOUBLE_EQ(m.location.latitude_deg, 55.49);
    EXPECT_EQ(m.sky_irradiance, sky_irradiance_at_scale_one_w_m2());
}

TEST(Plan, FramesCarryTheSunOfTheirMinute) {
    const BakeSpec spec = kolding_solstice();
    const Manifest m = plan_day(spec);
    const ManifestFrame& f = m.frames[150];  // 12:30
    const SunPosition p = sun_position(spec.location, 2024, 6, 21, f.minute);
    EXPECT_EQ(f.sun_elevation_deg, p.elevation_deg);
    EXPECT_EQ(f.sun_azimuth_deg, p.azimuth_deg);
    EXPECT_EQ(f.sun_irradiance, direct_normal_irradiance_w_m2(p.elevation_deg));
    EXPECT_EQ(f.sky_scale, sky_scale(p.elevation_deg));
    // Night frames: no sun, no sky.
    EXPECT_FALSE(m.frames[0].sun_up());
    EXPECT_EQ(m.frames[0].sky_scale, 0.0);
}

TEST(Plan, KoldingSolsticeSunriseAndSunsetAreSensible) {
    // PyEphem puts sunrise at 04:39 and sunset at 22:09 local (CEST) in
    // Kolding (Copenhagen, 3 degrees east, sees 04:25 and 21:57).
    const auto [rise, set] = reference_sun_events(55.49, "2024-06-21");
    // These two guard the reference file itself (a regenerated TSV must still
    // say 04:39 and 22:09); the planner is checked against it below.
    EXPECT_NEAR(rise, 4 * 60 + 39, 1.0);
    EXPECT_NEAR(set, 22 * 60 + 9, 1.0);
    const Manifest m = plan_day(kolding_solstice());
    int first_lit = -1, last_lit = -1;
    for (const ManifestFrame& f : m.frames) {
        if (!f.sun_up()) continue;
        if (first_lit < 0) first_lit = f.minute;
        last_lit = f.minute;
    }
    // A frame is lit once the sun's centre clears the horizon, a few minutes
    // after the almanac's upper-limb sunrise; within one 5-minute step of it.
    EXPECT_GE(first_lit, rise);
    EXPECT_LE(first_lit, rise + 5 + 3);
    EXPECT_LE(last_lit, set);
    EXPECT_GE(last_lit, set - 5 - 3);
    // The sun rises in the north-east and sets in the north-west in June.
    EXPECT_GT(m.frames[first_lit / 5].sun_azimuth_deg, 30);
    EXPECT_LT(m.frames[first_lit / 5].sun_azimuth_deg, 60);
    EXPECT_GT(m.frames[last_lit / 5].sun_azimuth_deg, 300);
    const SunEvents events = sun_events(kolding_solstice().location, 2024, 6, 21);
    ASSERT_TRUE(events.sunrise_minute && events.sunset_minute);
    // Rounded to the minute, as `plan` prints them and PyEphem gives them.
    EXPECT_EQ(clock_text(std::round(*events.sunrise_minute)), "04:39");
    EXPECT_EQ(clock_text(std::round(*events.sunset_minute)), "22:09");
    EXPECT_TRUE(plan_warnings(kolding_solstice(), m).empty());
}

TEST(Plan, PolarNightIsDarkAndSaysSo) {
    const BakeSpec spec = parse(day_spec(78.22, 15.65, 1, "2024-12-21", 30));
    const Manifest m = plan_day(spec);
    for (const ManifestFrame& f : m.frames) {
        EXPECT_FALSE(f.sun_up()) << f.minute;
        EXPECT_EQ(f.sky_scale, 0.0) << f.minute;
        EXPECT_LT(f.sun_elevation_deg, 0) << f.minute;
    }
    const auto warnings = plan_warnings(spec, m);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_EQ(warnings[0],
              "polar night: the sun does not rise on 2024-12-21 at latitude 78.22; every frame "
              "is dark (no sun, no sky)");
}

TEST(Plan, MidnightSunIsLitAllDayWithoutWarning) {
    const BakeSpec spec = parse(day_spec(78.22, 15.65, 2, "2024-06-21", 30));
    const Manifest m = plan_day(spec);
    for (const ManifestFrame& f : m.frames) EXPECT_TRUE(f.sun_up()) << f.minute;
    EXPECT_TRUE(plan_warnings(spec, m).empty());
}

// At the solstice the sun keeps to a small circle (66.6 degrees about the
// pole), which the runtime's interpolation between frames cuts across:
// 4-hour steps stray by about 3 degrees at mid-step, 30-minute ones by 0.05.
TEST(Plan, AStepLongEnoughForTheSunToStrayWarns) {
    const BakeSpec coarse = parse(day_spec(55.49, 9.47, 2, "2024-06-21", 240));
    const auto warnings = plan_warnings(coarse, plan_day(coarse));
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("minutes.step 240: between frames the runtime's sun, interpolated "
                               "from them, strays up to "),
              std::string::npos)
        << warnings[0];
    const double strays = std::stod(warnings[0].substr(warnings[0].find("up to ") + 6));
    EXPECT_GT(strays, 2.0);
    EXPECT_LT(strays, 4.0);
    const BakeSpec fine = parse(day_spec(55.49, 9.47, 2, "2024-06-21", 30));
    EXPECT_TRUE(plan_warnings(fine, plan_day(fine)).empty());
}

TEST(Plan, NightOnlyMinutesWarn) {
    json j = day_spec(55.49, 9.47, 2, "2024-06-21");
    j["minutes"] = {{"first", 0}, {"last", 120}, {"step", 30}};
    const BakeSpec spec = parse(j);
    const auto warnings = plan_warnings(spec, plan_day(spec));
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("below the horizon in every frame"), std::string::npos)
        << warnings[0];
}

TEST(Plan, AManifestsRelativeSceneIsTakenFromItsFolder) {
    // The bake writes the scene absolute; a hand-written manifest may not,
    // and its reader must not resolve it against the working directory.
    Manifest m = plan_day(kolding_solstice());
    m.scene = "scenes/../room.gltf";
    const fs::path dir = test::scratch_dir();
    write_manifest(dir / "manifest.json", m);
    EXPECT_EQ(fs::path(read_manifest(dir / "manifest.json").scene), dir / "room.gltf");
    m.scene = "/elsewhere/room.gltf";
    write_manifest(dir / "manifest.json", m);
    EXPECT_EQ(read_manifest(dir / "manifest.json").scene, "/elsewhere/room.gltf");
}

TEST(Plan, ManifestRoundTripsExactly) {
    Manifest m = plan_day(kolding_solstice());
    // Bake's fields too.
    m.renderer_version = "Blender 3.4.1";
    m.sky = "sky.exr";
    m.frames[3].direct = "direct/0003.exr";
    m.frames[3].gi = "gi/0003.exr";
    m.frames[3].render_seconds = 1.25;
    const fs::path path = test::scratch_dir() / "manifest.json";
    write_manifest(path, m);
    const Manifest r = read_manifest(path);
    EXPECT_EQ(r.format_version, m.format_version);
    EXPECT_EQ(r.spec_hash, m.spec_hash);
    EXPECT_EQ(r.scene, m.scene);
    EXPECT_EQ(r.camera, m.camera);
    EXPECT_EQ(r.mode, m.mode);
    EXPECT_EQ(r.location.latitude_deg, m.location.latitude_deg);
    EXPECT_EQ(r.location.longitude_deg, m.location.longitude_deg);
    EXPECT_EQ(r.location.utc_offset_hours, m.location.utc_offset_hours);
    EXPECT_EQ(r.date, m.date);
    EXPECT_EQ(r.width, m.width);
    EXPECT_EQ(r.height, m.height);
    EXPECT_EQ(r.renderer, m.renderer);
    EXPECT_EQ(r.samples, m.samples);
    EXPECT_EQ(r.bounces, m.bounces);
    EXPECT_EQ(r.sky_irradiance, m.sky_irradiance);
    EXPECT_EQ(r.renderer_version, m.renderer_version);
    EXPECT_EQ(r.sky, m.sky);
    ASSERT_EQ(r.frames.size(), m.frames.size());
    for (std::size_t i = 0; i < m.frames.size(); ++i) {
        // JSON keeps 17 significant digits, so doubles come back bit for bit.
        EXPECT_EQ(r.frames[i].index, m.frames[i].index);
        EXPECT_EQ(r.frames[i].minute, m.frames[i].minute);
        EXPECT_EQ(r.frames[i].sun_elevation_deg, m.frames[i].sun_elevation_deg);
        EXPECT_EQ(r.frames[i].sun_azimuth_deg, m.frames[i].sun_azimuth_deg);
        EXPECT_EQ(r.frames[i].sun_direction, m.frames[i].sun_direction);
        EXPECT_EQ(r.frames[i].sun_irradiance, m.frames[i].sun_irradiance);
        EXPECT_EQ(r.frames[i].sky_scale, m.frames[i].sky_scale);
        EXPECT_EQ(r.frames[i].direct, m.frames[i].direct);
        EXPECT_EQ(r.frames[i].gi, m.frames[i].gi);
        EXPECT_EQ(r.frames[i].render_seconds, m.frames[i].render_seconds);
    }
}

// Writes the Kolding manifest, applies one edit to its JSON, reads it back.
std::string read_error_after(const std::function<void(json&)>& edit) {
    const fs::path path = test::scratch_dir() / "manifest.json";
    write_manifest(path, plan_day(kolding_solstice()));
    json j = json::parse(read_text_file(path));
    edit(j);
    write_text_file(path, j.dump());
    try {
        read_manifest(path);
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(Plan, ManifestErrorsNameTheFileAndTheKey) {
    const auto has = [](const std::string& message, const std::string& part) {
        return message.find("manifest.json: " + part) != std::string::npos;
    };
    std::string e = read_error_after([](json& j) { j.erase("camera"); });
    EXPECT_TRUE(has(e, "camera: missing")) << e;
    e = read_error_after([](json& j) { j["width"] = "wide"; });
    EXPECT_TRUE(has(e, "width: must be an integer")) << e;
    e = read_error_after([](json& j) { j["format_version"] = 99; });
    EXPECT_TRUE(has(e, "format_version: is 99")) << e;
    e = read_error_after([](json& j) { j["frames"][7].erase("sky_scale"); });
    EXPECT_TRUE(has(e, "frames[7].sky_scale: missing")) << e;
    e = read_error_after([](json& j) { j["frames"][2]["sun_direction"] = {1, 1, 0}; });
    EXPECT_TRUE(has(e, "frames[2].sun_direction: not a unit vector")) << e;
    e = read_error_after([](json& j) { j["frames"][2]["sun_irradiance"] = {1, -1, 0}; });
    EXPECT_TRUE(has(e, "frames[2].sun_irradiance: must be >= 0")) << e;
    e = read_error_after([](json& j) { j["frames"][5]["index"] = 9; });
    EXPECT_TRUE(has(e, "frames[5].index: is 9, expected 5")) << e;
    e = read_error_after([](json& j) { j["frames"][5]["minute"] = 0; });
    EXPECT_TRUE(has(e, "frames[5].minute: not after the previous frame's")) << e;
    e = read_error_after([](json& j) { j["sky_irradiance"] = {1, 2}; });
    EXPECT_TRUE(has(e, "sky_irradiance: must be an array of 3 numbers")) << e;
    e = read_error_after([](json& j) { j["location"].erase("utc_offset_hours"); });
    EXPECT_TRUE(has(e, "location.utc_offset_hours: missing")) << e;
    // Keys a newer writer adds are ignored.
    e = read_error_after([](json& j) { j["future_field"] = 1; });
    EXPECT_EQ(e, "(no error)");
}

TEST(Plan, CliWritesTheManifestTheTableAndThePlot) {
    const fs::path dir = test::scratch_dir();
    test::write_camera_only_gltf(dir / "room.gltf", "ViewCamera");
    write_text_file(dir / "day.json", day_spec(55.49, 9.47, 2, "2024-06-21").dump(2));
    const auto r =
        test::run_cli("plan '" + (dir / "day.json").string() + "' -o '" + (dir / "out").string() +
                      "' --plot '" + (dir / "out" / "sun.svg").string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("sunrise 04:39"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("sunset  22:09"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("12:00"), std::string::npos) << r.output;
    const Manifest m = read_manifest(dir / "out" / "manifest.json");
    EXPECT_EQ(m.frames.size(), 288u);
    EXPECT_EQ(fs::canonical(m.scene), fs::canonical(dir / "room.gltf"));
    const std::string svg = read_text_file(dir / "out" / "sun.svg");
    EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
    for (const char* part : {"<svg", "Sun elevation", "irradiance (W/m^2)", "Sky scale", ">red<",
                             ">green<", ">blue<", ">sky scale<", ">12:00<", "</svg>"})
        EXPECT_NE(svg.find(part), std::string::npos) << part;
}

TEST(Plan, CliWarnsOnPolarNight) {
    const fs::path dir = test::scratch_dir();
    test::write_camera_only_gltf(dir / "room.gltf", "ViewCamera");
    write_text_file(dir / "night.json", day_spec(78.22, 15.65, 1, "2024-12-21", 60).dump());
    const auto r = test::run_cli("plan '" + (dir / "night.json").string() + "' -o '" +
                                 (dir / "out").string() + "'");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("sunlapse: warning: polar night"), std::string::npos) << r.output;
    EXPECT_TRUE(fs::exists(dir / "out" / "manifest.json"));
}

TEST(Plan, CliRefusesAPlotItCannotWriteBeforeWritingAnything) {
    const fs::path dir = test::scratch_dir();
    test::write_camera_only_gltf(dir / "room.gltf", "ViewCamera");
    write_text_file(dir / "day.json", day_spec(55.49, 9.47, 2, "2024-06-21").dump());
    const auto r =
        test::run_cli("plan '" + (dir / "day.json").string() + "' -o '" + (dir / "out").string() +
                      "' --plot '" + (dir / "sun.png").string() + "'");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.output,
              "sunlapse: error: --plot " + (dir / "sun.png").string() + ": must be a .svg file\n");
    EXPECT_FALSE(fs::exists(dir / "out"));
    // The extension's case is the user's: SUN.SVG is an SVG file. It was
    // refused by two case-sensitive copies of the check.
    const auto upper =
        test::run_cli("plan '" + (dir / "day.json").string() + "' -o '" + (dir / "out").string() +
                      "' --plot '" + (dir / "SUN.SVG").string() + "'");
    EXPECT_EQ(upper.exit_code, 0) << upper.output;
    EXPECT_NE(read_text_file(dir / "SUN.SVG").find("<svg"), std::string::npos);
}

TEST(SvgPlot, LogAxisLegendAndGapsInTheData) {
    SvgPlot p;
    p.title = "Variance <spectrum>";
    p.x_label = "component";
    p.y_label = "variance";
    p.log_y = true;
    p.add({"variance", "#123456", {1, 2, 3, 4}, {100, 10, 0, 0.1}, false, true});
    const std::string svg = p.svg(640, 320);
    EXPECT_NE(svg.find("Variance &lt;spectrum&gt;"), std::string::npos);  // escaped
    EXPECT_NE(svg.find(">variance<"), std::string::npos);                 // legend
    // Decades from 0.1 to 100 as ticks.
    for (const char* tick : {">0.1<", ">1<", ">10<", ">100<"})
        EXPECT_NE(svg.find(tick), std::string::npos) << tick;
    // The zero cannot sit on a log axis: the line breaks there (two moves).
    const auto path_at = svg.find("<path d=\"");
    ASSERT_NE(path_at, std::string::npos);
    const std::string d = svg.substr(path_at, svg.find('"', path_at + 9) - path_at);
    EXPECT_EQ(std::count(d.begin(), d.end(), 'M'), 2) << d;
    EXPECT_EQ(std::count(svg.begin(), svg.end(), '<') - std::count(svg.begin(), svg.end(), '>'), 0);
    EXPECT_THROW(write_svg_file(test::scratch_dir() / "plot.png", svg), Error);
}

// A one-frame plan's curves were each a lone move, which draws nothing: the
// plot's panels were empty. A lone point of a line gets a dot, and a
// stroke of two or more points none.
TEST(SvgPlot, ALonePointOfALineIsADot) {
    const auto circles_of = [](const SvgSeries& series) {
        SvgPlot p = day_plot("One frame", "degrees");
        p.add(series);
        const std::string svg = p.svg();
        std::size_t circles = 0;
        for (auto at = svg.find("<circle"); at != std::string::npos;
             at = svg.find("<circle", at + 1))
            ++circles;
        return circles;
    };
    const double gap = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(circles_of({"elevation", "#1f77b4", {720}, {30}}), 1u);
    EXPECT_EQ(circles_of({"elevation", "#1f77b4", {600, 720}, {20, 30}}), 0u);
    // A gap leaves a lone point at each side of it here.
    EXPECT_EQ(circles_of({"elevation", "#1f77b4", {600, 660, 720}, {20, gap, 30}}), 2u);
}

TEST(SvgPlot, AScatterHasDotsAndNoLine) {
    SvgPlot p = day_plot("Middles", "pixels");
    SvgSeries dots{"accepted", "#2ca02c", {360, 720, 1080}, {1, 5, 2}};
    dots.markers = true;
    dots.line = false;
    p.add(dots);
    const std::string svg = p.svg();
    EXPECT_EQ(svg.find("<path d=\""), std::string::npos) << "a scatter drew a line";
    // Three dots, and a fourth in the legend where a line series has a stroke.
    std::size_t circles = 0;
    for (auto at = svg.find("<circle"); at != std::string::npos; at = svg.find("<circle", at + 1))
        ++circles;
    EXPECT_EQ(circles, 4u);
    EXPECT_NE(svg.find(">12:00<"), std::string::npos) << "day_plot() ticks as HH:MM";
    EXPECT_NE(svg.find(">local time<"), std::string::npos);
}

TEST(SvgPlot, HourlyCountsClampTheDaysEnds) {
    // 23:59 and 24:00 (a day's last sample) both count in the last hour.
    const SvgSeries s = hourly_counts("frames", "#000", {0, 59, 60, 725, 1439, 1440});
    ASSERT_EQ(s.x.size(), 24u);
    EXPECT_EQ(s.x[0], 30.0);  // the hour's middle
    EXPECT_EQ(s.y[0], 2.0);
    EXPECT_EQ(s.y[1], 1.0);
    EXPECT_EQ(s.y[12], 1.0);
    EXPECT_EQ(s.y[23], 2.0);
    EXPECT_EQ(std::accumulate(s.y.begin(), s.y.end(), 0.0), 6.0);
}

}  // namespace
}  // namespace sunlapse
