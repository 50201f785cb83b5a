// The tile-sparse basis (basis_sparsity.h): the tile energies and the
// zeroing as pure functions, and the importer's "sparsify" stage on a day
// whose change is confined to one corner.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "loop_judge.h"
#include "sunlapse/bake_reader.h"
#include "sunlapse/basis_sparsity.h"
#include "sunlapse/composite_judge.h"
#include "sunlapse/import.h"
#include "sunlapse/pack_writer.h"
#include "sunlapse/reconstruct.h"
#include "synthetic_bake.h"
#include "test_support.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;

// 32 x 32 (four 16 x 16 tiles), K 3, T 2; component k has the value
// values[k][j] throughout tile j and coefficients coefficients[k].
Pack tile_pack(const float values[3][4], const float coefficients[3][2]) {
    Pack pack;
    pack.width = 32;
    pack.height = 32;
    pack.keyframe_minutes = {600, 660};
    for (int k = 0; k < 3; ++k) {
        Image b(32, 32, 3, 0.0f);
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x)
                for (int c = 0; c < 3; ++c) b.at(x, y, c) = values[k][(y / 16) * 2 + x / 16];
        pack.basis.push_back(b);
        for (int t = 0; t < 2; ++t) pack.coefficients.push_back(coefficients[k][t]);
    }
    return pack;
}

TEST(BasisSparsity, TileEnergyIsCoefficientEnergyTimesTileEnergy) {
    const float values[3][4] = {{1, 1, 1, 1}, {0.5f, 0, 0.1f, 0}, {0.1f, 0.9f, 0, 0}};
    const float coefficients[3][2] = {{1, 1}, {2, -2}, {1, 0}};
    const Pack pack = tile_pack(values, coefficients);
    const BasisTiles tiles(32, 32, 16);
    ASSERT_EQ(tiles.count(), 4);
    const std::vector<double> e = tile_energies(pack, tiles);
    ASSERT_EQ(e.size(), 12u);
    // E_jk = (sum_t c_k(t)^2) x (256 pixels x 3 channels x value^2).
    for (int j = 0; j < 4; ++j)
        for (int k = 0; k < 3; ++k) {
            const double c2 = double(coefficients[k][0]) * coefficients[k][0] +
                              double(coefficients[k][1]) * coefficients[k][1];
            const double v = values[k][j];
            EXPECT_NEAR(e[std::size_t(j) * 3 + k], c2 * 256 * 3 * v * v, 1e-9 * c2 * 768)
                << "tile " << j << " component " << k;
        }
    const std::vector<int> order = components_by_energy(e, 3);
    // Tile 0: k0 (2 x 1) and k1 (8 x 0.25) tie, so the lower k first; then k2 (0.01).
    EXPECT_EQ((std::vector<int>(order.begin(), order.begin() + 3)), (std::vector<int>{0, 1, 2}));
    // Tile 1: k0 (2) > k2 (0.81) > k1 (0).
    EXPECT_EQ((std::vector<int>(order.begin() + 3, order.begin() + 6)),
              (std::vector<int>{0, 2, 1}));
    // Tile 2: k0 (2) > k1 (0.08) > k2 (0).
    EXPECT_EQ((std::vector<int>(order.begin() + 6, order.begin() + 9)),
              (std::vector<int>{0, 1, 2}));
    // Energy fractions: tile 1 holds 2 / 2.81 = 71 % in k0, all of it with k2.
    const std::vector<int> for_70 = components_for_energy(e, order, 3, 0.70);
    const std::vector<int> for_80 = components_for_energy(e, order, 3, 0.80);
    EXPECT_EQ(for_70[1], 1);
    EXPECT_EQ(for_80[1], 2);
    EXPECT_EQ(for_80[3], 1);  // tile 3 is component 0 alone
    EXPECT_EQ(components_for_energy(e, order, 3, 0.0), (std::vector<int>{1, 1, 1, 1}));
}

