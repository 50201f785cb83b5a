// Atlas mode (free camera) in the importer: the pack of an atlas bake is
// drawn with the scene the atlas was baked through, so that the runtime
// samples exactly the lightmap UVs (TEXCOORD_1) the bake used. docs/atlas.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "sunlapse/denoise.h"
#include "sunlapse/gltf.h"
#include "sunlapse/manifest.h"
#include "sunlapse/pack.h"

namespace sunlapse {

// An atlas bake's scene (bake_dir / manifest.atlas_scene), loaded once and
// checked: named by the manifest, present, a glTF whose every mesh has
// TEXCOORD_1 (check_scene_for_mode(), as the runtime checks it). `path` is
// absolute. Throws Error naming the file and, for a mesh without lightmap
// UVs, the mesh.
struct AtlasPackScene {
    std::filesystem::path path;
    GltfScene scene;
};
AtlasPackScene atlas_pack_scene(const std::filesystem::path& bake_dir, const Manifest& manifest);

// A manifest frame's sun as the pack stores it: the direction normalised
// (the manifest's is rounded by its JSON text), irradiance and sky scale.
PackSunSample pack_sun_sample(const ManifestFrame& frame);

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

// The sky-only background of an atlas bake, DIR/sky_environment.exr
// (bake_scripts/blender_sky_environment.py): six faces N x N of the world at
// sky scale 1 as a cubemap strip N x 6N (cubemap.h), what a free camera sees
// where it meets no surface; the pack's optional `sky_environment`. Absent
// (a bake from before it): nullopt, and the runtime draws no background.
// Throws Error naming the file when it is not an RGB strip of six square
// faces with finite, non-negative values.
inline constexpr const char* kAtlasSkyEnvironmentFile = "sky_environment.exr";
std::optional<Image> atlas_sky_environment(const std::filesystem::path& bake_dir);

// The charts of an atlas, for the denoiser's regions (denoise.h
// DenoiseGuide::regions; docs/atlas.md "Chart ids"): neighbouring texels of
// an atlas may be another surface with other light, so an atlas is denoised
// only within each chart.
//
// A chart is a connected island of TEXCOORD_1: triangles joined by a shared
// vertex or by vertices with bit-identical lightmap UVs (an exporter splits
// vertices at normal and material seams, not the island), over all meshes
// (generated charts are padded apart, so no two islands share a UV point).
// Texel (x, y) is the atlas contract's: uv1 ((x + 0.5) / W, (y + 0.5) / H).
// It belongs to a chart when its centre lies in one of the chart's
// triangles (edges included), as Cycles' bake rasterises, or when it is in
// the ring the bake's EXTEND margin fills around the chart: up to
// `margin_texels` steps of 4-neighbour dilation away (a Manhattan distance;
// Blender 3.4 leaves the ring's diagonal corners black, measured),
// nearer to this chart than to any other. Texels whose centre lies in two charts, ring texels as near
// to two charts (the margin averages both), and all others are 0. Ids are
// 1..charts in the order of the charts' first triangle.
// blender_atlas.py's CHART_PADDING_TEXELS: the bake margin (EXTEND) around every chart.
inline constexpr int kAtlasBakeMarginTexels = 4;
struct AtlasCharts {
    int width = 0, height = 0;
    std::vector<std::uint32_t> ids;  // width x height, row-major, row 0 at the top
    int charts = 0;                  // how many islands the scene's TEXCOORD_1 has
};
// Throws Error when the size is not positive or a mesh has no TEXCOORD_1 (naming it).
AtlasCharts atlas_chart_ids(const GltfScene& scene, int width, int height,
                            int margin_texels = kAtlasBakeMarginTexels);

// The denoiser's guide for an atlas bake: regions = atlas_chart_ids() of
// the bake's atlas scene (atlas_pack_scene()) at the manifest's size, so
// candidates and patches come only from a texel's own chart (no new bake
// output: existing atlas bakes denoise too). Throws what atlas_chart_ids()
// throws.
DenoiseGuide atlas_denoise_guide(const GltfScene& atlas_scene, const Manifest& manifest);

}  // namespace sunlapse
