// The scene a pack is drawn over: the glTF it was baked from (or another one
// the user names), checked against the pack. Pure: no GL.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "sunlapse/gltf.h"
#include "sunlapse/pack.h"

namespace sunlapse {

struct PackScene {
    std::filesystem::path path;
    GltfScene scene;
    GltfCamera camera;  // the pack's camera, found by name
};

// Loads `scene_path`, or when empty the pack's own scene (pack.scene; a
// relative path is taken from the pack's folder). A file whose hash differs
// from pack.scene_hash is used after calling warn(message). Throws Error when
// the scene is missing or unreadable, or lacks the pack's camera (naming the
// cameras it has).
PackScene load_pack_scene(const Pack& pack, const std::filesystem::path& pack_path,
                          const std::filesystem::path& scene_path,
                          const std::function<void(const std::string&)>& warn);

}  // namespace sunlapse
