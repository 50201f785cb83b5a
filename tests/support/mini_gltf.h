// A glTF small enough to write by hand: one named camera node and nothing
// else, so spec and plan tests do not depend on the demo scene. And a tiny
// lightmapped scene (TEXCOORD_1) for the atlas mode's tests.
#pragma once

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace sunlapse::test {

inline void write_camera_only_gltf(const std::filesystem::path& path,
                                   const std::string& camera_name) {
    std::ofstream out(path);
    out << R"({"asset": {"version": "2.0"},
 "scenes": [{"nodes": [0]}], "scene": 0,
 "nodes": [{"name": ")"
        << camera_name << R"(", "camera": 0, "translation": [0, 1.5, 4]}],
 "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "aspectRatio": 1.333}}]}
)";
}

// A parallelogram o + s a + t b (s, t in [0, 1]) whose TEXCOORD_1 is
// uv1_o + s du + t dv: a chart of the atlas, an affine map the tests can
// invert analytically.
struct AtlasQuad {
    std::string name;
    glm::vec3 origin, edge_a, edge_b;  // world, metres
    glm::vec2 uv1_origin, uv1_a, uv1_b;
    glm::vec3 albedo;  // linear baseColorFactor
    bool has_uv1 = true;
    // When set, a COLOR_0 of this colour at every corner: glTF multiplies it
    // into the base colour, which sunlapse's renderers do not.
    std::optional<glm::vec3> vertex_color;
};

// Two charts: a 4 x 4 m floor (y = 0) in the atlas's left half and a
// 4 x 2 m wall (z = -2, facing +Z) in its right half, 0.05 of padding
// around each, distinct albedos.
inline std::vector<AtlasQuad> atlas_test_quads() {
    return {{"Floor",
             {-2, 0, -2},
             {4, 0, 0},
             {0, 0, 4},
             {0.05f, 0.1f},
             {0.4f, 0},
             {0, 0.8f},
             {0.8f, 0.6f, 0.4f}},
            {"Wall",
             {-2, 2, -2},
             {4, 0, 0},
             {0, -2, 0},
             {0.55f, 0.1f},
             {0.4f, 0},
             {0, 0.8f},
             {0.3f, 0.5f, 0.9f}}};
}

// Writes the quads as a .gltf with a .bin beside it, one mesh node per quad
// (named as the quad; TEXCOORD_1 unless has_uv1 is false, COLOR_0 where
// vertex_color is set) and a camera node
// `camera_name` at `eye` looking at `target` (up +Y), yfov 0.9 rad.
inline void write_atlas_gltf(const std::filesystem::path& path, const std::vector<AtlasQuad>& quads,
                             const std::string& camera_name, glm::vec3 eye, glm::vec3 target) {
    using nlohmann::json;
    std::vector<unsigned char> bytes;
    json views = json::array(), accessors = json::array(), meshes = json::array(),
         nodes = json::array(), materials = json::array();
    auto add = [&](const std::vector<float>& data, const char* type, int count, bool minmax) {
        const std::size_t offset = bytes.size();
        bytes.resize(offset + data.size() * 4);
        std::memcpy(bytes.data() + offset, data.data(), data.size() * 4);
        views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", data.size() * 4}});
        json a = {{"bufferView", views.size() - 1},
                  {"componentType", 5126},
                  {"count", count},
                  {"type", type}};
        if (minmax) {
            float lo[3] = {1e9f, 1e9f, 1e9f}, hi[3] = {-1e9f, -1e9f, -1e9f};
            for (std::size_t i = 0; i < data.size(); ++i) {
                lo[i % 3] = std::min(lo[i % 3], data[i]);
                hi[i % 3] = std::max(hi[i % 3], data[i]);
            }
            a["min"] = {lo[0], lo[1], lo[2]};
            a["max"] = {hi[0], hi[1], hi[2]};
        }
        accessors.push_back(a);
        return int(accessors.size()) - 1;
    };
    for (const AtlasQuad& q : quads) {
        std::vector<float> pos, nrm, uv;
        const glm::vec3 n = glm::normalize(glm::cross(q.edge_b, q.edge_a));
        for (auto [s, t] : {std::pair{0.f, 0.f}, {1.f, 0.f}, {1.f, 1.f}, {0.f, 1.f}}) {
            const glm::vec3 p = q.origin + s * q.edge_a + t * q.edge_b;
            const glm::vec2 u = q.uv1_origin + s * q.uv1_a + t * q.uv1_b;
            pos.insert(pos.end(), {p.x, p.y, p.z});
            nrm.insert(nrm.end(), {n.x, n.y, n.z});
            uv.insert(uv.end(), {u.x, u.y});
        }
        json attributes = {{"POSITION", add(pos, "VEC3", 4, true)},
                           {"NORMAL", add(nrm, "VEC3", 4, false)}};
        if (q.has_uv1) attributes["TEXCOORD_1"] = add(uv, "VEC2", 4, false);
        if (q.vertex_color) {
            std::vector<float> colors;
            for (int corner = 0; corner < 4; ++corner)
                colors.insert(colors.end(),
                              {q.vertex_color->x, q.vertex_color->y, q.vertex_color->z});
            attributes["COLOR_0"] = add(colors, "VEC3", 4, false);
        }
        // Wound counter-clockwise about n, as glTF's front faces are: (a, b)
        // is clockwise about b x a.
        const unsigned short index[6] = {0, 2, 1, 0, 3, 2};
        const std::size_t offset = bytes.size();
        bytes.resize(offset + sizeof index + 2);  // padded to 4 bytes for the next view
        std::memcpy(bytes.data() + offset, index, sizeof index);
        views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", sizeof index}});
        accessors.push_back({{"bufferView", views.size() - 1},
                             {"componentType", 5123},
                             {"count", 6},
                             {"type", "SCALAR"}});
        materials.push_back({{"name", q.name},
                             {"pbrMetallicRoughness",
                              {{"baseColorFactor", {q.albedo.x, q.albedo.y, q.albedo.z, 1.0}},
                               {"metallicFactor", 0.0}}}});
        meshes.push_back({{"primitives",
                           {{{"attributes", attributes},
                             {"indices", accessors.size() - 1},
                             {"material", materials.size() - 1}}}}});
        nodes.push_back({{"name", q.name}, {"mesh", meshes.size() - 1}});
    }
    // glm::lookAt is world-to-camera; the node holds camera-to-world, column-major.
    const glm::mat4 world = glm::inverse(glm::lookAt(eye, target, glm::vec3(0, 1, 0)));
    json matrix = json::array();
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) matrix.push_back(world[c][r]);
    nodes.push_back({{"name", camera_name}, {"camera", 0}, {"matrix", matrix}});
    json scene_nodes = json::array();
    for (std::size_t i = 0; i < nodes.size(); ++i) scene_nodes.push_back(i);
    const std::filesystem::path bin = std::filesystem::path(path).replace_extension(".bin");
    std::ofstream(bin, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    const json doc = {
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", {{{"nodes", scene_nodes}}}},
        {"nodes", nodes},
        {"meshes", meshes},
        {"materials", materials},
        {"cameras",
         {{{"type", "perspective"},
           {"perspective", {{"yfov", 0.9}, {"aspectRatio", 4.0 / 3.0}, {"znear", 0.05}}}}}},
        {"accessors", accessors},
        {"bufferViews", views},
        {"buffers", {{{"byteLength", bytes.size()}, {"uri", bin.filename().string()}}}}};
    std::ofstream(path) << doc.dump();
}

}  // namespace sunlapse::test