TEST(BasisSparsity, AZeroedComponentIsExactlyZeroInItsTileAndUntouchedElsewhere) {
    const float values[3][4] = {{1, 1, 1, 1}, {0.5f, 0.3f, 0.1f, 0.2f}, {0.1f, 0.9f, 0.4f, 0.7f}};
    const float coefficients[3][2] = {{1, 1}, {2, -2}, {1, 0.5f}};
    const Pack pack = tile_pack(values, coefficients);
    const BasisTiles tiles(32, 32, 16);
    const std::vector<int> order = components_by_energy(tile_energies(pack, tiles), 3);
    const std::vector<int> kept{3, 1, 2, 3};  // tile 1 keeps one, tile 2 two
    const Pack sparse = sparse_basis(pack, tiles, order, kept);
    ASSERT_EQ(sparse.components(), 3);
    EXPECT_EQ(sparse.coefficients, pack.coefficients);
    for (int k = 0; k < 3; ++k)
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x) {
                const int j = tiles.tile_of(x, y);
                const auto first = order.begin() + j * 3;
                const bool kept_here =
                    std::find(first, first + kept[std::size_t(j)], k) != first + kept[j];
                for (int c = 0; c < 3; ++c) {
                    if (kept_here)
                        EXPECT_EQ(sparse.basis[k].at(x, y, c), pack.basis[k].at(x, y, c));
                    else
                        EXPECT_EQ(sparse.basis[k].at(x, y, c), 0.0f);
                }
            }
    // Tile 1 keeps its strongest (k 0: 2 x 1 against k 2's 1.25 x 0.81); tile 2
    // loses its weakest, k 1 (8 x 0.01 against k 2's 1.25 x 0.16).
    EXPECT_EQ(sparse.basis[0].at(20, 4, 0), 1.0f);
    EXPECT_EQ(sparse.basis[2].at(20, 4, 0), 0.0f);
    EXPECT_EQ(sparse.basis[1].at(4, 20, 0), 0.0f);
    EXPECT_EQ(sparse.basis[2].at(4, 20, 0), pack.basis[2].at(4, 20, 0));
}

TEST(BasisSparsity, GrowthIsGeometricAndCappedAtK) {
    EXPECT_EQ(grown_components(1, 73), 2);
    EXPECT_EQ(grown_components(2, 73), 3);
    EXPECT_EQ(grown_components(3, 73), 5);
    EXPECT_EQ(grown_components(12, 73), 18);
    EXPECT_EQ(grown_components(62, 73), 73);
    EXPECT_EQ(grown_components(73, 73), 73);
}

TEST(BasisSparsity, FailingPixelsMarkTheirTilesAndThoseWithinReach) {
    const BasisTiles tiles(40, 20, 16);  // 3 x 2 tiles, the last column and row partial
    EXPECT_EQ(tiles.columns, 3);
    EXPECT_EQ(tiles.rows, 2);
    EXPECT_EQ(tiles.pixels_in(0), 256);
    EXPECT_EQ(tiles.pixels_in(5), 8 * 4);
    std::vector<std::uint8_t> map(40 * 20, 0);
    map[std::size_t(5) * 40 + 17] = 1;  // tile 1, 1 pixel from tile 0's edge
    std::vector<std::uint8_t> marked;
    mark_failing_tiles(tiles, map, 0, marked);
    EXPECT_EQ(marked, (std::vector<std::uint8_t>{0, 1, 0, 0, 0, 0}));
    marked.clear();
    mark_failing_tiles(tiles, map, 2, marked);
    EXPECT_EQ(marked, (std::vector<std::uint8_t>{1, 1, 0, 0, 0, 0}));
    EXPECT_DOUBLE_EQ(mean_kept(tiles, {2, 2, 2, 2, 2, 2}), 2.0);
    EXPECT_DOUBLE_EQ(nonzero_fraction(tiles, {4, 4, 4, 4, 4, 4}, 8), 0.5);
}

// A lit room of rank 2 (a slow rise and a swing) over the whole 64 x 48
// image, and a bright blob moving along the top-left corner: only the tiles
// the blob crosses (x < 36, y < 16: the top row's first three 16-pixel
// tiles) need the components that follow it.
constexpr int kBlobRegionX = 36, kBlobRegionY = 16;

