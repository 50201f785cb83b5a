// Strict reading of the bake spec. Every message is one line:
// "<file>: <key path>: <what is wrong>".
#include "sunlapse/spec.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "json_text.h"
#include "sunlapse/cubemap.h"
#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/gltf.h"
#include "sunlapse/probes.h"

namespace sunlapse {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kMaxImageSide = 16384;
// POV-Ray's radiosity has at most 20 levels (its recursion_limit), and the
// sky's light spends the first on its direct light (povray_render.py).
constexpr int kPovrayMaxBounces = 19;
constexpr int kBlenderMinPixels = 4;
// Blender keeps at most this many bytes of an object's name (MAX_NAME less
// its terminator) and cuts a longer glTF node name on import, where
// blender_render.py then cannot find the camera by the spec's name.
constexpr std::size_t kBlenderMaxNameBytes = 63;
constexpr int kMinYear = 1900, kMaxYear = 2100;  // where the sun's accuracy is measured

// Walks the JSON tree with the key path at hand, so each failure names it.
class SpecReader {
  public:
    explicit SpecReader(std::string where) : where_(std::move(where)) {}

    [[noreturn]] void fail(const std::string& key, const std::string& what) const {
        throw Error(where_ + ": " + key + ": " + what);
    }

    // Rejects keys outside `allowed` and requires every key in `required`.
    void check_keys(const json& object, const std::string& path,
                    const std::set<std::string>& allowed,
                    const std::set<std::string>& required) const {
        for (const auto& [key, value] : object.items()) {
            if (!allowed.count(key)) {
                std::string list;
                for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
                // Quoted with JSON's escapes when it holds a control
                // character: a newline in it broke the one-line error.
                fail(join(path, has_control_character(key) ? json(key).dump(-1, ' ', true) : key),
                     "unknown key (allowed here: " + list + ")");
            }
        }
        for (const auto& key : required)
            if (!object.contains(key)) fail(join(path, key), "missing key");
    }

    const json& object(const json& parent, const std::string& path, const std::string& key) const {
        const json& v = parent.at(key);
        if (!v.is_object()) fail(join(path, key), "must be an object, got " + type_name(v));
        return v;
    }

    std::string string(const json& parent, const std::string& path, const std::string& key) const {
        const json& v = parent.at(key);
        if (!v.is_string()) fail(join(path, key), "must be a string, got " + type_name(v));
        const std::string text = v.get<std::string>();
        if (has_control_character(text))
            fail(join(path, key),
                 "holds a control character (" + v.dump(-1, ' ', /*ensure_ascii=*/true) + ")");
        return text;
    }

    double number(const json& parent, const std::string& path, const std::string& key) const {
        const json& v = parent.at(key);
        if (!v.is_number()) fail(join(path, key), "must be a number, got " + type_name(v));
        return v.get<double>();
    }

    int integer(const json& parent, const std::string& path, const std::string& key) const {
        const json& v = parent.at(key);
        if (!v.is_number_integer())
            fail(join(path, key), "must be an integer, got " + type_name(v));
        const std::optional<int> i = json_int(v);
        if (!i) fail(join(path, key), "integer out of range, got " + v.dump());
        return *i;
    }

    double number_in(const json& parent, const std::string& path, const std::string& key, double lo,
                     double hi) const {
        const double v = number(parent, path, key);
        // "got" quotes the JSON as written: format_number()'s 6 digits
        // printed 90.0000001 as 90, inside [-90, 90].
        if (!(v >= lo && v <= hi))
            fail(join(path, key), "must be in [" + format_number(lo) + ", " + format_number(hi) +
                                      "], got " + parent.at(key).dump());
        return v;
    }

    int integer_in(const json& parent, const std::string& path, const std::string& key, int lo,
                   int hi) const {
        const int v = integer(parent, path, key);
        if (v < lo)
            fail(join(path, key),
                 "must be >= " + std::to_string(lo) + ", got " + std::to_string(v));
        if (v > hi)
            fail(join(path, key),
                 "must be <= " + std::to_string(hi) + ", got " + std::to_string(v));
        return v;
    }

