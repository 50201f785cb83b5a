// Furnace tests for PCA over time: sequences whose exact rank we know.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sunlapse/temporal_basis.h"
#include "support/temporal_sequence.h"

namespace sunlapse {
namespace {

using test::rank3;
using test::Sequence;

double max_reconstruction_error(const Sequence& s, const TemporalBasis& b) {
    double worst = 0;
    for (int t = 0; t < s.frames; ++t)
        for (std::size_t r = 0; r < s.rows; ++r) {
            double value = b.mean.empty() ? 0.0 : b.mean[r];
            for (int k = 0; k < b.components; ++k)
                value += double(b.coefficients[std::size_t(k) * s.frames + t]) * b.basis[k][r];
            worst = std::max(worst, std::abs(value - s.x[t * s.rows + r]));
        }
    return worst;
}

TEST(Pca, ConstantSequenceIsOneComponentExactly) {
    Sequence s{1000, 24, std::vector<float>(1000 * 24)};
    for (std::size_t r = 0; r < s.rows; ++r)
        for (int t = 0; t < s.frames; ++t) s.x[t * s.rows + r] = 0.25f + 0.001f * float(r % 97);
    const TemporalSpectrum spectrum = temporal_spectrum(s.rows, s.frames, s.source());
    // Everything in one component: the rest is roundoff of the double Gram solve.
    EXPECT_GT(spectrum.captured(1), 1.0 - 1e-12);
    EXPECT_EQ(spectrum.components_for(0.999999), 1);
    const TemporalBasis basis = temporal_basis(spectrum, 1, s.source());
    // "Exactly" for float data: within a few float ulps of the values (~0.35).
    EXPECT_LT(max_reconstruction_error(s, basis), 4 * 0.35 * 1.2e-7);
    // The coefficients are constant over time (1/sqrt(T)), positive by the sign convention.
    for (int t = 0; t < s.frames; ++t)
        EXPECT_NEAR(basis.coefficients[t], 1.0 / std::sqrt(24.0), 1e-6);
}

TEST(Pca, RankThreeSequenceIsThreeComponentsToFloatPrecision) {
    const Sequence s = rank3(3000, 40);
    const TemporalSpectrum spectrum = temporal_spectrum(s.rows, s.frames, s.source());
    EXPECT_GT(spectrum.eigenvalues[2], 1e-3 * spectrum.eigenvalues[0]);
    // The 4th eigenvalue is the float Gram's roundoff: ~float epsilon (1.2e-7)
    // of the total energy; 1e-6 leaves room, and is far below eigenvalue 3.
    EXPECT_LT(spectrum.eigenvalues[3], 1e-6 * spectrum.total());
    const TemporalBasis two = temporal_basis(spectrum, 2, s.source());
    const TemporalBasis three = temporal_basis(spectrum, 3, s.source());
    // Values reach ~3 (ulp 2.4e-7). The float Gram's roundoff (eps * lambda_0)
    // tilts the small eigenvectors by ~eps * lambda_0 / lambda_2, a few tens of
    // ulps here: 1e-5 is float precision for this solve, 2 components miss by 1e3x more.
    EXPECT_LT(max_reconstruction_error(s, three), 1e-5);
    // And two components are clearly not enough (the test can fail).
    EXPECT_GT(max_reconstruction_error(s, two), 1e-2);
}

TEST(Pca, CentredRankThreeNeedsOneComponentFewerPlusTheMean) {
    // rank3's terms have non-zero temporal means; centred, the rank stays 3.
    const Sequence s = rank3(2000, 30);
    const TemporalSpectrum centred = temporal_spectrum(s.rows, s.frames, s.source(), true);
    EXPECT_TRUE(centred.centred);
    const TemporalBasis b = temporal_basis(centred, 3, s.source());
    ASSERT_EQ(b.mean.size(), s.rows);
    // Same float-precision bound as the uncentred case.
    EXPECT_LT(max_reconstruction_error(s, b), 1e-5);
    // The mean image is the per-row average over time.
    double mean0 = 0;
    for (int t = 0; t < s.frames; ++t) mean0 += s.x[t * s.rows];
    EXPECT_NEAR(b.mean[0], mean0 / s.frames, 1e-5);
}

TEST(Pca, TilesAndThreadsDoNotChangeTheResult) {
    const Sequence s = rank3(5000, 16);
    const TemporalSpectrum one = temporal_spectrum(s.rows, s.frames, s.source(), false, {1, 5000});
    const TemporalSpectrum many = temporal_spectrum(s.rows, s.frames, s.source(), false, {2, 333});
    // The Gram matrix summed in another tile order differs by float rounding
    // of its 5000-term sums (~1e-7 x lambda_0 per term, a few 1e-6 in all);
    // 1e-5 x lambda_0 leaves room and is far below the rank-3 spectrum's gaps.
    for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(one.eigenvalues[k], many.eigenvalues[k], 1e-5 * one.eigenvalues[0]);
    const TemporalBasis a = temporal_basis(one, 3, s.source(), {1, 5000});
    const TemporalBasis b = temporal_basis(many, 3, s.source(), {2, 333});
    // Basis values B = X V of this sequence (a few units): 1e-4 is the
    // eigenvalues' 1e-5 through the eigenvectors' conditioning (the
    // spectrum's gaps), for every component (their signs are fixed) and every
    // 97th row (the 333-row tiles' borders are crossed many times).
    for (int k = 0; k < 3; ++k)
        for (std::size_t r = 0; r < s.rows; r += 97)
            EXPECT_NEAR(a.basis[k][r], b.basis[k][r], 1e-4) << "component " << k << ", row " << r;
}

// The stored basis: each image at a peak |value| of 1, its scale in the
// coefficients, so the product, and with it the reconstruction, is unchanged.
TEST(Pca, UnitPeakBasisMovesTheScaleIntoTheCoefficients) {
    TemporalBasis basis;
    basis.components = 2;
    basis.frames = 3;
    basis.basis = {{0.5f, -4.0f, 2.0f, 1.0f, 0.0f, 3.0f},  // peak |-4|
                   std::vector<float>(6, 0.0f)};           // all zero: scale 1
    basis.coefficients = {1.0f, 2.0f, -1.0f, 5.0f, 6.0f, 7.0f};
    const UnitPeakBasis stored = unit_peak_basis(basis, 2, 1);
    ASSERT_EQ(stored.images.size(), 2u);
    EXPECT_EQ(stored.images[0].width, 2);
    EXPECT_EQ(stored.images[0].height, 1);
    EXPECT_EQ(stored.images[0].pixels,
              (std::vector<float>{0.125f, -1.0f, 0.5f, 0.25f, 0.0f, 0.75f}));
    EXPECT_EQ(stored.coefficients, (std::vector<float>{4.0f, 8.0f, -4.0f, 5.0f, 6.0f, 7.0f}));
    EXPECT_EQ(stored.images[1].pixels, std::vector<float>(6, 0.0f));
}

TEST(Pca, ComponentsForVarianceFraction) {
    TemporalSpectrum s;
    s.frames = 4;
    s.eigenvalues = {90, 9, 0.9, 0.1};
    EXPECT_EQ(s.components_for(0.9), 1);
    EXPECT_EQ(s.components_for(0.95), 2);
    EXPECT_EQ(s.components_for(0.999), 3);
    EXPECT_EQ(s.components_for(1.0), 4);
    EXPECT_DOUBLE_EQ(s.captured(2), 0.99);
}

}  // namespace
}  // namespace sunlapse
