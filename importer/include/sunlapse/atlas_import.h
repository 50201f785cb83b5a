// Atlas mode (free camera) in the importer: the pack of an atlas bake is
// drawn with the scene the atlas was baked through, so that the runtime
// samples exactly the lightmap UVs (TEXCOORD_1) the bake used. docs/atlas.md.
#pragma once

#include <filesystem>
#include <vector>

#include "sunlapse/manifest.h"
#include "sunlapse/pack.h"

namespace sunlapse {

// The absolute path of an atlas bake's scene (bake_dir / manifest.atlas_scene),
// checked: named by the manifest, present, a glTF whose every mesh has
// TEXCOORD_1. Throws Error naming the file and, for a mesh without lightmap
// UVs, the mesh.
std::filesystem::path atlas_pack_scene(const std::filesystem::path& bake_dir,
                                       const Manifest& manifest);

// The pack's sun table for an atlas bake: the sun (direction, irradiance,
// sky scale) every kSunTableStepMinutes and at every baked frame's minute,
// from the first frame to the last, as `plan` computes it from the
// manifest's location and date (sun.h). The runtime interpolates the table
// linearly (sun_at); between frames hours apart that is the chord of the
// sun's arc and a lerp of a concave irradiance, so a free camera's direct
// light between keyframes was off (measured: walls 3.4 % dark at 11:00
// between 10:00 and 12:00). Returns `frame_suns` unchanged when the
// manifest's frames are not that sun (a hand-made or synthetic bake) or it
// names no date.
inline constexpr int kSunTableStepMinutes = 5;
std::vector<PackSunSample> exact_sun_table(const Manifest& manifest,
                                           const std::vector<PackSunSample>& frame_suns);

}  // namespace sunlapse
