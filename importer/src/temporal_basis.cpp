// The only importer file that uses Eigen, so its SIMD flags (importer/CMakeLists.txt)
// cannot meet a differently-compiled copy of the same Eigen templates elsewhere.
#include "sunlapse/temporal_basis.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <mutex>
#include <thread>

#ifdef SUNLAPSE_PCA_OPENBLAS
// OpenBLAS's own (openblas_config.h, under a per-variant include folder).
extern "C" void openblas_set_num_threads(int threads);
#endif

namespace sunlapse {

namespace {

using MatrixF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;
using MatrixD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>;

int thread_count(std::size_t rows, const StreamingOptions& options) {
    const std::size_t tile_rows = std::max<std::size_t>(1, options.tile_rows);
    const std::size_t tiles = (rows + tile_rows - 1) / tile_rows;
    return int(std::clamp<std::size_t>(std::size_t(std::max(1, options.threads)), 1,
                                       std::max<std::size_t>(1, tiles)));
}

// The tiles are spread over our own threads, so each BLAS call runs on the
// thread that makes it: OpenBLAS's threads on top of ours contend (the Gram
// pass of bench_pca took 2.4 s so, against 0.76 s). The setting is the
// process's; nothing else in sunlapse calls BLAS.
void one_blas_thread_per_caller() {
#ifdef SUNLAPSE_PCA_OPENBLAS
    static std::once_flag once;
    std::call_once(once, [] { openblas_set_num_threads(1); });
#endif
}

// Runs body(thread, row_begin, row_count) over all tiles, tiles interleaved
// across threads (tile i on thread i % threads) so uneven tiles balance.
template <typename Body>
void for_each_tile(std::size_t rows, const StreamingOptions& options, Body body) {
    one_blas_thread_per_caller();
    const std::size_t tile_rows = std::max<std::size_t>(1, options.tile_rows);
    const std::size_t tiles = (rows + tile_rows - 1) / tile_rows;
    const int threads = thread_count(rows, options);
    auto run = [&](int thread) {
        for (std::size_t tile = std::size_t(thread); tile < tiles; tile += std::size_t(threads)) {
            const std::size_t begin = tile * tile_rows;
            body(thread, begin, std::min(tile_rows, rows - begin));
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(run, t);
    run(0);
    for (std::thread& t : pool) t.join();
}

MatrixD gram(std::size_t rows, int T, const TileSource& source, const StreamingOptions& options) {
    const int threads = thread_count(rows, options);
    std::vector<MatrixD> partial(std::size_t(threads), MatrixD::Zero(T, T));
    std::vector<MatrixF> tile_buffer(static_cast<std::size_t>(threads));
    std::vector<MatrixF> tile_gram(std::size_t(threads), MatrixF(T, T));
    for_each_tile(rows, options, [&](int thread, std::size_t begin, std::size_t count) {
        MatrixF& tile = tile_buffer[thread];
        if (tile.rows() != Eigen::Index(count)) tile.resize(Eigen::Index(count), T);
        source(begin, count, tile.data());
        // Float products within a tile (fast), summed across tiles in double
        // (4096-row float sums lose ~1e-7 relative; across 10^5 tiles they would not).
        MatrixF& g = tile_gram[thread];
        g.setZero();
        g.selfadjointView<Eigen::Lower>().rankUpdate(tile.transpose());
        partial[thread].triangularView<Eigen::Lower>() += g.cast<double>();
    });
    MatrixD G = MatrixD::Zero(T, T);
    for (const MatrixD& p : partial) G += p;
    G.triangularView<Eigen::StrictlyUpper>() = G.transpose();
    return G;
}

}  // namespace

double TemporalSpectrum::total() const {
    double sum = 0;
    for (double l : eigenvalues) sum += l;
    return sum;
}

double TemporalSpectrum::captured(int components) const {
    const double all = total();
    if (all <= 0) return 1.0;
    double sum = 0;
    for (int k = 0; k < std::min<int>(components, int(eigenvalues.size())); ++k)
        sum += eigenvalues[k];
    return std::min(1.0, sum / all);
}

int TemporalSpectrum::components_for(double fraction) const {
    const int T = int(eigenvalues.size());
    for (int k = 1; k <= T; ++k)
        if (captured(k) >= fraction) return k;
    return T;
}

std::vector<double> gram_matrix(std::size_t rows, int frames, const TileSource& source,
                                const StreamingOptions& options) {
    assert(rows > 0 && frames > 0 && "gram_matrix: needs rows and frames");
    const MatrixD G = gram(rows, frames, source, options);
    std::vector<double> out(std::size_t(frames) * frames);
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        out.data(), frames, frames) = G;
    return out;
}

namespace {

[[maybe_unused]] bool valid_weights(const std::vector<double>& weights, int T) {
    if (weights.empty()) return true;
    if (int(weights.size()) != T) return false;
    for (double w : weights)
        if (!(std::isfinite(w) && w > 0)) return false;
    return true;
}

// Eigendecomposition of (W) G (W), or of the centred Gram, descending.
TemporalSpectrum solve(MatrixD G, std::size_t rows, bool centre,
                       const std::vector<double>& weights) {
    const int T = int(G.rows());
    assert(valid_weights(weights, T) && "temporal_spectrum: weights are T finite values > 0");
    assert(!(centre && !weights.empty()) && "temporal_spectrum: weights need an uncentred PCA");
    TemporalSpectrum spectrum;
    spectrum.rows = rows;
    spectrum.frames = T;
    spectrum.centred = centre;
    spectrum.weights = weights;
    spectrum.gram.resize(std::size_t(T) * T);
    Eigen::Map<MatrixD>(spectrum.gram.data(), T, T) = G;
    if (centre) {
        const MatrixD P = MatrixD::Identity(T, T) - MatrixD::Constant(T, T, 1.0 / T);
        G = P * G * P;
    } else if (!weights.empty()) {
        const Eigen::Map<const Eigen::VectorXd> w(weights.data(), T);
        G = w.asDiagonal() * G * w.asDiagonal();
    }
    Eigen::SelfAdjointEigenSolver<MatrixD> solver(G);
    spectrum.eigenvalues.resize(std::size_t(T));
    spectrum.eigenvectors.resize(std::size_t(T) * T);
    // Eigen sorts ascending; we want descending.
    for (int k = 0; k < T; ++k) {
        const int from = T - 1 - k;
        spectrum.eigenvalues[k] = std::max(0.0, solver.eigenvalues()(from));
        Eigen::VectorXd v = solver.eigenvectors().col(from);
        // Fix the sign so the coefficients' sum over time is positive: a
        // deterministic basis, and component 0 of a non-negative day is non-negative.
        if (v.sum() < 0) v = -v;
        for (int t = 0; t < T; ++t) spectrum.eigenvectors[std::size_t(k) * T + t] = v(t);
    }
    return spectrum;
}

// A weighted component this far below the first holds nothing a half-float
// pack can keep (half has 11 bits), while 1 / lambda would amplify the float
// roundoff of its basis image (B = X W v, |B| = sqrt(lambda)): its
// coefficients are set to 0 instead.
constexpr double kNegligibleEigenvalue = 1e-12;

// diag(lambda)^-1 V_K^T W G (K x T): the projections U_K^T x_t, scaled so that
// X ~= (X W V_K) * this.
MatrixD weighted_coefficients(const TemporalSpectrum& s, int K) {
    const int T = s.frames;
    const Eigen::Map<const MatrixD> V(s.eigenvectors.data(), T, T);
    const Eigen::Map<const MatrixD> G(s.gram.data(), T, T);
    const Eigen::Map<const Eigen::VectorXd> w(s.weights.data(), T);
    MatrixD C = V.leftCols(K).transpose() * w.asDiagonal() * G;
    const double top = s.eigenvalues.empty() ? 0.0 : s.eigenvalues[0];
    for (int k = 0; k < K; ++k) {
        const double l = s.eigenvalues[std::size_t(k)];
        if (l > kNegligibleEigenvalue * top)
            C.row(k) /= l;
        else
            C.row(k).setZero();
    }
    return C;
}

}  // namespace

double TemporalSpectrum::energy_captured(int components) const {
    if (weights.empty() || centred) return captured(components);
    const int T = frames;
    const Eigen::Map<const MatrixD> G(gram.data(), T, T);
    const double all = G.trace();
    if (all <= 0) return 1.0;
    const int K = std::clamp(components, 0, T);
    // ||U_K^T X||^2 = sum_k (v_k^T W G G W v_k) / lambda_k = sum_k lambda_k |C_k|^2.
    const MatrixD C = weighted_coefficients(*this, K);
    double held = 0;
    for (int k = 0; k < K; ++k) held += eigenvalues[std::size_t(k)] * C.row(k).squaredNorm();
    return std::min(1.0, held / all);
}

TemporalSpectrum temporal_spectrum(std::size_t rows, int frames, const TileSource& source,
                                   bool centre, const StreamingOptions& options,
                                   const std::vector<double>& column_weights) {
    assert(rows > 0 && frames > 0 && "temporal_spectrum: needs rows and frames");
    return solve(gram(rows, frames, source, options), rows, centre, column_weights);
}

TemporalSpectrum reweighted(const TemporalSpectrum& spectrum,
                            const std::vector<double>& column_weights) {
    assert(!spectrum.centred && "reweighted: needs an uncentred spectrum");
    const int T = spectrum.frames;
    assert(spectrum.gram.size() == std::size_t(T) * T && "reweighted: spectrum without its Gram");
    return solve(Eigen::Map<const MatrixD>(spectrum.gram.data(), T, T), spectrum.rows, false,
                 column_weights);
}

std::vector<double> inverse_norm_weights(const TemporalSpectrum& spectrum) {
    const int T = spectrum.frames;
    std::vector<double> w(std::size_t(T), 1.0);
    for (int t = 0; t < T; ++t) {
        const double norm2 = spectrum.gram[std::size_t(t) * T + t];
        if (norm2 > 0) w[t] = 1.0 / std::sqrt(norm2);
    }
    return w;
}

TemporalBasis temporal_basis(const TemporalSpectrum& spectrum, int components,
                             const TileSource& source, const StreamingOptions& options) {
    const int T = spectrum.frames;
    const std::size_t N = spectrum.rows;
    assert(components >= 0 && components <= T && "temporal_basis: 0 <= K <= T");
    const int K = components;
    TemporalBasis out;
    out.components = K;
    out.frames = T;
    out.basis.assign(std::size_t(K), std::vector<float>(N, 0.0f));
    if (spectrum.centred) out.mean.assign(N, 0.0f);
    out.coefficients.resize(std::size_t(K) * T);
    const bool weighted = !spectrum.weights.empty();
    MatrixF V(T, K);  // V_K, or W V_K when weighted
    for (int k = 0; k < K; ++k)
        for (int t = 0; t < T; ++t) {
            const double v = spectrum.eigenvectors[std::size_t(k) * T + t];
            V(t, k) = float(weighted ? spectrum.weights[std::size_t(t)] * v : v);
            out.coefficients[std::size_t(k) * T + t] = float(v);
        }
    if (weighted) {
        const MatrixD C = weighted_coefficients(spectrum, K);
        for (int k = 0; k < K; ++k)
            for (int t = 0; t < T; ++t) out.coefficients[std::size_t(k) * T + t] = float(C(k, t));
    }
    // With centring, X_c V = X V - m (1^T V).
    const Eigen::RowVectorXf column_sums = V.colwise().sum();
    const int threads = thread_count(N, options);
    std::vector<MatrixF> tile_buffer(static_cast<std::size_t>(threads));
    std::vector<MatrixF> product(static_cast<std::size_t>(threads));
    for_each_tile(N, options, [&](int thread, std::size_t begin, std::size_t count) {
        MatrixF& tile = tile_buffer[thread];
        if (tile.rows() != Eigen::Index(count)) tile.resize(Eigen::Index(count), T);
        source(begin, count, tile.data());
        MatrixF& BK = product[thread];
        BK.noalias() = tile * V;
        if (spectrum.centred) {
            const Eigen::VectorXf m = tile.rowwise().mean();
            BK.noalias() -= m * column_sums;
            std::copy(m.data(), m.data() + count, out.mean.begin() + std::ptrdiff_t(begin));
        }
        for (int k = 0; k < K; ++k)
            std::copy(BK.col(k).data(), BK.col(k).data() + count,
                      out.basis[k].begin() + std::ptrdiff_t(begin));
    });
    return out;
}

}  // namespace sunlapse

namespace sunlapse {

TileSource image_columns(std::vector<const Image*> frames) {
    return [frames = std::move(frames)](std::size_t begin, std::size_t count, float* tile) {
        for (std::size_t t = 0; t < frames.size(); ++t) {
            const float* column = frames[t]->pixels.data() + begin;
            std::copy(column, column + count, tile + t * count);
        }
    };
}

UnitPeakBasis unit_peak_basis(const TemporalBasis& basis, int width, int height) {
    const std::size_t T = std::size_t(basis.frames);
    UnitPeakBasis out;
    out.coefficients.resize(std::size_t(basis.components) * T);
    for (int k = 0; k < basis.components; ++k) {
        const std::vector<float>& b = basis.basis[std::size_t(k)];
        float peak = 0;
        for (const float v : b) peak = std::max(peak, std::abs(v));
        const float scale = peak > 0 ? peak : 1.0f;
        Image image(width, height, 3);
        assert(image.pixels.size() == b.size() && "unit_peak_basis: width x height x 3 must be N");
        for (std::size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = b[i] / scale;
        out.images.push_back(std::move(image));
        for (std::size_t t = 0; t < T; ++t)
            out.coefficients[std::size_t(k) * T + t] =
                basis.coefficients[std::size_t(k) * T + t] * scale;
    }
    return out;
}

}  // namespace sunlapse