    static std::string join(const std::string& path, const std::string& key) {
        return path.empty() ? key : path + "." + key;
    }

    static std::string type_name(const json& v) {
        if (v.is_number_integer()) return "an integer (" + v.dump() + ")";
        if (v.is_number()) return "a number (" + v.dump() + ")";
        if (v.is_string()) return "a string (" + v.dump() + ")";
        if (v.is_boolean()) return std::string("a boolean (") + v.dump() + ")";
        if (v.is_null()) return "null";
        if (v.is_array()) return "an array";
        return "an object";
    }

  private:
    std::string where_;
};

bool is_leap_year(int y) {
    return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
}

int days_in_month(int y, int m) {
    static const int days[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    return m == 2 && is_leap_year(y) ? 29 : days[m - 1];
}

// Atlas mode, with the scene at hand: lightmap UVs come from the scene
// (every mesh has TEXCOORD_1) or are generated at atlas.texels_per_meter,
// which then must be given and must leave the charts a chance to fit. The
// bake's own packing (bake_scripts/blender_atlas.py) has the last word; this
// lower bound (surface area x density^2 <= texels) refuses the hopeless
// before Blender starts.
void check_atlas_scene(const SpecReader& r, const BakeSpec& spec) {
    GltfScene scene;
    try {
        scene = load_gltf(spec.scene, /*geometry=*/true);
    } catch (const Error& e) {
        r.fail("scene", e.what());
    }
    std::string without_uv1;
    double area_m2 = 0;
    for (const GltfMesh& mesh : scene.meshes) {
        if (mesh.uv1.empty() && without_uv1.empty()) without_uv1 = mesh.name;
        for (std::size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
            const glm::vec3 a = mesh.positions[mesh.indices[i]];
            const glm::vec3 b = mesh.positions[mesh.indices[i + 1]];
            const glm::vec3 c = mesh.positions[mesh.indices[i + 2]];
            area_m2 += 0.5 * double(glm::length(glm::cross(b - a, c - a)));
        }
    }
    if (scene.meshes.empty()) r.fail("scene", "mode \"atlas\" needs meshes to bake, found none");
    if (without_uv1.empty()) return;  // the scene's own lightmap UVs
    if (!spec.atlas_texels_per_meter)
        r.fail("atlas.texels_per_meter",
               "missing: mesh \"" + without_uv1 +
                   "\" has no TEXCOORD_1, so the bake generates lightmap UVs and needs their "
                   "density (texels per metre)");
    const double texels = double(spec.width) * double(spec.height);
    const double needed = area_m2 * *spec.atlas_texels_per_meter * *spec.atlas_texels_per_meter;
    if (needed > texels)
        r.fail("atlas.texels_per_meter",
               format_number(*spec.atlas_texels_per_meter) + " texels per metre over the scene's " +
                   format_number(std::round(area_m2 * 10) / 10) +
                   " m^2 of surface needs at least " + format_number(std::round(needed)) +
                   " texels, more than the " + size_text(spec) + " atlas holds; at most " +
                   format_number(std::floor(std::sqrt(texels / area_m2) * 100) / 100) +
                   " texels per metre could fit (before padding)");
}

}  // namespace

std::vector<int> BakeSpec::frame_minutes() const {
    std::vector<int> minutes;
    if (step_minutes <= 0) return minutes;
    for (int m = first_minute; m <= last_minute; m += step_minutes) minutes.push_back(m);
    return minutes;
}

std::string civil_date_problem(const std::string& text, CivilDate& date) {
    static const std::regex pattern(R"((\d{4})-(\d{2})-(\d{2}))");
    std::smatch m;
    if (!std::regex_match(text, m, pattern)) return "must be YYYY-MM-DD, got \"" + text + "\"";
    date = {std::stoi(m[1]), std::stoi(m[2]), std::stoi(m[3])};
    if (date.year < kMinYear || date.year > kMaxYear)
        return "year must be in [" + std::to_string(kMinYear) + ", " + std::to_string(kMaxYear) +
               "], got " + text;
    if (date.month < 1 || date.month > 12) return "no such month in " + text;
    if (date.day < 1 || date.day > days_in_month(date.year, date.month))
        return "no such day: " + text + " (" + std::to_string(date.year) + "-" + m[2].str() +
               " has " + std::to_string(days_in_month(date.year, date.month)) + " days)";
    return {};
}

std::optional<RendererRefusal> renderer_refusal(const BakeSpec& spec, const std::string& renderer) {
    const std::string got = ", got \"" + renderer + "\"";
    // Only the Blender scripts render cube faces, bake atlases (Cycles'
    // texture bake) and bake probes (blender_cubemap.py, blender_atlas.py,
    // blender_probes.py).
    if ((spec.mode == "cubemap" || spec.mode == "atlas") && renderer != "blender")
        return RendererRefusal{"render.renderer",
                               "mode \"" + spec.mode + "\" is baked by \"blender\" only" + got};
    if (spec.probe_spacing_m && renderer != "blender")
        return RendererRefusal{"probes", "only the \"blender\" renderer bakes probes" + got};
    if (renderer == "povray" && spec.bounces > kPovrayMaxBounces)
        return RendererRefusal{"render.bounces", "POV-Ray's radiosity follows at most " +
                                                     std::to_string(kPovrayMaxBounces) +
                                                     " bounces of the sky, got " +
                                                     std::to_string(spec.bounces)};
    if (renderer == "blender" && spec.mode != "atlas" && spec.camera.size() > kBlenderMaxNameBytes)
        return RendererRefusal{"camera", "Blender keeps " + std::to_string(kBlenderMaxNameBytes) +
                                             " bytes of a name, and \"" + spec.camera + "\" has " +
                                             std::to_string(spec.camera.size()) +
                                             ": give the camera node a shorter name"};
    // Cycles renders no image smaller than 4 x 4 pixels (a cubemap face alike).
    if (renderer == "blender" &&
        (spec.width < kBlenderMinPixels || spec.height < kBlenderMinPixels))
        return RendererRefusal{
            "image", "Blender renders at least " + std::to_string(kBlenderMinPixels) + " x " +
                         std::to_string(kBlenderMinPixels) + " pixels, got " + size_text(spec)};
    return std::nullopt;
}

BakeSpec parse_bake_spec(const std::string& json_text, const fs::path& spec_dir,
                         const std::string& where, bool check_scene) {
    const json root = parse_json_text(json_text, where);
    const SpecReader r(where);
    if (!root.is_object())
        r.fail("(top level)", "must be a JSON object, got " + SpecReader::type_name(root));
    r.check_keys(root, "",
                 {"scene", "camera", "location", "date", "minutes", "image", "render", "mode",
                  "atlas", "jobs", "probes"},
                 {"scene", "camera", "location", "date", "minutes", "image", "render", "mode"});

    BakeSpec spec;
    const std::string scene_text = r.string(root, "", "scene");
    if (scene_text.empty()) r.fail("scene", "must not be empty");
    spec.scene = fs::path(scene_text);
    if (spec.scene.is_relative()) spec.scene = spec_dir / spec.scene;
    spec.scene = resolved_path(spec.scene);

    spec.camera = r.string(root, "", "camera");
    if (spec.camera.empty()) r.fail("camera", "must not be empty");

    const json& location = r.object(root, "", "location");
    r.check_keys(location, "location", {"latitude", "longitude", "utc_offset_hours"},
                 {"latitude", "longitude", "utc_offset_hours"});
    spec.location.latitude_deg = r.number_in(location, "location", "latitude", -90, 90);
    spec.location.longitude_deg = r.number_in(location, "location", "longitude", -180, 180);
    spec.location.utc_offset_hours = r.number_in(location, "location", "utc_offset_hours", -14, 14);

    spec.date = r.string(root, "", "date");
    CivilDate date;
    const std::string date_problem = civil_date_problem(spec.date, date);
    if (!date_problem.empty()) r.fail("date", date_problem);
    spec.year = date.year;
    spec.month = date.month;
    spec.day = date.day;

    const json& minutes = r.object(root, "", "minutes");
    r.check_keys(minutes, "minutes", {"first", "last", "step"}, {"first", "last", "step"});
    spec.first_minute = r.integer_in(minutes, "minutes", "first", 0, 1439);
    spec.last_minute = r.integer_in(minutes, "minutes", "last", 0, 1439);
    spec.step_minutes = r.integer(minutes, "minutes", "step");
    if (spec.step_minutes <= 0)
        r.fail("minutes.step", "must be > 0, got " + std::to_string(spec.step_minutes));
    if (spec.first_minute > spec.last_minute)
        r.fail("minutes.first", "must be <= minutes.last (" + std::to_string(spec.last_minute) +
                                    "), got " + std::to_string(spec.first_minute));

    const json& image = r.object(root, "", "image");
    r.check_keys(image, "image", {"width", "height"}, {"width", "height"});
    spec.width = r.integer_in(image, "image", "width", 1, kMaxImageSide);
    spec.height = r.integer_in(image, "image", "height", 1, kMaxImageSide);

    const json& render = r.object(root, "", "render");
    r.check_keys(render, "render", {"renderer", "samples", "bounces", "sky_samples"},
                 {"renderer", "samples", "bounces"});
    spec.renderer = r.string(render, "render", "renderer");
    if (spec.renderer != "blender" && spec.renderer != "povray")
        r.fail("render.renderer",
               "must be \"blender\" or \"povray\", got \"" + spec.renderer + "\"");
    spec.samples = r.integer_in(render, "render", "samples", 1, 1 << 20);
    spec.bounces = r.integer_in(render, "render", "bounces", 0, 1024);
    if (render.contains("sky_samples"))
        spec.sky_samples = r.integer_in(render, "render", "sky_samples", 1, 1 << 20);

    spec.mode = r.string(root, "", "mode");
    if (spec.mode != "screen" && spec.mode != "cubemap" && spec.mode != "atlas")
        r.fail("mode", "must be \"screen\", \"cubemap\" or \"atlas\", got \"" + spec.mode + "\"");
    if (spec.mode == "cubemap") {
        // A cube face is a square 90-degree view; the stored strip is N x 6N
        // (docs/cubemap.md), so its height must fit the same bound.
        if (spec.width != spec.height)
            r.fail("image",
                   "mode \"cubemap\" needs square faces (width = height = the face size "
                   "N), got " +
                       size_text(spec));
        if (kCubeFaces * spec.width > kMaxImageSide)
            r.fail("image.width",
                   "mode \"cubemap\" stores a strip of 6 faces, so the face size "
                   "must be <= " +
                       std::to_string(kMaxImageSide / kCubeFaces) + ", got " +
                       std::to_string(spec.width));
    }

    if (root.contains("atlas")) {
        const json& atlas = r.object(root, "", "atlas");
        r.check_keys(atlas, "atlas", {"texels_per_meter"}, {"texels_per_meter"});
        // Hashed, so a key that changes nothing would still refuse the bake's resume.
        if (spec.mode != "atlas")
            r.fail("atlas", "only for mode \"atlas\", got mode \"" + spec.mode + "\"");
        const double t = r.number(atlas, "atlas", "texels_per_meter");
        if (!(t > 0 && t <= 4096))
            r.fail("atlas.texels_per_meter",
                   "must be in (0, 4096], got " + atlas.at("texels_per_meter").dump());
        spec.atlas_texels_per_meter = t;
    }
    if (root.contains("jobs")) spec.jobs = r.integer_in(root, "", "jobs", 1, 256);
    if (root.contains("probes")) {
        const json& probes = r.object(root, "", "probes");
        r.check_keys(probes, "probes", {"spacing_m"}, {"spacing_m"});
        const double spacing = r.number(probes, "probes", "spacing_m");
        if (!(spacing >= 0.05 && spacing <= 1000))
            r.fail("probes.spacing_m",
                   "must be in [0.05, 1000] metres, got " + probes.at("spacing_m").dump());
        spec.probe_spacing_m = spacing;
    }
    if (const auto refusal = renderer_refusal(spec, spec.renderer))
        r.fail(refusal->key, refusal->reason);

    if (check_scene) {
        std::error_code ec;
        if (!fs::is_regular_file(spec.scene, ec))
            r.fail("scene", std::string(fs::is_directory(spec.scene, ec) ? "is a folder, not a file"
                                        : fs::exists(spec.scene, ec)     ? "not a regular file"
                                                                         : "no such file") +
                                ": " + spec.scene.string());
        GltfScene scene;
        try {
            scene = load_gltf(spec.scene, /*geometry=*/false);
        } catch (const Error& e) {
            r.fail("scene", e.what());
        }
        if (spec.probe_spacing_m) {
            try {
                probe_grid_in_bounds(scene.bounds_min, scene.bounds_max, *spec.probe_spacing_m);
            } catch (const Error& e) {
                r.fail("probes.spacing_m", e.what());
            }
        }
        const GltfCamera* camera = scene.find_camera(spec.camera);
        if (!camera) {
            std::string names;
            for (const auto& c : scene.cameras) names += (names.empty() ? "" : ", ") + c.name;
            r.fail("camera", "no camera node \"" + spec.camera + "\" in " + spec.scene.string() +
                                 " (cameras: " + (names.empty() ? "none" : names) + ")");
        }
        // Both renderers look the camera up by its own node's name and render
        // through its vertical field of view (blender_render.py
        // gltf_camera_yfov(), gltf_to_pov.py convert()); the atlas renders no
        // view. Refused here, before a bake starts the renderer to find out.
        if (spec.mode != "atlas" && camera->named_by_parent)
            r.fail("camera", "the camera node under \"" + spec.camera + "\" in " +
                                 spec.scene.string() +
                                 " has no name of its own, and the renderers look a camera up "
                                 "by its node's name: name the camera node \"" +
                                 spec.camera + "\"");
        if (spec.mode != "atlas" && !camera->perspective)
            r.fail("camera", "\"" + spec.camera + "\" in " + spec.scene.string() +
                                 " is not a perspective camera with a yfov; the bake renders "
                                 "through a perspective camera");
    }
    if (check_scene && spec.mode == "atlas") check_atlas_scene(r, spec);
    return spec;
}

BakeSpec read_bake_spec(const fs::path& spec_path) {
    const std::string text = read_text_file(spec_path);
    fs::path dir = spec_path.parent_path();
    if (dir.empty()) dir = ".";
    return parse_bake_spec(text, dir, spec_path.string());
}

std::string canonical_spec_json(const BakeSpec& spec) {
    // nlohmann's default object keeps keys sorted, so dump() is canonical.
    json j;
    j["scene"] = spec.scene.string();
    j["camera"] = spec.camera;
    j["location"] = {{"latitude", spec.location.latitude_deg},
                     {"longitude", spec.location.longitude_deg},
                     {"utc_offset_hours", spec.location.utc_offset_hours}};
    j["date"] = spec.date;
    j["minutes"] = {
        {"first", spec.first_minute}, {"last", spec.last_minute}, {"step", spec.step_minutes}};
    j["image"] = {{"width", spec.width}, {"height", spec.height}};
    j["render"] = {
        {"renderer", spec.renderer}, {"samples", spec.samples}, {"bounces", spec.bounces}};
    // Only when given: a spec without the key hashes as it did before the key.
    if (spec.sky_samples) j["render"]["sky_samples"] = *spec.sky_samples;
    j["mode"] = spec.mode;
    if (spec.atlas_texels_per_meter)
        j["atlas"] = {{"texels_per_meter", *spec.atlas_texels_per_meter}};
    if (spec.probe_spacing_m) j["probes"] = {{"spacing_m", *spec.probe_spacing_m}};
    return j.dump();
}

int default_sky_samples(int samples, int frame_count) {
    const long long eighth = (long long)samples * std::max(frame_count, 0) / 8;
    return int(std::clamp<long long>(eighth, samples, std::max(samples, kDefaultSkySamplesCap)));
}

std::string fnv1a64_hex(const void* data, std::size_t size) {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
        h ^= bytes[i];
        h *= 0x100000001b3ULL;
    }
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
    return hex;
}

std::string spec_hash(const BakeSpec& spec) {
    const std::string text = canonical_spec_json(spec);
    return fnv1a64_hex(text.data(), text.size());
}

}  // namespace sunlapse
