#include "tiny_scene.h"

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <vector>

#include "sunlapse/files.h"
#include "sunlapse/gltf.h"

namespace sunlapse::test {
namespace {

std::string base64(const std::vector<unsigned char>& data) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < data.size(); i += 3) {
        const unsigned v = unsigned(data[i]) << 16 |
                           (i + 1 < data.size() ? unsigned(data[i + 1]) << 8 : 0u) |
                           (i + 2 < data.size() ? unsigned(data[i + 2]) : 0u);
        out += table[(v >> 18) & 63];
        out += table[(v >> 12) & 63];
        out += i + 1 < data.size() ? table[(v >> 6) & 63] : '=';
        out += i + 2 < data.size() ? table[v & 63] : '=';
    }
    return out;
}

struct MeshData {
    std::vector<float> positions, normals;
    std::vector<unsigned> indices;
    void quad(const float (&p)[4][3], const float (&n)[3]) {
        const unsigned base = unsigned(positions.size() / 3);
        for (const auto& v : p)
            for (int c = 0; c < 3; ++c) {
                positions.push_back(v[c]);
                normals.push_back(n[c]);
            }
        for (unsigned i : {0u, 1u, 2u, 0u, 2u, 3u}) indices.push_back(base + i);
    }
};

}  // namespace

void write_tiny_scene(const std::filesystem::path& path, const TinySceneOptions& o) {
    using nlohmann::json;
    std::vector<MeshData> meshes(o.with_box ? 2 : 1);
    const float h = o.floor_half_m;
    meshes[0].quad({{-h, 0, -h}, {-h, 0, h}, {h, 0, h}, {h, 0, -h}}, {0, 1, 0});
    if (o.with_box) {
        MeshData& b = meshes[1];
        const float lo = -0.5f, hi = 0.5f, y0 = 1.0f, y1 = 2.0f;
        b.quad({{lo, y1, lo}, {lo, y1, hi}, {hi, y1, hi}, {hi, y1, lo}}, {0, 1, 0});
        b.quad({{lo, y0, lo}, {hi, y0, lo}, {hi, y0, hi}, {lo, y0, hi}}, {0, -1, 0});
        b.quad({{hi, y0, lo}, {hi, y1, lo}, {hi, y1, hi}, {hi, y0, hi}}, {1, 0, 0});
        b.quad({{lo, y0, lo}, {lo, y0, hi}, {lo, y1, hi}, {lo, y1, lo}}, {-1, 0, 0});
        b.quad({{lo, y0, hi}, {hi, y0, hi}, {hi, y1, hi}, {lo, y1, hi}}, {0, 0, 1});
        b.quad({{lo, y0, lo}, {lo, y1, lo}, {hi, y1, lo}, {hi, y0, lo}}, {0, 0, -1});
    }
    std::vector<unsigned char> bytes;
    json views = json::array(), accessors = json::array(), gltf_meshes = json::array(),
         nodes = json::array();
    auto add_view = [&](const void* data, std::size_t size, int target) {
        while (bytes.size() % 4) bytes.push_back(0);
        const std::size_t offset = bytes.size();
        bytes.resize(offset + size);
        std::memcpy(bytes.data() + offset, data, size);
        views.push_back(
            {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}, {"target", target}});
        return int(views.size()) - 1;
    };
    for (std::size_t m = 0; m < meshes.size(); ++m) {
        const MeshData& d = meshes[m];
        const std::size_t n = d.positions.size() / 3;
        float lo[3] = {1e9f, 1e9f, 1e9f}, hi[3] = {-1e9f, -1e9f, -1e9f};
        for (std::size_t i = 0; i < n; ++i)
            for (int c = 0; c < 3; ++c) {
                lo[c] = std::min(lo[c], d.positions[i * 3 + c]);
                hi[c] = std::max(hi[c], d.positions[i * 3 + c]);
            }
        const int pv = add_view(d.positions.data(), d.positions.size() * 4, 34962);
        const int nv = add_view(d.normals.data(), d.normals.size() * 4, 34962);
        const int iv = add_view(d.indices.data(), d.indices.size() * 4, 34963);
        const int base = int(accessors.size());
        accessors.push_back({{"bufferView", pv},
                             {"componentType", 5126},
                             {"count", n},
                             {"type", "VEC3"},
                             {"min", {lo[0], lo[1], lo[2]}},
                             {"max", {hi[0], hi[1], hi[2]}}});
        accessors.push_back(
            {{"bufferView", nv}, {"componentType", 5126}, {"count", n}, {"type", "VEC3"}});
        accessors.push_back({{"bufferView", iv},
                             {"componentType", 5125},
                             {"count", d.indices.size()},
                             {"type", "SCALAR"}});
        gltf_meshes.push_back({{"primitives",
                                {{{"attributes", {{"POSITION", base}, {"NORMAL", base + 1}}},
                                  {"indices", base + 2},
                                  {"material", 0}}}}});
        nodes.push_back({{"name", m == 0 ? "Floor" : "Box"}, {"mesh", int(m)}});
    }
    const float s = std::sqrt(0.5f);
    nodes.push_back({{"name", o.camera_name},
                     {"camera", 0},
                     {"translation", {0, 10, 0}},
                     {"rotation", {-s, 0, 0, s}}});
    json scene_nodes = json::array();
    for (std::size_t i = 0; i < nodes.size(); ++i) scene_nodes.push_back(i);
    const json doc = {
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", {{{"nodes", scene_nodes}}}},
        {"nodes", nodes},
        {"meshes", gltf_meshes},
        {"materials",
         {{{"name", "Grey"},
           {"pbrMetallicRoughness",
            {{"baseColorFactor", {0.7, 0.7, 0.7, 1.0}},
             {"metallicFactor", 0.0},
             {"roughnessFactor", 1.0}}}}}},
        {"cameras",
         {{{"type", "perspective"},
           {"perspective",
            {{"yfov", 0.9}, {"aspectRatio", 4.0 / 3.0}, {"znear", 0.1}, {"zfar", 100}}}}}},
        {"accessors", accessors},
        {"bufferViews", views},
        {"buffers",
         {{{"byteLength", bytes.size()},
           {"uri", "data:application/octet-stream;base64," + base64(bytes)}}}}};
    write_text_file(path, doc.dump());
}

