#include "sunlapse/basis_sparsity.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>

namespace sunlapse {

BasisTiles::BasisTiles(int width_, int height_, int tile_px_)
    : tile_px(tile_px_), width(width_), height(height_) {
    assert(tile_px_ >= 1 && "BasisTiles: tile_px must be at least 1");
    columns = (width + tile_px - 1) / tile_px;
    rows = (height + tile_px - 1) / tile_px;
}

long BasisTiles::pixels_in(int j) const {
    const int x0 = (j % columns) * tile_px, y0 = (j / columns) * tile_px;
    return long(std::min(tile_px, width - x0)) * long(std::min(tile_px, height - y0));
}

std::vector<double> tile_energies(const Pack& pack, const BasisTiles& tiles) {
    const int K = pack.components(), T = pack.keyframes();
    std::vector<double> energies(std::size_t(tiles.count()) * std::size_t(K), 0.0);
    for (int k = 0; k < K; ++k) {
        double c_squares = 0;
        for (int t = 0; t < T; ++t) {
            const double c = pack.coefficients[std::size_t(k) * T + t];
            c_squares += c * c;
        }
        const Image& b = pack.basis[std::size_t(k)];
        for (int y = 0; y < b.height; ++y)
            for (int x = 0; x < b.width; ++x) {
                double b_squares = 0;
                for (int c = 0; c < b.channels; ++c)
                    b_squares += double(b.at(x, y, c)) * b.at(x, y, c);
                energies[std::size_t(tiles.tile_of(x, y)) * K + k] += b_squares;
            }
        for (int j = 0; j < tiles.count(); ++j) energies[std::size_t(j) * K + k] *= c_squares;
    }
    return energies;
}

std::vector<int> components_by_energy(const std::vector<double>& energies, int K) {
    const std::size_t tiles = K > 0 ? energies.size() / std::size_t(K) : 0;
    std::vector<int> order(energies.size());
    for (std::size_t j = 0; j < tiles; ++j) {
        int* o = order.data() + j * K;
        const double* e = energies.data() + j * K;
        std::iota(o, o + K, 0);
        std::stable_sort(o, o + K, [&](int a, int b) { return e[a] > e[b]; });
    }
    return order;
}

std::vector<int> components_for_energy(const std::vector<double>& energies,
                                       const std::vector<int>& order, int K, double fraction) {
    const std::size_t tiles = K > 0 ? energies.size() / std::size_t(K) : 0;
    std::vector<int> kept(tiles, std::min(K, 1));
    if (!(fraction > 0)) return kept;
    for (std::size_t j = 0; j < tiles; ++j) {
        const double* e = energies.data() + j * K;
        const int* o = order.data() + j * K;
        const double total = std::accumulate(e, e + K, 0.0);
        double held = 0;
        int n = 0;
        while (n < K && held < fraction * total) held += e[o[n++]];
        kept[j] = std::max(1, n);
    }
    return kept;
}

Pack sparse_basis(const Pack& pack, const BasisTiles& tiles, const std::vector<int>& order,
                  const std::vector<int>& kept) {
    const int K = pack.components();
    assert(int(kept.size()) == tiles.count() && order.size() == kept.size() * std::size_t(K) &&
           "sparse_basis: kept and order must cover every tile");
    // zeroed[j * K + k]: component k is not among tile j's first kept[j].
    std::vector<std::uint8_t> zeroed(order.size(), 1);
    for (int j = 0; j < tiles.count(); ++j)
        for (int r = 0; r < std::min(K, kept[j]); ++r)
            zeroed[std::size_t(j) * K + order[std::size_t(j) * K + r]] = 0;
    Pack out = pack;
    for (int k = 0; k < K; ++k) {
        Image& b = out.basis[std::size_t(k)];
        for (int y = 0; y < b.height; ++y)
            for (int x = 0; x < b.width; ++x)
                if (zeroed[std::size_t(tiles.tile_of(x, y)) * K + k])
                    for (int c = 0; c < b.channels; ++c) b.at(x, y, c) = 0.0f;
    }
    return out;
}

int grown_components(int kept, int K) {
    return std::min(K, std::max(kept + 1, int(std::ceil(1.5 * kept))));
}

void mark_failing_tiles(const BasisTiles& tiles, const std::vector<std::uint8_t>& failure_map,
                        int reach_px, std::vector<std::uint8_t>& marked) {
    marked.resize(std::size_t(tiles.count()), 0);
    if (failure_map.size() != std::size_t(tiles.width) * std::size_t(tiles.height)) return;
    for (int y = 0; y < tiles.height; ++y)
        for (int x = 0; x < tiles.width; ++x) {
            if (!failure_map[std::size_t(y) * tiles.width + x]) continue;
            const int x0 = std::max(0, x - reach_px), x1 = std::min(tiles.width - 1, x + reach_px);
            const int y0 = std::max(0, y - reach_px), y1 = std::min(tiles.height - 1, y + reach_px);
            for (int ty = y0 / tiles.tile_px; ty <= y1 / tiles.tile_px; ++ty)
                for (int tx = x0 / tiles.tile_px; tx <= x1 / tiles.tile_px; ++tx)
                    marked[std::size_t(ty) * tiles.columns + tx] = 1;
        }
}

double mean_kept(const BasisTiles& tiles, const std::vector<int>& kept) {
    double sum = 0, pixels = 0;
    for (int j = 0; j < tiles.count(); ++j) {
        sum += double(kept[j]) * double(tiles.pixels_in(j));
        pixels += double(tiles.pixels_in(j));
    }
    return pixels > 0 ? sum / pixels : 0.0;
}

double nonzero_fraction(const BasisTiles& tiles, const std::vector<int>& kept, int K) {
    return K > 0 ? mean_kept(tiles, kept) / double(K) : 0.0;
}

Image kept_image(const BasisTiles& tiles, const std::vector<int>& kept, int K) {
    Image out(tiles.width, tiles.height, 3, 0.0f);
    for (int y = 0; y < tiles.height; ++y)
        for (int x = 0; x < tiles.width; ++x) {
            const float grey = K > 0 ? float(kept[tiles.tile_of(x, y)]) / float(K) : 0.0f;
            for (int c = 0; c < 3; ++c) out.at(x, y, c) = grey;
        }
    return out;
}

}  // namespace sunlapse
