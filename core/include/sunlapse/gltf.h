// The one door to glTF (tinygltf). Loads a .glb/.gltf into flat, world-space
// triangle meshes, materials and cameras, in glTF's axes (+X east, +Y up,
// -Z north) and metres.
#pragma once

#include <filesystem>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <optional>
#include <string>
#include <vector>

#include "sunlapse/image.h"

namespace sunlapse {

struct GltfCamera {
    std::string name;      // the node's name
    float yfov_radians = 0.8f;
    bool perspective = true;       // false: orthographic, or a perspective one without a yfov
    bool named_by_parent = false;  // an unnamed node, named here after its parent
    glm::mat4 world{1.0f}; // camera-to-world; the camera looks down its local -Z
    glm::vec3 position() const { return glm::vec3(world[3]); }
};

struct GltfMaterial {
    std::string name;
    glm::vec4 base_color{1.0f};     // linear RGBA factor
    int base_color_texture = -1;    // index into GltfScene::textures, or -1
    int base_color_texcoord = 0;    // the UV set it is sampled with: 0 (uv0) or 1 (uv1)
    float roughness = 1.0f;
    float metallic = 0.0f;
};

struct GltfMesh {
    std::string name;               // the node's name
    int material = -1;              // index into materials, or -1 (white Lambert)
    std::vector<glm::vec3> positions;  // world space
    std::vector<glm::vec3> normals;    // world space, unit
    std::vector<glm::vec2> uv0;        // TEXCOORD_0 (empty when absent)
    std::vector<glm::vec2> uv1;        // TEXCOORD_1, lightmap UVs (empty when absent)
    std::vector<unsigned> indices;     // triangles
};

struct GltfScene {
    std::vector<GltfMesh> meshes;
    std::vector<GltfMaterial> materials;
    std::vector<Image> textures;       // decoded 8-bit images, values / 255 (sRGB-encoded)
    std::vector<GltfCamera> cameras;
    glm::vec3 bounds_min{0.0f}, bounds_max{0.0f};
    std::string file_hash;  // file_hash() of the file it was loaded from, from the same read

    const GltfCamera* find_camera(const std::string& name) const;
};

// Loads the whole scene; with geometry = false only cameras and bounds are
// filled (cheap, for `plan`). Throws Error naming the file on failure.
GltfScene load_gltf(const std::filesystem::path& path, bool geometry = true);

// Hex digest of a file's bytes (FNV-1a 64), to tie packs to the scene they came from.
std::string file_hash(const std::filesystem::path& path);

}  // namespace sunlapse
