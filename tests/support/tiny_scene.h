// Tiny scenes and packs for the runtime's tests, written from scratch (no
// Blender): a glTF with a floor, an optional box and a named camera looking
// straight down, and a pack of hand-set images that fits it.
#pragma once

#include <filesystem>
#include <string>

#include "sunlapse/pack.h"

namespace sunlapse::test {

struct TinySceneOptions {
    std::string camera_name = "Camera";
    bool with_box = true;       // a 1 m box floating at heights 1..2 m
    float floor_half_m = 8.0f;  // the floor spans [-h, h]^2 at y = 0
};

// Writes a .gltf (buffers embedded as a data URI). The camera is 10 m above
// the origin looking down, north (-Z) up in the image, yfov 0.9 rad.
void write_tiny_scene(const std::filesystem::path& path, const TinySceneOptions& options = {});

// A pack of width x height, K components, keyframes at 600, 720 and 840, a
// mean and a sky, with smooth made-up values; scene/scene_hash name `scene`.
Pack tiny_pack(int width, int height, int components, const std::filesystem::path& scene);

}  // namespace sunlapse::test