Pack tiny_pack(int width, int height, int components, const std::filesystem::path& scene) {
    Pack p;
    p.width = width;
    p.height = height;
    p.camera = "Camera";
    p.scene = scene.string();
    p.scene_hash = file_hash(scene);
    p.keyframe_minutes = {600, 720, 840};
    const int T = 3;
    for (int k = 0; k < components; ++k)
        for (int t = 0; t < T; ++t)
            p.coefficients.push_back(std::cos(float(k + 1) * float(t)) / float(k + 1));
    for (int t = 0; t < T; ++t) p.variance.push_back(float(T - t));
    for (int k = 0; k < components; ++k) {
        Image b(width, height, 3);
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x)
                for (int c = 0; c < 3; ++c)
                    b.at(x, y, c) = 0.3f * std::sin(float(x + 2 * y + c) * 0.3f * float(k + 1));
        p.basis.push_back(b);
    }
    Image mean(width, height, 3);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            for (int c = 0; c < 3; ++c)
                mean.at(x, y, c) = 2.0f + 0.5f * float(c) + 0.01f * float(x);
    p.mean = mean;
    p.sky = Image(width, height, 3, 1.5f);
    for (int m = 540; m <= 900; m += 30) {
        PackSunSample s;
        s.minute = m;
        const float a = float(m - 720) / 240.0f;  // -0.75..0.75
        s.direction = glm::normalize(glm::vec3(a, 1.0f, 0.3f));
        s.irradiance = glm::vec3(800.0f, 780.0f, 740.0f) * (1.0f - 0.5f * a * a);
        s.sky_scale = 1.0f - 0.5f * a * a;
        p.sun.push_back(s);
    }
    return p;
}

}  // namespace sunlapse::test
