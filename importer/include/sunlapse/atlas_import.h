// Atlas mode (free camera) in the importer: the pack of an atlas bake is
// drawn with the scene the atlas was baked through, so that the runtime
// samples exactly the lightmap UVs (TEXCOORD_1) the bake used. docs/atlas.md.
#pragma once

#include <filesystem>

#include "sunlapse/manifest.h"

namespace sunlapse {

// The absolute path of an atlas bake's scene (bake_dir / manifest.atlas_scene),
// checked: named by the manifest, present, a glTF whose every mesh has
// TEXCOORD_1. Throws Error naming the file and, for a mesh without lightmap
// UVs, the mesh.
std::filesystem::path atlas_pack_scene(const std::filesystem::path& bake_dir,
                                       const Manifest& manifest);

}  // namespace sunlapse
