// Irradiance probes: a coarse grid of points inside the scene whose incoming
// light is baked through the same pipeline as the images (GI - direct, the
// scene's keyframes, PCA over time), so that objects added at run time follow
// the day's indirect light. docs/probes.md documents the whole path.
//
// Grid. counts (nx, ny, nz) probes, probe (i, j, k) at
//     origin + (i sx, j sy, k sz),   index p = i + nx (j + ny k),
// glTF world axes, metres. The grid fills the scene's bounds with cells of
// about the spec's spacing and puts each probe at a cell's centre, so no probe
// lies on the bounds themselves (the outer walls of a closed room).
//
// Bake tiles. Each frame, the renderer writes for every probe a lat-long tile
// of kProbeTileWidth x kProbeTileHeight texels: texel (x, y), row 0 at the top,
// holds the INDIRECT radiance a white Lambert surface (albedo 1) at the probe
// would reflect (GI - direct: Cycles' indirect light pass of the same
// samples, so the subtraction adds no noise) with its normal along
//     d(theta, phi) = (sin theta cos phi, cos theta, sin theta sin phi),
//     theta = pi (y + 0.5) / H  (from +Y, up),  phi = 2 pi (x + 0.5) / W,
// i.e. E(d) / pi for the irradiance E(d) (the atlas's "radiance per unit
// albedo"). A frame's tiles sit side by side in one float RGB EXR, probe p in
// columns [p W, (p + 1) W): size (W P) x H. The sky's strip (once, at scale
// 1) holds all of the sky's light, direct and bounced, as sky.exr does.
//
// Spherical harmonics. Order 2 (L2, 9 coefficients per colour channel): the
// irradiance of ANY distant lighting is within a few per cent of its L2
// projection (Ramamoorthi & Hanrahan 2001: the clamped-cosine kernel leaves
// under 1 % of its energy above l = 2), while L1 misses the l = 2 band's
// ~10 %, which is what separates a sunlit floor patch below a probe from the
// walls beside it. The coefficients are of the function E(d) / pi itself (not
// of the radiance), so evaluating them at a normal gives the reflected
// radiance per unit albedo directly:  L_out = albedo x max(0, sum_i c_i Y_i(n)).
#pragma once

#include <array>
#include <filesystem>
#include <glm/vec3.hpp>
#include <optional>
#include <string>

#include "sunlapse/image.h"

namespace sunlapse {

inline constexpr int kProbeShOrder = 2;
inline constexpr int kProbeShCoefficients = (kProbeShOrder + 1) * (kProbeShOrder + 1);  // 9
inline constexpr int kProbeTileWidth = 8;   // phi samples
inline constexpr int kProbeTileHeight = 4;  // theta samples
// More probes than this is no longer "coarse" and makes the per-frame bake
// cost like another image's; the spec refuses it, naming the count.
inline constexpr int kMaxProbes = 4096;

struct ProbeGrid {
    glm::dvec3 origin{0.0};     // probe (0, 0, 0), world, metres
    glm::dvec3 spacing_m{1.0};  // between neighbours along x, y, z
    std::array<int, 3> counts{1, 1, 1};
    int tile_width = kProbeTileWidth;
    int tile_height = kProbeTileHeight;

    int count() const { return counts[0] * counts[1] * counts[2]; }
    glm::dvec3 position(int probe) const;
    // The size of one frame's tile strip.
    int strip_width() const { return tile_width * count(); }
    int strip_height() const { return tile_height; }
};

// The grid inside [bounds_min, bounds_max] with cells of about spacing_m
// (round(extent / spacing) cells per axis, at least one, probes at the cells'
// centres). Throws Error naming the count when it exceeds kMaxProbes.
ProbeGrid probe_grid_in_bounds(const glm::dvec3& bounds_min, const glm::dvec3& bounds_max,
                               double spacing_m);

// Bake-folder paths (relative) of a frame's probe strip and of the sky's.
std::string probe_indirect_path(int frame_index);
inline constexpr const char* kProbeSkyPath = "probes/sky.exr";

using ShCoefficients = std::array<glm::vec3, kProbeShCoefficients>;  // RGB per basis function

// The real SH basis Y_i(d), i = l (l + 1) + m, for a unit d (glTF axes; the
// polar axis is +Y, the standard constants 0.282095, 0.488603, 1.092548,
// 0.315392, 0.546274).
std::array<float, kProbeShCoefficients> sh_basis(const glm::vec3& d);

// sum_i c_i Y_i(d), unclamped.
glm::vec3 sh_evaluate(const ShCoefficients& c, const glm::vec3& d);

// The direction of texel (x, y) of a tile (see above) and the solid angle of
// its lat-long cell, steradians.
glm::vec3 probe_tile_direction(int x, int y, int width = kProbeTileWidth,
                               int height = kProbeTileHeight);
double probe_tile_solid_angle(int y, int width = kProbeTileWidth, int height = kProbeTileHeight);

// The L2 coefficients of probe `probe`'s tile in `strip`: the least-squares
// fit weighted by each texel's solid angle, i.e. the projection onto the nine
// basis functions with the sphere integral replaced by the tile's quadrature.
// Exact (to rounding) for any function that is itself of order <= 2.
ShCoefficients fit_probe_tile(const Image& strip, int probe, int width = kProbeTileWidth,
                              int height = kProbeTileHeight);

}  // namespace sunlapse
