// Tile-sparse storage of a pack's basis images (docs/pack.md "Tile-sparse
// basis", docs/import.md "Tile-sparse basis").
//
// The closed loop finds ONE K for the whole image, set by the few places
// where the day changes most (on the demo day: the sun patch leaving the
// right wall needs ~70 components there). Elsewhere the components beyond
// the first few hold mostly residual Monte Carlo noise, which ZIP cannot
// shrink. So, per image tile j (tile_px x tile_px pixels, all channels of a
// pixel together), only the K_j components with the largest tile energy
//
//     E_jk = (sum over keyframes t of c_k(t)^2) x (sum over tile j's values of B_k^2)
//
// (what component k's term c_k(t) B_k puts into the tile over the day) keep
// their values; the others become exactly 0 there. Zeros cost ZIP almost
// nothing. The result is an ordinary pack (K global basis images, K x T
// coefficients): the runtime and every reader are unchanged, and since the
// reconstruction is linear and per texel, a bilinear lookup across a tile
// border blends two per-texel reconstructions the importer judged.
//
// Which K_j suffice is the judge's decision (import.cpp, stage "sparsify"):
// K_j grows, tile by tile, where a frame still fails, until every frame
// passes; at K_j = K everywhere the pack is the float pack the loop verified.
#pragma once

#include <cstdint>
#include <vector>

#include "sunlapse/pack.h"

namespace sunlapse {

// An image of width x height pixels cut into tiles of tile_px x tile_px,
// numbered row-major from the top left; the last column and row of tiles
// are partial where tile_px does not divide the size.
struct BasisTiles {
    int tile_px = 16;
    int width = 0, height = 0;
    int columns = 0, rows = 0;

    BasisTiles() = default;
    BasisTiles(int width, int height, int tile_px);  // asserts tile_px >= 1
    int count() const { return columns * rows; }
    int tile_of(int x, int y) const { return (y / tile_px) * columns + x / tile_px; }
    // Pixels in tile j (tile_px^2 except at the right and bottom edges).
    long pixels_in(int j) const;
};

// E[j * K + k] as above, for the pack's K components and keyframes.
std::vector<double> tile_energies(const Pack& pack, const BasisTiles& tiles);

// Per tile, the components by descending energy (ties: lower k first):
// order[j * K + r] is tile j's r-th strongest component.
std::vector<int> components_by_energy(const std::vector<double>& energies, int K);

// Per tile, the fewest of its strongest components holding at least
// `fraction` of the tile's energy (at least 1, at most K; fraction <= 0: 1).
std::vector<int> components_for_energy(const std::vector<double>& energies,
                                       const std::vector<int>& order, int K, double fraction);

// The pack with, in each tile j, every component outside order's first
// kept[j] set to exactly 0 (coefficients and everything else unchanged).
Pack sparse_basis(const Pack& pack, const BasisTiles& tiles, const std::vector<int>& order,
                  const std::vector<int>& kept);

// Geometric growth of a tile's K_j: min(K, max(K_j + 1, ceil(1.5 K_j))), so
// a tile reaches K in O(log K) rounds of the (whole-day) judgement.
int grown_components(int kept, int K);

// The tiles holding a failed pixel of `failure_map` (width x height bytes,
// 1 = failed) or one within reach_px of one (the judge's blur carries a
// tile's error a few pixels into its neighbours); marks them in `marked`
// (one flag per tile).
void mark_failing_tiles(const BasisTiles& tiles, const std::vector<std::uint8_t>& failure_map,
                        int reach_px, std::vector<std::uint8_t>& marked);

// Mean K_j over the tiles, weighted by their pixels.
double mean_kept(const BasisTiles& tiles, const std::vector<int>& kept);
// The basis values kept (not zeroed) as a fraction of all K x pixels.
double nonzero_fraction(const BasisTiles& tiles, const std::vector<int>& kept, int K);

// K_j as an image for the report, the pack's size, every pixel of tile j
// grey K_j / K: where the day needs its components.
Image kept_image(const BasisTiles& tiles, const std::vector<int>& kept, int K);

}  // namespace sunlapse