test::SyntheticDay corner_blob_day() {
    test::SyntheticDay day;
    day.width = 64;
    day.height = 48;
    day.minutes = test::minutes_from(540, 15, 11);
    const auto room = test::low_rank_indirect(
        day.width, day.height,
        {[](int f) { return 0.25f + 0.01f * f; }, [](int f) { return 0.1f * std::sin(0.5f * f); }});
    day.indirect = [room](int f) {
        Image image = room(f);
        const float cx = 6.0f + 2.0f * float(f), cy = 6.0f, radius = 6.0f;
        for (int y = 0; y < image.height; ++y)
            for (int x = 0; x < image.width; ++x) {
                const float d2 =
                    (x + 0.5f - cx) * (x + 0.5f - cx) + (y + 0.5f - cy) * (y + 0.5f - cy);
                // Cut off at the radius, so the blob's tiles are exactly known.
                if (d2 >= radius * radius) continue;
                const float value = 1.5f * std::exp(-d2 / 8.0f);
                for (int c = 0; c < 3; ++c) image.at(x, y, c) += value;
            }
        return image;
    };
    return day;
}

struct CornerImports {
    ImportResult sparse, dense;
    std::uintmax_t sparse_bytes = 0, dense_bytes = 0;
};

// Every frame a keyframe (the tile-sparse stage is what these tests look
// at, not the bisection), with the tile-sparse basis on.
ImportOptions sparse_import_options() {
    ImportOptions options;
    options.keyframes = KeyframeMode::All;
    options.basis_sparsity = BasisSparsity::Tiles;
    // The corner day's blob region and the assertions on it are laid out
    // in 16-pixel tiles (the default is 8).
    options.basis_tile_px = 16;
    return options;
}

const CornerImports& corner_imports() {
    static const CornerImports imports = [] {
        CornerImports out;
        const fs::path dir = test::scratch_dir() / "corner_blob";
        test::write_synthetic_bake(dir / "bake", corner_blob_day());
        ImportOptions options = sparse_import_options();
        // From one component per tile, so that the growth has rounds to show
        // (the default start: TheDefaultStartBeginsAtEachTilesEnergyShare).
        options.sparsity_start_energy = 0;
        out.sparse = import_bake(dir / "bake", options);
        options.basis_sparsity = BasisSparsity::None;
        out.dense = import_bake(dir / "bake", options);
        write_pack(dir / "sparse.pack.exr", out.sparse.pack);
        write_pack(dir / "dense.pack.exr", out.dense.pack);
        out.sparse_bytes = fs::file_size(dir / "sparse.pack.exr");
        out.dense_bytes = fs::file_size(dir / "dense.pack.exr");
        return out;
    }();
    return imports;
}

std::vector<int> kept_per_tile(const ImportReport& report, const BasisTiles& tiles) {
    std::vector<int> kept;
    for (int j = 0; j < tiles.count(); ++j) {
        const int x = (j % tiles.columns) * tiles.tile_px, y = (j / tiles.columns) * tiles.tile_px;
        kept.push_back(int(std::lround(report.sparsity_kept.at(x, y, 0) * report.components)));
    }
    return kept;
}

TEST(BasisSparsity, AChangeInOneCornerKeepsEveryComponentOnlyThere) {
    const CornerImports& imports = corner_imports();
    const ImportReport& r = imports.sparse.report;
    ASSERT_TRUE(r.all_pass);
    ASSERT_EQ(r.basis_tile_px, 16);
    const int K = r.components;
    ASSERT_GE(K, 4) << "the blob should need many components";
    EXPECT_EQ(K, imports.dense.report.components);
    const BasisTiles tiles(64, 48, 16);
    const std::vector<int> kept = kept_per_tile(r, tiles);
    int whole = 0;
    for (int j = 0; j < tiles.count(); ++j) {
        const int x = (j % tiles.columns) * 16, y = (j / tiles.columns) * 16;
        const bool blob_tile = x < kBlobRegionX && y < kBlobRegionY;
        if (kept[j] == K) ++whole;
        if (!blob_tile) {
            // The room is of rank 2, but the global components mix its two
            // time curves with the blob's, so a blob-free tile may need a
            // few more than 2 of them; never as many as the blob's tiles.
            EXPECT_LE(2 * kept[j], K) << "tile " << j;
        }
    }
    EXPECT_GE(whole, 1) << "the blob's tiles keep every component";
    EXPECT_LT(r.sparsity_nonzero_fraction, 0.5);
    // Every frame passes from the sparse pack, and it is smaller on disk.
    ASSERT_EQ(r.frames.size(), 11u);  // corner_blob_day's, each judged below
    for (const FrameReport& f : r.frames) {
        EXPECT_TRUE(f.usable) << "frame " << f.index;
        EXPECT_LE(f.failing_pixels, r.max_failing_pixels) << "frame " << f.index;
    }
    EXPECT_LT(imports.sparse_bytes, imports.dense_bytes);
    std::printf("corner day: K %d, mean K_j %.2f, %ju bytes sparse against %ju\n", K,
                r.sparsity_mean_kept, imports.sparse_bytes, imports.dense_bytes);
}

