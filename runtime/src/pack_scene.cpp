#include "sunlapse/pack_scene.h"

#include "sunlapse/error.h"

namespace sunlapse {

namespace fs = std::filesystem;

PackScene load_pack_scene(const Pack& pack, const fs::path& pack_path, const fs::path& scene_path,
                          const std::function<void(const std::string&)>& warn) {
    PackScene out;
    if (!scene_path.empty()) {
        out.path = scene_path;
    } else {
        if (pack.scene.empty())
            throw Error(pack_path.string() + ": the pack names no scene; pass --scene S.glb");
        out.path = fs::path(pack.scene);
        if (out.path.is_relative()) out.path = pack_path.parent_path() / out.path;
        if (!fs::exists(out.path))
            throw Error(pack_path.string() + ": its scene " + out.path.string() +
                        " is missing; pass --scene S.glb");
    }
    out.scene = load_gltf(out.path);
    if (!pack.scene_hash.empty()) {
        const std::string& hash = out.scene.file_hash;
        if (hash != pack.scene_hash)
            warn("scene " + out.path.string() + " is not the file the pack was baked from (hash " +
                 hash + ", the pack has " + pack.scene_hash +
                 "); its indirect light may not fit this scene");
    }
    const GltfCamera* camera = out.scene.find_camera(pack.camera);
    if (!camera) {
        std::string names;
        for (const GltfCamera& c : out.scene.cameras)
            names += (names.empty() ? "" : ", ") + ("'" + c.name + "'");
        throw Error("scene " + out.path.string() + " has no camera '" + pack.camera +
                    "', the one the pack was baked with (it has " +
                    (names.empty() ? std::string("none") : names) + ")");
    }
    out.camera = *camera;
    return out;
}

}  // namespace sunlapse
