#include "atlas_scene.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <vector>

namespace sunlapse::test {
namespace {

struct Part {
    std::string name;
    int material = 0;
    std::vector<float> positions, normals, uvs;
    std::vector<std::uint32_t> indices;
    // A quad p0..p3 (counter-clockwise seen from its front) with its lightmap
    // rectangle: p0 -> (u0, v0), p1 -> (u0, v1), p2 -> (u1, v1), p3 -> (u1, v0).
    void quad(const glm::vec3 (&p)[4], const glm::vec3& n, float u0, float v0, float u1, float v1) {
        const auto base = std::uint32_t(positions.size() / 3);
        const float uv[4][2] = {{u0, v0}, {u0, v1}, {u1, v1}, {u1, v0}};
        for (int i = 0; i < 4; ++i) {
            for (int c = 0; c < 3; ++c) {
                positions.push_back(p[i][c]);
                normals.push_back(n[c]);
            }
            uvs.push_back(uv[i][0]);
            uvs.push_back(uv[i][1]);
        }
        for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) indices.push_back(base + i);
    }
};

std::vector<Part> atlas_scene_parts() {
    const float h = kAtlasFloorHalfM, wall = kAtlasWallHeightM;
    std::vector<Part> parts(3);
    parts[0].name = "Floor";
    parts[0].material = 0;
    // Floor: (x, z) -> (u, v) = (0.05 + 0.4 (x + h) / 2h, 0.05 + 0.4 (z + h) / 2h).
    parts[0].quad({{-h, 0, -h}, {-h, 0, h}, {h, 0, h}, {h, 0, -h}}, {0, 1, 0}, 0.05f, 0.05f, 0.45f,
                  0.45f);
    parts[1].name = "NorthWall";
    parts[1].material = 1;
    parts[1].quad({{-h, 0, -h}, {h, 0, -h}, {h, wall, -h}, {-h, wall, -h}}, {0, 0, 1}, 0.55f, 0.05f,
                  0.95f, 0.25f);
    parts[2].name = "Box";
    parts[2].material = 2;
    const glm::vec3 lo = kAtlasBoxMin, hi = kAtlasBoxMax;
    Part& b = parts[2];
    // Six 0.12 x 0.12 charts in two rows, 0.04 apart (5 texels at 128).
    const auto cell = [](int i, float* u0, float* v0) {
        *u0 = 0.05f + 0.16f * float(i % 3);
        *v0 = 0.55f + 0.16f * float(i / 3);
    };
    float u0, v0;
    cell(0, &u0, &v0);
    b.quad({{lo.x, hi.y, lo.z}, {lo.x, hi.y, hi.z}, {hi.x, hi.y, hi.z}, {hi.x, hi.y, lo.z}},
           {0, 1, 0}, u0, v0, u0 + 0.12f, v0 + 0.12f);
    cell(1, &u0, &v0);
    b.quad({{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, lo.y, hi.z}, {lo.x, lo.y, hi.z}},
           {0, -1, 0}, u0, v0, u0 + 0.12f, v0 + 0.12f);
    cell(2, &u0, &v0);
    b.quad({{hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, hi.y, hi.z}, {hi.x, lo.y, hi.z}},
           {1, 0, 0}, u0, v0, u0 + 0.12f, v0 + 0.12f);
    cell(3, &u0, &v0);
    b.quad({{lo.x, lo.y, lo.z}, {lo.x, lo.y, hi.z}, {lo.x, hi.y, hi.z}, {lo.x, hi.y, lo.z}},
           {-1, 0, 0}, u0, v0, u0 + 0.12f, v0 + 0.12f);
    cell(4, &u0, &v0);
    b.quad({{lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}},
           {0, 0, 1}, u0, v0, u0 + 0.12f, v0 + 0.12f);
    cell(5, &u0, &v0);
    b.quad({{lo.x, lo.y, lo.z}, {lo.x, hi.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, lo.y, lo.z}},
           {0, 0, -1}, u0, v0, u0 + 0.12f, v0 + 0.12f);
    return parts;
}

}  // namespace

glm::vec2 atlas_scene_floor_uv1(float x_m, float z_m) {
    const float h = kAtlasFloorHalfM;
    return {0.05f + 0.4f * (x_m + h) / (2 * h), 0.05f + 0.4f * (z_m + h) / (2 * h)};
}

bool atlas_scene_box_shadows(const glm::vec3& p, const glm::vec3& d, float margin_m) {
    // Slab test of the ray p + t d, t > 0.
    float t_near = 0, t_far = std::numeric_limits<float>::infinity();
    for (int c = 0; c < 3; ++c) {
        const float lo = kAtlasBoxMin[c] - margin_m, hi = kAtlasBoxMax[c] + margin_m;
        if (d[c] == 0) {
            if (p[c] < lo || p[c] > hi) return false;
            continue;
        }
        float t0 = (lo - p[c]) / d[c], t1 = (hi - p[c]) / d[c];
        if (t0 > t1) std::swap(t0, t1);
        t_near = std::max(t_near, t0);
        t_far = std::min(t_far, t1);
    }
    return t_near <= t_far;
}