TEST(BasisSparsity, WholeTilesReconstructExactlyAsTheFloatPackAcrossTileBorders) {
    const CornerImports& imports = corner_imports();
    const Pack sparse = as_stored(imports.sparse.pack);
    const Pack dense = as_stored(imports.dense.pack);
    ASSERT_EQ(sparse.coefficients, dense.coefficients);
    const BasisTiles tiles(64, 48, 16);
    const std::vector<int> kept = kept_per_tile(imports.sparse.report, tiles);
    const int K = imports.sparse.report.components;
    int whole_pixels = 0, differing_elsewhere = 0;
    for (const FrameReport& f : imports.sparse.report.frames) {
        const Image a = indirect_at(sparse, f.minute), b = indirect_at(dense, f.minute);
        for (int y = 0; y < 48; ++y)
            for (int x = 0; x < 64; ++x)
                for (int c = 0; c < 3; ++c) {
                    if (kept[tiles.tile_of(x, y)] == K) {
                        // Bit for bit, up to the tile's border pixels: a tile's
                        // values depend on that tile's basis values alone.
                        ASSERT_EQ(a.at(x, y, c), b.at(x, y, c))
                            << "frame " << f.index << " at " << x << ", " << y;
                        ++whole_pixels;
                    } else if (a.at(x, y, c) != b.at(x, y, c)) {
                        ++differing_elsewhere;
                    }
                }
    }
    EXPECT_GT(whole_pixels, 0);
    // Not vacuous: where components were left out the reconstruction differs.
    EXPECT_GT(differing_elsewhere, 0);
}

// The default start (ImportOptions::sparsity_start_energy, 0.99): each tile
// begins with the fewest of its strongest components holding that share of
// its energy, so the first round already keeps more than one where the blob
// passes, fewer rounds follow than from one component, and every frame passes.
TEST(BasisSparsity, TheDefaultStartBeginsAtEachTilesEnergyShare) {
    const fs::path dir = test::scratch_dir();
    test::write_synthetic_bake(dir / "bake", corner_blob_day());
    ImportOptions options = sparse_import_options();
    ASSERT_DOUBLE_EQ(options.sparsity_start_energy, 0.99);
    const ImportResult result = import_bake(dir / "bake", options);
    const ImportReport& r = result.report;
    ASSERT_TRUE(r.all_pass);
    ASSERT_FALSE(r.sparsity_iterations.empty());
    // The start is taken from the loop's float pack, before any zeros.
    options.basis_sparsity = BasisSparsity::None;
    const Pack float_pack = import_bake(dir / "bake", options).pack;
    ASSERT_EQ(float_pack.coefficients, result.pack.coefficients);
    const BasisTiles tiles(float_pack.width, float_pack.height, options.basis_tile_px);
    const std::vector<double> energies = tile_energies(float_pack, tiles);
    const int K = float_pack.components();
    const std::vector<int> start =
        components_for_energy(energies, components_by_energy(energies, K), K, 0.99);
    EXPECT_DOUBLE_EQ(r.sparsity_iterations.front().mean_kept, mean_kept(tiles, start));
    EXPECT_GT(r.sparsity_iterations.front().mean_kept, 1.0);
    EXPECT_LE(r.sparsity_iterations.size(),
              corner_imports().sparse.report.sparsity_iterations.size());
}

