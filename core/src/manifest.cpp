// The manifest's JSON (docs/manifest.md). Keys are the struct's field names.
// Reading checks every field's presence, type and range and names the file
// and the key on failure; keys it does not know are ignored, so a newer
// writer's additions do not break an older reader of the same format_version.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "json_text.h"
#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/manifest.h"
#include "sunlapse/spec.h"

namespace sunlapse {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json vec3_json(const glm::dvec3& v) {
    return json::array({v.x, v.y, v.z});
}

class ManifestReader {
  public:
    explicit ManifestReader(std::string where) : where_(std::move(where)) {}

    [[noreturn]] void fail(const std::string& key, const std::string& what) const {
        throw Error(where_ + ": " + key + ": " + what);
    }

    const json& field(const json& object, const std::string& path, const std::string& key) const {
        if (!object.contains(key)) fail(path + key, "missing");
        return object.at(key);
    }

    std::string string(const json& o, const std::string& path, const std::string& key) const {
        const json& v = field(o, path, key);
        if (!v.is_string()) fail(path + key, "must be a string");
        const std::string text = v.get<std::string>();
        // As the spec's reader: a pack made from it would carry it, and its
        // reader refuses it.
        if (has_control_character(text))
            fail(path + key,
                 "holds a control character (" + v.dump(-1, ' ', /*ensure_ascii=*/true) + ")");
        return text;
    }

    // A file the bake wrote, as a path relative to the bake folder that
    // stays inside it ("gi/0003.exr"), or "" (not rendered): the importer
    // and the bake read DIR / it, so "../" or an absolute path would read
    // or overwrite files elsewhere.
    std::string bake_file(const json& o, const std::string& path, const std::string& key) const {
        const std::string name = string(o, path, key);
        const fs::path file(name);
        const bool escapes =
            file.is_absolute() || std::any_of(file.begin(), file.end(),
                                              [](const fs::path& part) { return part == ".."; });
        if (escapes)
            fail(path + key, "must be a path inside the bake folder, got \"" + name + "\"");
        return name;
    }

    double number(const json& o, const std::string& path, const std::string& key) const {
        const json& v = field(o, path, key);
        if (!v.is_number()) fail(path + key, "must be a number");
        const double d = v.get<double>();
        if (!std::isfinite(d)) fail(path + key, "must be finite");
        return d;
    }

    double non_negative(const json& o, const std::string& path, const std::string& key) const {
        const double d = number(o, path, key);
        if (d < 0) fail(path + key, "must be >= 0");
        return d;
    }

    int integer(const json& o, const std::string& path, const std::string& key) const {
        const json& v = field(o, path, key);
        if (!v.is_number_integer()) fail(path + key, "must be an integer");
        const std::optional<int> i = json_int(v);
        if (!i) fail(path + key, "out of range, got " + v.dump());
        return *i;
    }

    glm::dvec3 vec3(const json& o, const std::string& path, const std::string& key) const {
        const json& v = field(o, path, key);
        if (!v.is_array() || v.size() != 3) fail(path + key, "must be an array of 3 numbers");
        glm::dvec3 out;
        for (int i = 0; i < 3; ++i) {
            if (!v[i].is_number()) fail(path + key, "must be an array of 3 numbers");
            out[i] = v[i].get<double>();
            if (!std::isfinite(out[i])) fail(path + key, "must be finite");
        }
        return out;
    }

