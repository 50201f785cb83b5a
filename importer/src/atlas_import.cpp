#include "sunlapse/atlas_import.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <numeric>
#include <set>
#include <unordered_map>
#include <utility>

#include "sunlapse/error.h"
#include "sunlapse/gltf.h"
#include "sunlapse/image.h"
#include "sunlapse/lookup_modes.h"
#include "sunlapse/plan.h"
#include "sunlapse/spec.h"
#include "sunlapse/sun.h"

namespace sunlapse {

namespace fs = std::filesystem;

AtlasPackScene atlas_pack_scene(const fs::path& bake_dir, const Manifest& manifest) {
    const std::string where = (bake_dir / "manifest.json").string();
    if (manifest.atlas_scene.empty())
        throw Error(where +
                    ": atlas_scene: missing (an atlas bake names the scene it baked through, "
                    "with its lightmap UVs; rerun sunlapse bake to write it)");
    const fs::path scene = fs::absolute(bake_dir / manifest.atlas_scene).lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(scene, ec))
        throw Error(scene.string() +
                    ": missing: the atlas scene the frames were baked through (manifest "
                    "atlas_scene); rerun sunlapse bake to bake it again");
    AtlasPackScene out{scene, load_gltf(scene, /*geometry=*/true)};
    check_scene_for_mode("atlas", out.scene, scene.string());
    return out;
}

PackSunSample pack_sun_sample(const ManifestFrame& frame) {
    PackSunSample s;
    s.minute = frame.minute;
    const double length = glm::length(frame.sun_direction);
    s.direction = length > 0 ? glm::vec3(frame.sun_direction / length) : glm::vec3(0, 1, 0);
    s.irradiance = glm::vec3(frame.sun_irradiance);
    s.sky_scale = float(frame.sky_scale);
    return s;
}

std::vector<PackSunSample> exact_sun_table(const Manifest& manifest,
                                           const std::vector<PackSunSample>& frame_suns) {
    CivilDate date;
    if (frame_suns.empty() || !civil_date_problem(manifest.date, date).empty()) return frame_suns;
    const auto sun_sample = [&](int minute) {
        return pack_sun_sample(planned_sun(manifest.location, date, minute));
    };
    // Only a bake whose frames are the planned sun: the table must agree
    // with them exactly where they are (1e-4: float rounding of the stored
    // direction, 1e-3 relative of the irradiance).
    for (const PackSunSample& f : frame_suns) {
        const PackSunSample s = sun_sample(f.minute);
        const float scale = std::max(1.0f, std::max(f.irradiance.x, f.irradiance.y));
        if (glm::length(s.direction - f.direction) > 1e-4f ||
            glm::length(s.irradiance - f.irradiance) > 1e-3f * scale ||
            std::abs(s.sky_scale - f.sky_scale) > 1e-4f)
            return frame_suns;
    }
    std::set<int> minutes;
    for (const PackSunSample& f : frame_suns) minutes.insert(f.minute);
    const int first = *minutes.begin(), last = *minutes.rbegin();
    for (int m = first; m < last; m += kSunTableStepMinutes) minutes.insert(m);
    std::vector<PackSunSample> table;
    for (int m : minutes) table.push_back(sun_sample(m));
    return table;
}

std::optional<Image> atlas_sky_environment(const fs::path& bake_dir) {
    const fs::path path = bake_dir / kAtlasSkyEnvironmentFile;
    std::error_code ec;
    if (!fs::exists(path, ec)) return std::nullopt;
    Image image = read_image(path);
    if (image.channels < 3 || image.width <= 0 || image.height != 6 * image.width)
        throw Error(path.string() + ": " + size_text(image) + " with " +
                    std::to_string(image.channels) +
                    " channels, not an RGB cubemap strip of six square faces (N x 6N)");
    Image rgb(image.width, image.height, 3);
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x)
            for (int c = 0; c < 3; ++c) {
                const float v = image.at(x, y, c);
                if (!std::isfinite(v) || v < 0)
                    throw Error(path.string() + ": texel (" + std::to_string(x) + ", " +
                                std::to_string(y) + ") is " + format_number(v) +
                                ", not a finite, non-negative radiance");
                rgb.at(x, y, c) = v;
            }
    return rgb;
}

namespace {

// Union-find over the scene's vertices, for the islands of TEXCOORD_1.
struct Islands {
    std::vector<std::size_t> parent;
    explicit Islands(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
    std::size_t root(std::size_t i) {
        while (parent[i] != i) i = parent[i] = parent[parent[i]];
        return i;
    }
    void join(std::size_t a, std::size_t b) { parent[root(a)] = root(b); }
};

// A texel label while the margin's rings grow: a chart id, or two charts' light mixed.
constexpr std::uint32_t kMixedCharts = std::numeric_limits<std::uint32_t>::max();
constexpr std::pair<int, int> kFourNeighbours[4] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};

}  // namespace