void write_atlas_scene(const std::filesystem::path& path, const AtlasSceneOptions& options) {
    using nlohmann::json;
    const std::vector<Part> parts = atlas_scene_parts();
    std::vector<unsigned char> bin;
    json views = json::array(), accessors = json::array(), meshes = json::array(),
         nodes = json::array();
    const auto add = [&](const void* data, std::size_t bytes, int target, int components,
                         std::size_t count, int component_type, const char* type) {
        while (bin.size() % 4) bin.push_back(0);
        const std::size_t offset = bin.size();
        bin.resize(offset + bytes);
        std::memcpy(bin.data() + offset, data, bytes);
        views.push_back(
            {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}, {"target", target}});
        json accessor = {{"bufferView", int(views.size()) - 1},
                         {"componentType", component_type},
                         {"count", count},
                         {"type", type}};
        if (components == 3 && component_type == 5126) {
            // glTF requires POSITION's bounds.
            const float* v = static_cast<const float*>(data);
            std::vector<float> lo(3, 1e30f), hi(3, -1e30f);
            for (std::size_t i = 0; i < count; ++i)
                for (int c = 0; c < 3; ++c) {
                    lo[c] = std::min(lo[c], v[i * 3 + c]);
                    hi[c] = std::max(hi[c], v[i * 3 + c]);
                }
            accessor["min"] = lo;
            accessor["max"] = hi;
        }
        accessors.push_back(accessor);
        return int(accessors.size()) - 1;
    };
    for (const Part& part : parts) {
        const std::size_t n = part.positions.size() / 3;
        json attributes;
        attributes["POSITION"] =
            add(part.positions.data(), part.positions.size() * 4, 34962, 3, n, 5126, "VEC3");
        attributes["NORMAL"] =
            add(part.normals.data(), part.normals.size() * 4, 34962, 0, n, 5126, "VEC3");
        if (options.own_lightmap_uvs) {
            attributes["TEXCOORD_0"] =
                add(part.uvs.data(), part.uvs.size() * 4, 34962, 2, n, 5126, "VEC2");
            attributes["TEXCOORD_1"] =
                add(part.uvs.data(), part.uvs.size() * 4, 34962, 2, n, 5126, "VEC2");
        }
        const int indices = add(part.indices.data(), part.indices.size() * 4, 34963, 1,
                                part.indices.size(), 5125, "SCALAR");
        meshes.push_back(
            {{"name", part.name},
             {"primitives",
              {{{"attributes", attributes}, {"indices", indices}, {"material", part.material}}}}});
        nodes.push_back({{"name", part.name}, {"mesh", int(meshes.size()) - 1}});
    }
    // South of the court, 1.6 m up, looking north (a camera's -Z).
    nodes.push_back({{"name", options.camera_name}, {"camera", 0}, {"translation", {0, 1.6, 6}}});
    json scene_nodes = json::array();
    for (std::size_t i = 0; i < nodes.size(); ++i) scene_nodes.push_back(i);
    const auto material = [](const char* name, float r, float g, float b) {
        return json{{"name", name},
                    {"pbrMetallicRoughness",
                     {{"baseColorFactor", {r, g, b, 1.0}},
                      {"metallicFactor", 0.0},
                      {"roughnessFactor", 1.0}}}};
    };
    while (bin.size() % 4) bin.push_back(0);
    const json gltf = {
        {"asset", {{"version", "2.0"}, {"generator", "sunlapse tests/support/atlas_scene"}}},
        {"scene", 0},
        {"scenes", {{{"nodes", scene_nodes}}}},
        {"nodes", nodes},
        {"meshes", meshes},
        {"materials",
         {material("Floor", 0.6f, 0.6f, 0.6f), material("RedWall", 0.7f, 0.2f, 0.15f),
          material("White", 0.8f, 0.8f, 0.8f)}},
        {"cameras",
         {{{"type", "perspective"},
           {"perspective", {{"yfov", 0.9}, {"znear", 0.05}, {"aspectRatio", 1.0}}}}}},
        {"buffers", {{{"byteLength", bin.size()}}}},
        {"bufferViews", views},
        {"accessors", accessors}};
    std::string text = gltf.dump();
    while (text.size() % 4) text += ' ';
    const auto u32 = [](std::ofstream& out, std::uint32_t v) {
        out.write(reinterpret_cast<const char*>(&v), 4);
    };
    std::ofstream out(path, std::ios::binary);
    u32(out, 0x46546C67);  // "glTF"
    u32(out, 2);
    u32(out, std::uint32_t(12 + 8 + text.size() + 8 + bin.size()));
    u32(out, std::uint32_t(text.size()));
    u32(out, 0x4E4F534A);  // "JSON"
    out.write(text.data(), std::streamsize(text.size()));
    u32(out, std::uint32_t(bin.size()));
    u32(out, 0x004E4942);  // "BIN\0"
    out.write(reinterpret_cast<const char*>(bin.data()), std::streamsize(bin.size()));
}

std::filesystem::path write_atlas_spec(const std::filesystem::path& dir,
                                       const std::filesystem::path& scene, const AtlasSpec& s) {
    nlohmann::json spec{
        {"scene", scene.string()},
        {"camera", "Camera"},
        {"location", {{"latitude", 55.49}, {"longitude", 9.47}, {"utc_offset_hours", 2}}},
        {"date", "2026-06-21"},
        {"minutes", {{"first", s.first_minute}, {"last", s.last_minute}, {"step", s.step_minutes}}},
        {"image", {{"width", s.side}, {"height", s.side}}},
        {"render", {{"renderer", "blender"}, {"samples", s.samples}, {"bounces", s.bounces}}},
        {"mode", "atlas"},
        {"atlas", {{"texels_per_meter", s.texels_per_meter}}}};
    if (s.probe_spacing_m > 0) spec["probes"] = {{"spacing_m", s.probe_spacing_m}};
    const std::filesystem::path path = dir / "spec.json";
    std::ofstream(path) << spec.dump(2);
    return path;
}

}  // namespace sunlapse::test