TEST(BasisSparsity, TilesThatFailWhenSparsifiedTooFarGrow) {
    const ImportReport& r = corner_imports().sparse.report;
    ASSERT_GE(r.sparsity_iterations.size(), 2u);
    // One component per tile (the start) fails the blob's frames...
    const SparsityIteration& first = r.sparsity_iterations.front();
    EXPECT_DOUBLE_EQ(first.mean_kept, 1.0);
    EXPECT_GT(first.frames_failing, 0);
    EXPECT_GT(first.tiles_grown, 0);
    // ...the tiles grow round by round until none fails...
    std::size_t first_pass = 0;
    while (first_pass < r.sparsity_iterations.size() &&
           r.sparsity_iterations[first_pass].frames_failing > 0) {
        EXPECT_FALSE(r.sparsity_iterations[first_pass].trim);
        if (first_pass > 0) {
            EXPECT_GT(r.sparsity_iterations[first_pass].mean_kept,
                      r.sparsity_iterations[first_pass - 1].mean_kept);
        }
        ++first_pass;
    }
    ASSERT_LT(first_pass, r.sparsity_iterations.size()) << "no round passed";
    // ...the trim rounds only lower K_j, the last round judges the final K_j
    // together and passes, and so does the final pack (verify(), every frame
    // judged again).
    EXPECT_LE(r.sparsity_mean_kept, r.sparsity_iterations[first_pass].mean_kept);
    auto last_judged = r.sparsity_iterations.rbegin();
    while (last_judged->trim) ++last_judged;
    EXPECT_EQ(last_judged->frames_failing, 0);
    EXPECT_DOUBLE_EQ(last_judged->mean_kept, r.sparsity_mean_kept);
    EXPECT_TRUE(r.all_pass);
    EXPECT_GT(r.sparsity_mean_kept, 1.0);
}

// The corner day with render noise and its noise images (the loop's judge
// forgives what lies within each frame's noise band), written to `dir`.
void write_noisy_corner_bake(const fs::path& dir) {
    test::SyntheticDay day = corner_blob_day();
    day.noise_sigma = 0.02f;
    day.write_noise = true;
    test::write_synthetic_bake(dir, day);
}

TEST(BasisSparsity, TrimRoundsOnlyLowerComponentsAndTheTrimmedPackStillPasses) {
    const fs::path dir = test::scratch_dir() / "bake";
    write_noisy_corner_bake(dir);
    ImportOptions options = sparse_import_options();
    options.sparsity_judge = SparsityJudge::Frames;
    options.basis_tile_px = 4;
    const ImportResult plain = import_bake(dir, options);
    options.sparsity_trim_rounds = 3;
    const ImportResult trimmed = import_bake(dir, options);
    ASSERT_TRUE(trimmed.report.all_pass);
    int trims = 0;
    for (const SparsityIteration& i : trimmed.report.sparsity_iterations) trims += i.trim;
    EXPECT_GE(trims, 1);
    EXPECT_LT(trimmed.report.sparsity_mean_kept, plain.report.sparsity_mean_kept)
        << "the 1.5x growth overshoots somewhere on this day";
    ASSERT_EQ(trimmed.report.frames.size(), 11u);  // corner_blob_day's, each judged below
    for (const FrameReport& f : trimmed.report.frames) {
        EXPECT_TRUE(f.usable) << "frame " << f.index;
        EXPECT_LE(f.failing_pixels, trimmed.report.max_failing_pixels) << "frame " << f.index;
    }
}

TEST(BasisSparsity, TheQuantisedBasisComposesWithTheSparseOneAndKeepsItsZeros) {
    const fs::path dir = test::scratch_dir() / "bake";
    write_noisy_corner_bake(dir);
    ImportOptions options = sparse_import_options();
    options.sparsity_judge = SparsityJudge::Frames;
    const ImportResult sparse = import_bake(dir, options);
    options.basis_storage = BasisStorage::Quantized;
    const ImportResult both = import_bake(dir, options);
    ASSERT_TRUE(both.report.all_pass);
    ASSERT_GT(both.report.basis_tile_px, 0);
    ASSERT_GT(both.report.quantized_components, 0) << "no quantisation step passed";
    ASSERT_EQ(both.pack.components(), sparse.pack.components());
    long zeros = 0;
    for (int k = 0; k < sparse.pack.components(); ++k)
        for (std::size_t i = 0; i < sparse.pack.basis[k].pixels.size(); ++i)
            if (sparse.pack.basis[k].pixels[i] == 0.0f) {
                ++zeros;
                ASSERT_EQ(both.pack.basis[k].pixels[i], 0.0f) << "component " << k;
            }
    EXPECT_GT(zeros, 0);
}

