// A small scene for the atlas (free camera) tests, written as a binary glTF
// without Blender: a 4 m x 4 m floor, a red north wall (4 m x 2 m) for
// colour bleeding, and a 1 m white box floating 0.5 m above the floor's
// centre (its underside sees only bounced light), plus a camera node. With
// own_lightmap_uvs, every mesh carries hand-laid TEXCOORD_1 charts (and the
// same as TEXCOORD_0); without, only positions and normals, so the bake
// generates lightmap UVs.
#pragma once

#include <filesystem>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <string>

namespace sunlapse::test {

struct AtlasSceneOptions {
    bool own_lightmap_uvs = false;
    std::string camera_name = "Camera";
};

// Geometry of the scene, glTF world axes (+Y up, -Z north), metres.
inline constexpr float kAtlasFloorHalfM = 2.0f;   // floor x, z in [-2, 2] at y = 0
inline constexpr float kAtlasWallHeightM = 2.0f;  // wall at z = -2, facing +Z
inline const glm::vec3 kAtlasBoxMin{-0.5f, 0.5f, -0.5f}, kAtlasBoxMax{0.5f, 1.5f, 0.5f};

// Writes the scene as .glb.
void write_atlas_scene(const std::filesystem::path& path, const AtlasSceneOptions& options = {});

// An atlas bake spec of a scene (camera "Camera", Kolding on the 2026
// solstice, Blender): the minutes, samples, density, atlas side and bounces,
// and a probe grid when probe_spacing_m > 0.
struct AtlasSpec {
    int first_minute = 600, last_minute = 840, step_minutes = 120;
    int samples = 16;
    double texels_per_meter = 12;
    int side = 128;  // the atlas is side x side texels
    int bounces = 3;
    double probe_spacing_m = 0;  // 0: no probes
};

// Writes the spec as dir / "spec.json" and returns that path.
std::filesystem::path write_atlas_spec(const std::filesystem::path& dir,
                                       const std::filesystem::path& scene, const AtlasSpec& spec);

// With own_lightmap_uvs: the TEXCOORD_1 of a floor point (x, z): the floor's
// chart is u in [0.05, 0.45] along x, v in [0.05, 0.45] along z.
glm::vec2 atlas_scene_floor_uv1(float x_m, float z_m);

// True when the segment from p toward the sun (unit direction) hits the box
// grown by margin_m on every side (a negative margin shrinks it).
bool atlas_scene_box_shadows(const glm::vec3& p, const glm::vec3& toward_sun, float margin_m);

}  // namespace sunlapse::test