  private:
    std::string where_;
};

// The grid as plan wrote it; anything a renderer could not bake is an error.
ProbeGrid read_probe_grid(const ManifestReader& r, const json& probes) {
    if (!probes.is_object()) r.fail("probes", "must be an object");
    ProbeGrid g;
    g.origin = r.vec3(probes, "probes.", "origin");
    g.spacing_m = r.vec3(probes, "probes.", "spacing_m");
    const json& counts = r.field(probes, "probes.", "counts");
    const json& tile = r.field(probes, "probes.", "tile");
    if (!counts.is_array() || counts.size() != 3 || !tile.is_array() || tile.size() != 2)
        r.fail("probes", "counts must be 3 integers and tile 2");
    long total = 1;
    for (int a = 0; a < 3; ++a) {
        if (!counts[a].is_number_integer() || counts[a].get<long long>() < 1 ||
            counts[a].get<long long>() > kMaxProbes)
            r.fail("probes.counts", "must be integers in [1, " + std::to_string(kMaxProbes) + "]");
        g.counts[a] = counts[a].get<int>();
        total *= g.counts[a];
        if (!(g.spacing_m[a] > 0)) r.fail("probes.spacing_m", "must be > 0");
    }
    if (total > kMaxProbes)
        r.fail("probes.counts",
               std::to_string(total) + " probes, more than " + std::to_string(kMaxProbes));
    if (tile[0] != kProbeTileWidth || tile[1] != kProbeTileHeight)
        r.fail("probes.tile", "must be [" + std::to_string(kProbeTileWidth) + ", " +
                                  std::to_string(kProbeTileHeight) + "] (this build's tile)");
    return g;
}

}  // namespace

void write_manifest(const fs::path& path, const Manifest& m) {
    json frames = json::array();
    for (const ManifestFrame& f : m.frames) {
        frames.push_back({{"index", f.index},
                          {"minute", f.minute},
                          {"sun_elevation_deg", f.sun_elevation_deg},
                          {"sun_azimuth_deg", f.sun_azimuth_deg},
                          {"sun_direction", vec3_json(f.sun_direction)},
                          {"sun_irradiance", vec3_json(f.sun_irradiance)},
                          {"sky_scale", f.sky_scale},
                          {"direct", f.direct},
                          {"gi", f.gi},
                          {"render_seconds", f.render_seconds}});
        // Optional (absent: no noise image), so bakes without it read as before.
        if (!f.noise.empty()) frames.back()["noise"] = f.noise;
        if (!f.probe_indirect.empty()) frames.back()["probe_indirect"] = f.probe_indirect;
    }
    json j = {{"format_version", m.format_version},
              {"spec_hash", m.spec_hash},
              {"scene", m.scene},
              {"camera", m.camera},
              {"mode", m.mode},
              {"location",
               {{"latitude_deg", m.location.latitude_deg},
                {"longitude_deg", m.location.longitude_deg},
                {"utc_offset_hours", m.location.utc_offset_hours}}},
              {"date", m.date},
              {"width", m.width},
              {"height", m.height},
              {"renderer", m.renderer},
              {"samples", m.samples},
              {"bounces", m.bounces},
              {"sky_irradiance", vec3_json(m.sky_irradiance)},
              {"renderer_version", m.renderer_version},
              {"sky", m.sky},
              {"frames", std::move(frames)}};
    if (m.probes) {
        const ProbeGrid& g = *m.probes;
        j["probes"] = {{"origin", vec3_json(g.origin)},
                       {"spacing_m", vec3_json(g.spacing_m)},
                       {"counts", g.counts},
                       {"tile", {g.tile_width, g.tile_height}}};
        if (!m.probe_sky.empty()) j["probe_sky"] = m.probe_sky;
    }
    if (m.sky_samples > 0) j["sky_samples"] = m.sky_samples;
    // Atlas keys only where they mean something, so other modes' manifests stay as they were.
    if (!m.atlas_scene.empty()) j["atlas_scene"] = m.atlas_scene;
    if (m.atlas_texels_per_meter > 0) j["atlas_texels_per_meter"] = m.atlas_texels_per_meter;
    if (!m.features_normal.empty())
        j["features"] = {{"normal", m.features_normal}, {"albedo", m.features_albedo}};
    write_text_file(path, j.dump(2) + "\n");
}