TEST(BasisSparsity, OffItIsTheLoopsPackAndTheReportSaysWhy) {
    const ImportResult& dense = corner_imports().dense;
    EXPECT_EQ(dense.report.basis_tile_px, 0);
    EXPECT_EQ(dense.report.sparsity_reason, "--basis-sparsity none");
    EXPECT_TRUE(dense.report.sparsity_iterations.empty());
}

TEST(BasisSparsity, JudgedAlsoAgainstTheFloatPackNoFrameDiffersFromIt) {
    const fs::path dir = test::scratch_dir() / "noisy_corner";
    write_noisy_corner_bake(dir);
    ImportOptions options;
    options.keyframes = KeyframeMode::All;
    options.denoise = DenoiseMode::Off;  // so the judge below reads the frames as baked
    options.basis_sparsity = BasisSparsity::None;
    const ImportResult dense = import_bake(dir, options);
    options.basis_sparsity = BasisSparsity::Tiles;
    options.sparsity_judge = SparsityJudge::Frames;
    const ImportResult banded = import_bake(dir, options);
    options.sparsity_judge = SparsityJudge::FramesAndFloatPack;
    const ImportResult strict = import_bake(dir, options);
    ASSERT_TRUE(dense.report.noise_band);
    ASSERT_TRUE(strict.report.all_pass);
    ASSERT_GT(strict.report.basis_tile_px, 0);
    ASSERT_EQ(strict.pack.coefficients, dense.pack.coefficients);

    // The loop's judge, rebuilt as import.cpp builds it.
    const test::LoopJudge loop(dir, strict.report.max_failing_pixels);
    const Bake& bake = loop.bake;
    const std::vector<bool>& usable = loop.usable;
    const CompositeJudge& judge = loop.judge;
    ASSERT_EQ(judge.exposure(), strict.report.exposure);
    const Pack float_pack = as_stored(dense.pack);
    auto worst_against_float_pack = [&](const Pack& pack) {
        const Pack stored = as_stored(pack);
        long worst = 0;
        for (int t = 0; t < int(usable.size()); ++t) {
            if (!usable[t]) continue;
            const double minute = bake.manifest.frames[t].minute;
            worst = std::max(
                worst,
                judge.judge_against(t, indirect_at(float_pack, minute), indirect_at(stored, minute))
                    .pixels_failed);
        }
        return worst;
    };
    const long strict_worst = worst_against_float_pack(strict.pack);
    const long banded_worst = worst_against_float_pack(banded.pack);
    EXPECT_LE(strict_worst, strict.report.max_failing_pixels);
    // Not vacuous: within the frames' bands alone, leaving components out
    // shows against the float pack (on top of the float pack's own error, that
    // is what failed against clean Cycles, docs/import.md "Tile-sparse basis").
    EXPECT_GT(banded_worst, strict.report.max_failing_pixels);
    // The strict rule keeps at least what the band alone needs...
    EXPECT_GE(strict.report.sparsity_mean_kept, banded.report.sparsity_mean_kept);
    // ...and with a margin (the change judged at 3x its size) more still.
    options.sparsity_margin = 3;
    const ImportResult margin = import_bake(dir, options);
    ASSERT_TRUE(margin.report.all_pass);
    EXPECT_GT(margin.report.sparsity_mean_kept, strict.report.sparsity_mean_kept);
    std::printf(
        "noisy corner day: mean K_j %.2f (band) / %.2f (and the float pack) of %d; "
        "worst frame against the float pack %ld / %ld pixels (%ld allowed)\n",
        banded.report.sparsity_mean_kept, strict.report.sparsity_mean_kept,
        strict.report.components, banded_worst, strict_worst, strict.report.max_failing_pixels);
}