AtlasCharts atlas_chart_ids(const GltfScene& scene, int width, int height, int margin_texels) {
    if (width <= 0 || height <= 0 || margin_texels < 0)
        throw Error("atlas_chart_ids: impossible atlas " + size_text(width, height) +
                    " with a margin of " + std::to_string(margin_texels) + " texels");
    std::vector<std::size_t> first_vertex;
    std::size_t vertices = 0;
    for (const GltfMesh& mesh : scene.meshes) {
        if (mesh.uv1.size() != mesh.positions.size())
            throw Error("mesh \"" + mesh.name +
                        "\" has no TEXCOORD_1 (lightmap UVs): no charts to denoise the atlas by");
        first_vertex.push_back(vertices);
        vertices += mesh.positions.size();
    }
    Islands islands(vertices);
    std::unordered_map<std::uint64_t, std::size_t> vertex_at_uv;
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        const GltfMesh& mesh = scene.meshes[m];
        for (std::size_t i = 0; i < mesh.uv1.size(); ++i) {
            const std::uint64_t key =
                (std::uint64_t(std::bit_cast<std::uint32_t>(mesh.uv1[i].x)) << 32) |
                std::bit_cast<std::uint32_t>(mesh.uv1[i].y);
            const auto [it, fresh] = vertex_at_uv.emplace(key, first_vertex[m] + i);
            if (!fresh) islands.join(first_vertex[m] + i, it->second);
        }
        for (std::size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
            islands.join(first_vertex[m] + mesh.indices[i], first_vertex[m] + mesh.indices[i + 1]);
            islands.join(first_vertex[m] + mesh.indices[i], first_vertex[m] + mesh.indices[i + 2]);
        }
    }

    AtlasCharts out;
    out.width = width;
    out.height = height;
    const std::size_t texels = std::size_t(width) * std::size_t(height);
    std::vector<std::uint32_t> label(texels, 0);
    std::unordered_map<std::size_t, std::uint32_t> chart_of_root;
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        const GltfMesh& mesh = scene.meshes[m];
        for (std::size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
            const auto [it, fresh] = chart_of_root.emplace(
                islands.root(first_vertex[m] + mesh.indices[i]), std::uint32_t(out.charts + 1));
            if (fresh) ++out.charts;
            const std::uint32_t chart = it->second;
            // Texel centres are the integer points of (u W - 1/2, v H - 1/2).
            glm::dvec2 p[3];
            for (int k = 0; k < 3; ++k) {
                const glm::vec2 uv = mesh.uv1[mesh.indices[i + std::size_t(k)]];
                p[k] = {double(uv.x) * width - 0.5, double(uv.y) * height - 0.5};
            }
            const auto edge = [](glm::dvec2 a, glm::dvec2 b, glm::dvec2 q) {
                return (b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x);
            };
            const double area = edge(p[0], p[1], p[2]);
            if (area == 0) continue;  // joins its vertices' islands, covers no texel
            // Edges count as inside, within float rounding of the stored UVs.
            const double tolerance = 1e-6 * std::abs(area);
            const int x0 = std::max(0, int(std::ceil(std::min({p[0].x, p[1].x, p[2].x}) - 1e-6)));
            const int x1 =
                std::min(width - 1, int(std::floor(std::max({p[0].x, p[1].x, p[2].x}) + 1e-6)));
            const int y0 = std::max(0, int(std::ceil(std::min({p[0].y, p[1].y, p[2].y}) - 1e-6)));
            const int y1 =
                std::min(height - 1, int(std::floor(std::max({p[0].y, p[1].y, p[2].y}) + 1e-6)));
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x) {
                    const glm::dvec2 q(x, y);
                    const double sign = area > 0 ? 1 : -1;
                    if (sign * edge(p[0], p[1], q) < -tolerance ||
                        sign * edge(p[1], p[2], q) < -tolerance ||
                        sign * edge(p[2], p[0], q) < -tolerance)
                        continue;
                    std::uint32_t& l = label[std::size_t(y) * std::size_t(width) + std::size_t(x)];
                    l = (l == 0 || l == chart) ? chart : kMixedCharts;
                }
        }
    }

    // The margin: each pass fills the unfilled texels next to filled ones
    // (their 4 neighbours: measured on the demo hall's bake, Blender 3.4's
    // EXTEND fills texels up to a Manhattan distance of `margin_texels` and
    // leaves the diagonal corners black) with their mean, so a ring texel
    // holds the light of the charts nearest to it, mixed when two are as near.
    std::vector<std::size_t> frontier;
    for (std::size_t i = 0; i < texels; ++i)
        if (label[i] != 0) frontier.push_back(i);
    std::vector<bool> filled(texels, false);
    for (std::size_t i : frontier) filled[i] = true;
    for (int pass = 0; pass < margin_texels && !frontier.empty(); ++pass) {
        std::vector<std::size_t> next;
        for (std::size_t i : frontier) {
            const int x = int(i % std::size_t(width)), y = int(i / std::size_t(width));
            for (const auto& [dx, dy] : kFourNeighbours) {
                const int nx = x + dx, ny = y + dy;
                if (nx < 0 || ny < 0 || nx >= width || ny >= height) continue;
                const std::size_t n = std::size_t(ny) * std::size_t(width) + std::size_t(nx);
                if (filled[n]) continue;
                if (label[n] == 0) {
                    label[n] = label[i];
                    next.push_back(n);
                } else if (label[n] != label[i]) {
                    label[n] = kMixedCharts;
                }
            }
        }
        for (std::size_t n : next) filled[n] = true;
        frontier = std::move(next);
    }
    for (std::uint32_t& l : label)
        if (l == kMixedCharts) l = 0;
    out.ids = std::move(label);
    return out;
}

DenoiseGuide atlas_denoise_guide(const GltfScene& atlas_scene, const Manifest& manifest) {
    DenoiseGuide guide;
    guide.regions = atlas_chart_ids(atlas_scene, manifest.width, manifest.height).ids;
    return guide;
}

}  // namespace sunlapse
