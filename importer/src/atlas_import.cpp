#include "sunlapse/atlas_import.h"

#include "sunlapse/error.h"
#include "sunlapse/gltf.h"

namespace sunlapse {

namespace fs = std::filesystem;

fs::path atlas_pack_scene(const fs::path& bake_dir, const Manifest& manifest) {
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
    const GltfScene gltf = load_gltf(scene, /*geometry=*/true);
    for (const GltfMesh& mesh : gltf.meshes)
        if (mesh.uv1.empty())
            throw Error(scene.string() + ": mesh \"" + mesh.name +
                        "\" has no TEXCOORD_1 (lightmap UVs), so the atlas cannot be drawn on it");
    return scene;
}

}  // namespace sunlapse