Manifest read_manifest(const fs::path& path) {
    const std::string text = read_text_file(path);
    const json j = parse_json_text(text, path.string());
    const ManifestReader r(path.string());
    if (!j.is_object()) r.fail("(top level)", "must be a JSON object");

    Manifest m;
    m.format_version = r.integer(j, "", "format_version");
    if (m.format_version != kManifestFormatVersion)
        r.fail("format_version", "is " + std::to_string(m.format_version) + ", this build reads " +
                                     std::to_string(kManifestFormatVersion));
    m.spec_hash = r.string(j, "", "spec_hash");
    m.scene = r.string(j, "", "scene");
    // The bake writes it absolute; a hand-written relative one is taken from
    // the manifest's folder, as the pack's is from the pack's (pack_scene.h),
    // never from wherever the reader happens to run.
    if (!m.scene.empty() && fs::path(m.scene).is_relative())
        m.scene = resolved_path(fs::absolute(path).parent_path() / m.scene).string();
    m.camera = r.string(j, "", "camera");
    m.mode = r.string(j, "", "mode");
    if (m.mode != "screen" && m.mode != "cubemap" && m.mode != "atlas")
        r.fail("mode", "must be screen, cubemap or atlas, got \"" + m.mode + "\"");
    const json& loc = r.field(j, "", "location");
    if (!loc.is_object()) r.fail("location", "must be an object");
    m.location.latitude_deg = r.number(loc, "location.", "latitude_deg");
    m.location.longitude_deg = r.number(loc, "location.", "longitude_deg");
    m.location.utc_offset_hours = r.number(loc, "location.", "utc_offset_hours");
    if (std::abs(m.location.latitude_deg) > 90)
        r.fail("location.latitude_deg", "outside [-90, 90]");
    if (std::abs(m.location.longitude_deg) > 180)
        r.fail("location.longitude_deg", "outside [-180, 180]");
    m.date = r.string(j, "", "date");
    CivilDate date;
    const std::string date_problem = civil_date_problem(m.date, date);
    if (!date_problem.empty()) r.fail("date", date_problem);
    m.width = r.integer(j, "", "width");
    m.height = r.integer(j, "", "height");
    if (m.width <= 0) r.fail("width", "must be > 0");
    if (m.height <= 0) r.fail("height", "must be > 0");
    if (m.mode == "cubemap" && m.height != 6 * m.width)
        r.fail("height", "a cubemap bake's images are strips of six square faces, " +
                             std::to_string(m.width) + " x " + std::to_string(6 * m.width) +
                             ", got " + std::to_string(m.width) + " x " + std::to_string(m.height));
    m.renderer = r.string(j, "", "renderer");
    m.samples = r.integer(j, "", "samples");
    m.bounces = r.integer(j, "", "bounces");
    if (m.samples < 1) r.fail("samples", "must be >= 1, got " + std::to_string(m.samples));
    if (m.bounces < 0) r.fail("bounces", "must be >= 0, got " + std::to_string(m.bounces));
    if (j.contains("sky_samples")) {
        m.sky_samples = r.integer(j, "", "sky_samples");
        if (m.sky_samples < 1) r.fail("sky_samples", "must be >= 1");
    }
    m.sky_irradiance = r.vec3(j, "", "sky_irradiance");
    if (m.sky_irradiance.x < 0 || m.sky_irradiance.y < 0 || m.sky_irradiance.z < 0)
        r.fail("sky_irradiance", "must be >= 0");
    m.renderer_version = r.string(j, "", "renderer_version");
    m.sky = r.bake_file(j, "", "sky");
    if (j.contains("atlas_scene")) {
        m.atlas_scene = r.string(j, "", "atlas_scene");
        const fs::path atlas_scene(m.atlas_scene);
        if (atlas_scene.is_absolute() || atlas_scene.filename() != atlas_scene)
            r.fail("atlas_scene",
                   "must be a file name inside the bake folder, got \"" + m.atlas_scene + "\"");
    }
    if (j.contains("atlas_texels_per_meter")) {
        m.atlas_texels_per_meter = r.number(j, "", "atlas_texels_per_meter");
        if (!(m.atlas_texels_per_meter > 0)) r.fail("atlas_texels_per_meter", "must be > 0");
    }

    if (j.contains("features")) {
        const json& features = r.field(j, "", "features");
        if (!features.is_object()) r.fail("features", "must be an object {\"normal\", \"albedo\"}");
        m.features_normal = r.string(features, "features.", "normal");
        m.features_albedo = r.string(features, "features.", "albedo");
        for (const auto& [key, name] :
             {std::pair{"normal", m.features_normal}, std::pair{"albedo", m.features_albedo}}) {
            const fs::path file(name);
            if (name.empty() || file.is_absolute() || file.filename() != file)
                r.fail(std::string("features.") + key,
                       "must be a file name inside the bake folder, got \"" + name + "\"");
        }
    }
    if (j.contains("probes")) m.probes = read_probe_grid(r, r.field(j, "", "probes"));
    if (j.contains("probe_sky")) m.probe_sky = r.bake_file(j, "", "probe_sky");
    const json& frames = r.field(j, "", "frames");
    if (!frames.is_array()) r.fail("frames", "must be an array");
    int previous_minute = -1;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const json& fj = frames[i];
        const std::string p = "frames[" + std::to_string(i) + "].";
        if (!fj.is_object()) r.fail("frames[" + std::to_string(i) + "]", "must be an object");
        ManifestFrame f;
        f.index = r.integer(fj, p, "index");
        if (f.index != int(i))
            r.fail(p + "index",
                   "is " + std::to_string(f.index) + ", expected " + std::to_string(i));
        f.minute = r.integer(fj, p, "minute");
        if (f.minute < 0 || f.minute >= 1440) r.fail(p + "minute", "outside [0, 1440)");
        if (f.minute <= previous_minute) r.fail(p + "minute", "not after the previous frame's");
        previous_minute = f.minute;
        f.sun_elevation_deg = r.number(fj, p, "sun_elevation_deg");
        if (std::abs(f.sun_elevation_deg) > 91)
            r.fail(p + "sun_elevation_deg", "outside [-91, 91]");
        f.sun_azimuth_deg = r.number(fj, p, "sun_azimuth_deg");
        if (f.sun_azimuth_deg < 0 || f.sun_azimuth_deg >= 360)
            r.fail(p + "sun_azimuth_deg", "outside [0, 360)");
        f.sun_direction = r.vec3(fj, p, "sun_direction");
        const double length = std::sqrt(f.sun_direction.x * f.sun_direction.x +
                                        f.sun_direction.y * f.sun_direction.y +
                                        f.sun_direction.z * f.sun_direction.z);
        // JSON keeps 17 significant digits; anything this far off is not a unit vector.
        if (std::abs(length - 1.0) > 1e-6) r.fail(p + "sun_direction", "not a unit vector");
        f.sun_irradiance = r.vec3(fj, p, "sun_irradiance");
        if (f.sun_irradiance.x < 0 || f.sun_irradiance.y < 0 || f.sun_irradiance.z < 0)
            r.fail(p + "sun_irradiance", "must be >= 0");
        f.sky_scale = r.non_negative(fj, p, "sky_scale");
        f.direct = r.bake_file(fj, p, "direct");
        f.gi = r.bake_file(fj, p, "gi");
        f.render_seconds = r.non_negative(fj, p, "render_seconds");
        if (fj.contains("noise")) f.noise = r.bake_file(fj, p, "noise");
        if (fj.contains("probe_indirect")) {
            f.probe_indirect = r.bake_file(fj, p, "probe_indirect");
            if (!m.probes) r.fail(p + "probe_indirect", "needs a top-level 'probes' grid");
        }
        m.frames.push_back(std::move(f));
    }
    return m;
}

std::vector<std::string> manifest_files(const Manifest& manifest) {
    std::vector<std::string> files;
    const auto add = [&](const std::string& name) {
        if (!name.empty()) files.push_back(name);
    };
    for (const ManifestFrame& frame : manifest.frames)
        for (const std::string* name :
             {&frame.direct, &frame.gi, &frame.noise, &frame.probe_indirect})
            add(*name);
    for (const std::string* name : {&manifest.sky, &manifest.atlas_scene, &manifest.probe_sky,
                                    &manifest.features_normal, &manifest.features_albedo})
        add(*name);
    return files;
}

std::vector<NamedInput> bake_files_as_inputs(const fs::path& dir, const Manifest& manifest) {
    std::vector<NamedInput> inputs{{dir / "manifest.json", "the bake's manifest"}};
    for (const std::string& name : manifest_files(manifest))
        inputs.push_back({dir / name, "one of the bake's files (" + name + ")"});
    return inputs;
}

}  // namespace sunlapse