// The noisy corner day as `bake --adaptive` leaves a day: the odd frames
// (1, 3, ..., 9) not rendered, each between two that are.
fs::path write_noisy_corner_bake_with_skipped_frames(const fs::path& dir) {
    write_noisy_corner_bake(dir);
    Manifest m = read_manifest(dir / "manifest.json");
    for (std::size_t t = 1; t < m.frames.size(); t += 2)
        m.frames[t].direct = m.frames[t].gi = m.frames[t].noise = "";
    write_manifest(dir / "manifest.json", m);
    return dir;
}

// The worst skipped frame of `pack` against `reference` (both as stored), as
// the tile-sparse stage judges it (ImportOptions::judge_skipped_frames): no
// band, lit by its neighbours' interpolated direct light.
long worst_skipped_against(const test::LoopJudge& loop, const Pack& reference, const Pack& pack) {
    const Pack stored = as_stored(pack), unthinned = as_stored(reference);
    long worst = 0;
    for (int t = 1; t + 1 < int(loop.usable.size()); t += 2) {
        const Image direct =
            interpolated_indirect(loop.bake.direct[t - 1], loop.bake.direct[t + 1], 0.5);
        const double minute = loop.minute(t);
        worst = std::max(worst, loop.judge
                                    .judge_unrendered(
                                        direct, loop.bake.manifest.frames[t].sky_scale,
                                        indirect_at(unthinned, minute), indirect_at(stored, minute))
                                    .pixels_failed);
    }
    return worst;
}

TEST(BasisSparsity, SkippedFramesAreNotChangedVisiblyFromTheUnthinnedPack) {
    const fs::path dir =
        write_noisy_corner_bake_with_skipped_frames(test::scratch_dir() / "skipped");
    ImportOptions options = sparse_import_options();
    options.denoise = DenoiseMode::Off;  // so the judge below reads the frames as baked
    options.basis_sparsity = BasisSparsity::None;
    const ImportResult dense = import_bake(dir, options);
    options.basis_sparsity = BasisSparsity::Tiles;
    const ImportResult judged = import_bake(dir, options);
    options.judge_skipped_frames = false;
    const ImportResult unjudged = import_bake(dir, options);
    ASSERT_TRUE(judged.report.all_pass);
    ASSERT_GT(judged.report.basis_tile_px, 0);
    ASSERT_EQ(judged.pack.coefficients, dense.pack.coefficients);
    EXPECT_EQ(judged.report.skipped_frames_judged, 5);
    EXPECT_EQ(unjudged.report.skipped_frames_judged, 0);
    int skipped_failing = 0;
    for (const SparsityIteration& i : judged.report.sparsity_iterations)
        skipped_failing += i.skipped_failing;
    EXPECT_GT(skipped_failing, 0) << "no round found a skipped frame failing";

    const test::LoopJudge loop(dir, judged.report.max_failing_pixels);
    ASSERT_EQ(loop.judge.exposure(), judged.report.exposure);
    const long judged_worst = worst_skipped_against(loop, dense.pack, judged.pack);
    const long unjudged_worst = worst_skipped_against(loop, dense.pack, unjudged.pack);
    // The import's own allowance (0.02 %: no pixel at 64 x 48), the one the
    // stage judges with.
    EXPECT_LE(judged_worst, judged.report.max_failing_pixels);
    // Not vacuous: judged at the rendered frames alone (within their noise
    // bands), the thinning shows at the frames between them.
    EXPECT_GT(unjudged_worst, judged.report.max_failing_pixels);
    EXPECT_GT(judged.report.sparsity_mean_kept, unjudged.report.sparsity_mean_kept);
    std::printf(
        "noisy corner day, odd frames skipped: mean K_j %.2f (judged) / %.2f (not) of %d; "
        "worst skipped frame against the unthinned pack %ld / %ld pixels (%ld allowed)\n",
        judged.report.sparsity_mean_kept, unjudged.report.sparsity_mean_kept,
        judged.report.components, judged_worst, unjudged_worst, judged.report.max_failing_pixels);
}

}  // namespace
}  // namespace sunlapse
