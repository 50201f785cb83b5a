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
//
// Column weights (optional, uncentred only): with W = diag(w_t), the basis is
// that of Y = X W, whose Gram is W G W = V diag(lambda) V^T: the spatial basis
// is U_K = X W V_K diag(lambda)^-1/2 (orthonormal), so each frame counts in it
// by w_t (w_t = 1 / ||x_t||: every frame counts equally, where the plain PCA
// minimises the ABSOLUTE squared error and leaves the dim frames of a day the
// largest RELATIVE errors). Each frame's coefficients are still the projection
// of the unweighted frame onto that basis, U_K^T x_t, so X ~= U_K U_K^T X and
// the pack's format (basis images, K x T coefficients) does not change. Both
// come from G itself, so weighting costs no extra pass:
//   B = X W V_K (pass 2),  coefficients = diag(lambda)^-1 V_K^T W G.
// With w = 1 this is the plain case above (diag(lambda)^-1 V^T G = V^T).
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
    // The unweighted Gram matrix G = X^T X (T x T, symmetric; uncentred even
    // when `centred`), kept so that reweighted() and the weighted
    // coefficients need no pass over X.
    std::vector<double> gram;
    std::vector<double> weights;  // w_t the basis was found with; empty: all 1

    double total() const;  // sum of lambda = ||W X||_F^2 (or ||X_c||_F^2)
    double captured(
        int components) const;  // fraction of total held by the first K (1 when total is 0)
    // The smallest K whose captured() reaches `fraction` (in (0, 1]); at least 1 when T > 0.
    int components_for(double fraction) const;
    // Fraction of the UNWEIGHTED ||X||_F^2 that the projection onto the first
    // K basis images holds (= captured() when unweighted; uncentred only).
    double energy_captured(int components) const;
};

// Pass 1. Throws nothing for valid input; asserts rows > 0 and frames > 0,
// and that column weights (empty, or T finite values > 0) come without centring.
TemporalSpectrum temporal_spectrum(std::size_t rows, int frames, const TileSource& source,
                                   bool centre = false, const StreamingOptions& options = {},
                                   const std::vector<double>& column_weights = {});

// The same spectrum decomposed with other column weights (empty: none), from
// its stored Gram matrix: no pass over X. Asserts an uncentred spectrum.
TemporalSpectrum reweighted(const TemporalSpectrum& spectrum,
                            const std::vector<double>& column_weights);

// w_t = 1 / ||x_t|| from the Gram diagonal (1 for an all-zero frame, which
// adds nothing to the basis whatever its weight): every frame counts equally.
std::vector<double> inverse_norm_weights(const TemporalSpectrum& spectrum);

struct TemporalBasis {
    int components = 0;                     // K
    int frames = 0;                         // T
    std::vector<std::vector<float>> basis;  // K vectors of N floats (B = X V_K)
    std::vector<float> mean;                // N floats when centred, else empty
    // K x T row-major: [k * T + t] = V(t, k) (weighted: the projection above)
    std::vector<float> coefficients;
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

// The basis as RGB images of width x height pixels (width x height x 3 ==
// N), each divided by its peak |value| so that half's range stays safe
// whatever the scene's units; the peaks move into the K x T coefficients
// returned beside them (a basis image that is all zero keeps scale 1). The
// pack's images and the irradiance probes' strips are stored this way.
struct UnitPeakBasis {
    std::vector<Image> images;
    std::vector<float> coefficients;  // [k * T + t]
};
UnitPeakBasis unit_peak_basis(const TemporalBasis& basis, int width, int height);

}  // namespace sunlapse
