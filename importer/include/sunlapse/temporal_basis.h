// PCA over time (paper §3.2): frames are the columns of X (N = pixels x
// channels rows, T columns). Two streaming passes over X in row tiles, so
// peak memory is one tile of all T frames per thread plus the T x T Gram
// matrix and the outputs, independent of the image size:
//   pass 1  G = X^T X (T x T), accumulated tile by tile (float products per
//           tile, summed in double); eigendecomposition G = V diag(lambda) V^T
//           (Eigen's SelfAdjointEigenSolver), lambda descending.
//   pass 2  B = X V_K (N x K): basis image k is column k.
// Then X ~= B V_K^T: the temporal coefficient of component k at frame t is
// V(t, k), so basis images carry the magnitude and coefficients are unit-norm
// over time.
//
// Mean-centring (optional): with m = X 1 / T the per-row temporal mean,
// X_c = X - m 1^T has Gram (I - 11^T/T) G (I - 11^T/T), so it costs no extra
// pass; B = X_c V_K and the mean image m come from pass 2. docs/import.md
// records the measurement that decided the importer's default (uncentred).
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

namespace sunlapse {

// Fills `tile`, column-major row_count x T (tile[t * row_count + r] =
// X(row_begin + r, t)), with rows [row_begin, row_begin + row_count) of X.
// Called concurrently from several threads with disjoint row ranges.
using TileSource = std::function<void(std::size_t row_begin, std::size_t row_count, float* tile)>;

struct StreamingOptions {
    int threads = 2;  // tiles are split across this many threads
    std::size_t tile_rows =
        4096;  // rows per tile; tile memory = tile_rows * T * 4 bytes per thread
};

struct TemporalSpectrum {
    std::size_t rows = 0;  // N
    int frames = 0;        // T
    bool centred = false;
    std::vector<double> eigenvalues;   // lambda, descending, T of them (clamped at 0)
    std::vector<double> eigenvectors;  // V, T x T column-major: V(t, k) = [k * T + t]

    double total() const;  // sum of lambda = ||X||_F^2 (or ||X_c||_F^2)
    double captured(
        int components) const;  // fraction of total held by the first K (1 when total is 0)
    // The smallest K whose captured() reaches `fraction` (in (0, 1]); at least 1 when T > 0.
    int components_for(double fraction) const;
};

// Pass 1. Throws nothing for valid input; asserts rows > 0 and frames > 0.
TemporalSpectrum temporal_spectrum(std::size_t rows, int frames, const TileSource& source,
                                   bool centre = false, const StreamingOptions& options = {});

struct TemporalBasis {
    int components = 0;                     // K
    int frames = 0;                         // T
    std::vector<std::vector<float>> basis;  // K vectors of N floats (B = X V_K)
    std::vector<float> mean;                // N floats when centred, else empty
    std::vector<float> coefficients;        // K x T row-major: [k * T + t] = V(t, k)
};

// Pass 2: the first `components` basis vectors (and the mean when the spectrum is centred).
TemporalBasis temporal_basis(const TemporalSpectrum& spectrum, int components,
                             const TileSource& source, const StreamingOptions& options = {});

// The Gram matrix alone (T x T row-major, double), pass 1 without the solve;
// the benchmark times it to report GFLOP/s.
std::vector<double> gram_matrix(std::size_t rows, int frames, const TileSource& source,
                                const StreamingOptions& options = {});

}  // namespace sunlapse

#include "sunlapse/image.h"

namespace sunlapse {

// X with one column per image (all the same size): rows are pixel channels.
// The images must outlive the source.
TileSource image_columns(std::vector<const Image*> frames);

}  // namespace sunlapse
