// `sunlapse import`: a bake folder in, one verified pack out (paper §3.2,
// §4.2-4.3, and the closed loop beyond it). Stages, in order:
//   read        read_bake(): check every file, indirect = GI - direct
//   denoise     with noise images (DenoiseMode): denoise_frame() on every usable
//               frame, whose indirect light and noise image every later stage uses
//   reference   with noise images: each frame's noise band (composite_judge.h);
//               without: denoise_to_reference(), the noise-free frames every
//               judgement uses
//   keyframes   KeyframeSelector over the usable frames (adaptive) or all of them
//   pca         TemporalBasis of the keyframes' reference frames
//   closed loop reconstruct EVERY usable frame from the pack as stored (half
//               basis, interpolated coefficients), judge it; grow K, then
//               keyframes, until all pass; then the smallest K that passes
//   sparsify    tile-sparse basis (basis_sparsity.h): per tile, only the
//               components the frames need there keep their values, grown
//               until every frame passes as stored (screen and cubemap packs)
//   quantize    with --basis-storage quantized|diffused: the coarsest step
//               invisible against the (sparse) float pack
//   verify      per-frame failing pixels and PSNR for the report
// docs/import.md describes each stage and its measured choices.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sunlapse/composite_judge.h"
#include "sunlapse/denoise.h"
#include "sunlapse/noise_floor.h"
#include "sunlapse/pack.h"

namespace sunlapse {

// `--max-failing`: a pixel count ("100") or a fraction of the image ("0.02%").
// Degrees across `width` pixels at the reference density (see ImportOptions).
double default_fov_degrees(int width);

struct MaxFailing {
    bool is_fraction = true;
    double value = 0.0002;  // default 0.02 %: 96 pixels at 800x600, near Yee's 100
    long pixels_for(long image_pixels) const;
    // Throws Error naming the option for anything else.
    static MaxFailing parse(const std::string& text);
    std::string text() const;
};

// `--basis-tile`'s largest tile, pixels: beyond it a tile is the whole image.
inline constexpr int kMaxBasisTilePx = 4096;

enum class KeyframeMode { Adaptive, All };
enum class QualityMode { Invisible, None };
enum class ReferenceMode { Denoised, AsBaked };
// `--denoise`: the importer's denoiser (denoise.h, docs/import.md "Denoising")
// on every usable frame right after reading. Auto = on when every usable frame
// has a noise image and the reference is Denoised (an atlas chart by chart).
enum class DenoiseMode { Auto, On, Off };
// "auto", "on" or "off" (import's and bake --adaptive's --denoise); throws
// Error for another word.
DenoiseMode parse_denoise_mode(const std::string& word);
// How much each keyframe counts in the PCA's basis (temporal_basis.h, column
// weights; docs/import.md "Mean-centring and weighting"): None = the plain PCA
// (absolute squared error), InverseNorm = w_t = 1 / ||x_t||, InverseNoise =
// w_t = 1 / the rms of the frame's noise image as the judge's band reads it
// (errors then count in units of what the band forgives; without noise
// images: None). Coefficients are always the projections of the unweighted
// frames, so the pack format is the same.
enum class BasisWeighting { None, InverseNorm, InverseNoise };
enum class BasisStorage { Half, Quantized, Diffused };
// `--basis-sparsity` (basis_sparsity.h, docs/import.md "Tile-sparse basis"):
// Tiles = after the closed loop, in each basis tile only the components the
// frames need there keep their values, the others are stored as exactly 0;
// None = the loop's pack as it is.
enum class BasisSparsity { Tiles, None };
// What the tile-sparse pack must pass, frame by frame from the pack as
// stored: Frames = each frame within its noise band (the loop's own judge);
// FramesAndFloatPack = that and also the float pack's own reconstruction of
// the frame with no band (CompositeJudge::judge_against, as the quantised
// basis is judged).
enum class SparsityJudge { Frames, FramesAndFloatPack };

struct ImportOptions {
    KeyframeMode keyframes = KeyframeMode::Adaptive;
    std::optional<int> components;  // K (the closed loop's start when invisible)
    double variance = 0.99;         // smallest K reaching it, when components is unset
    QualityMode quality = QualityMode::Invisible;
    MaxFailing max_failing;
    ReferenceMode reference = ReferenceMode::Denoised;
    DenoiseMode denoise = DenoiseMode::Auto;
    // The denoiser's parameters (tile_height: set from the bake, cubemap faces).
    // denoise.h's defaults. Measured (docs/import.md "Denoising"): on the demo
    // day search radius 3 is better (no denoised frame differs from the frame as
    // baked beyond its noise band, against 23 of 209 with 7; closer to a
    // 512-sample render; a 13 % smaller pack), but on ClosedLoopTest's
    // synthetic day it ends with a larger pack than no denoising at all.
    DenoiseOptions denoise_options;
    BasisWeighting weighting = BasisWeighting::InverseNoise;
    // Closed loop: a failing frame that is not a keyframe becomes one before K
    // grows (docs/import.md "The demo day"); false: K grows first, keyframes
    // are added only at K = T (the loop before 2026-12-12).
    bool failing_frames_become_keyframes = true;
    // Closed loop: a keyframe that still fails first after K grew by
    // boost_after_components for it weighs twice as much in the PCA (its
    // column weight doubles), up to failing_keyframe_doublings times
    // (`--boost-failing N --boost-after M`, docs/import.md "Boosting failing
    // keyframes"). PCA spends components on variance, so a frame whose light
    // is its own (the sun patch leaving a wall) is bought with many
    // components that the rest of the day shares out. Off by default
    // (0 doublings): where it acts, the pack follows that frame's own
    // residual, and the frames around it follow: the 2-hour packs against
    // clean Cycles at 9:02 fail 1.05-1.12 % of the pixels boosted at once or
    // after 1 component, against 0.92 % (quantised basis); after 3 it does
    // not act there, and the demo day's quantised pack is 1.07 % of raw
    // (1.38 % without, 0.99 % boosted at once).
    int failing_keyframe_doublings = 0;
    int boost_after_components = 3;
    // With a quantised basis, the sky image quantised too (`--sky-storage
    // quantized`, docs/pack.md "Quantised sky"): the coarsest power-of-two
    // step with which every frame, lit with the sky as stored, still passes
    // as the basis's step does. Off by default, as the quantised basis is.
    bool quantized_sky = false;
    // How the basis images are stored (`--basis-storage`, docs/pack.md
    // "Quantised basis"): Half (default) = each value rounded to half only;
    // Quantized = after the closed loop, the coarsest per-component step of
    // basis_quantization.h (a ladder in import.cpp) with which every frame's
    // reconstruction from the pack as stored is invisible against the float
    // pack's own (no noise band) and still passes against its reference,
    // at the loop's K, each value rounded to the nearest step; Diffused = the
    // same with the rounding errors diffused (BasisRounding::Diffused). Half
    // is the default because, invisible from the float pack frame by frame,
    // the rounding still adds to the float pack's own error against Cycles:
    // on the sparse default, 0.92 / 0.77 / 0.99 % failing pixels at 9:02 /
    // 13:02 / 17:02 (Quantized; 1.38 % of raw on the demo day) against 0.77 /
    // 0.71 / 0.86 % (docs/import.md "Tile-sparse basis since the disc PCSS");
    // without sparsity and with the square PCSS, 5.3 / 1.1 / 3.3 % against
    // 0.99 / 0.79 / 0.78 % (docs/pack.md). Half when no step passes or the
    // loop is off (--quality none: nothing to judge by).
    BasisStorage basis_storage = BasisStorage::Half;
    // Tile-sparse basis (BasisSparsity), applied with --quality invisible when
    // every frame passed, to screen and cubemap packs, before the quantised
    // basis (which then judges against the sparse pack).
    BasisSparsity basis_sparsity = BasisSparsity::Tiles;
    int basis_tile_px = 8;  // `--basis-tile`, by measurement (sparsity_judge below)
    // Frames, tile 8, by measurement against clean Cycles since the disc PCSS
    // (docs/import.md "Tile-sparse basis, since the disc PCSS"): 0.77 / 0.71 /
    // 0.86 % failing at 9:02 / 13:02 / 17:02 (the float pack 0.60 / 0.79 /
    // 0.69 %), the demo day 3.53 % of raw against 7.63 % with the float-pack
    // judge at tile 16, which the earlier shadows' 0.99 % at 9:02 needed.
    SparsityJudge sparsity_judge = SparsityJudge::Frames;
    // Each tile starts with the fewest of its strongest components holding
    // this fraction of its energy (basis_sparsity.h); 0: one component. 0.99
    // by measurement on the demo day (docs/import.md "Tile-sparse basis"):
    // 7.63 % of raw in 6 rounds, against 7.98 % in 11 from one component
    // (0.9 / 0.95 / 0.98: 7.73 / 7.69 / 7.79 %; 0.999: 9.58 %, the start
    // itself above what the judge needs); against clean Cycles 0.98 / 0.74 /
    // 0.79 % at 9:02 / 13:02 / 17:02.
    double sparsity_start_energy = 0.99;
    // Rounds bisecting each tile's K_j back below what the 1.5x growth
    // reached (then judged together again); 0: none. 0 by measurement: the
    // trimmed packs sit closer to the judge's threshold, and against clean
    // Cycles the demo hour at 9:02 then fails 1.00 % (tile 16) to 1.25 %
    // (tile 2) of the pixels where the untrimmed tile-16 pack fails 0.96 %.
    int sparsity_trim_rounds = 0;
    // FramesAndFloatPack: the change from the float pack is judged at this
    // many times its size (float frame + m x (sparse frame - float frame));
    // 1: as it is.
    double sparsity_margin = 1.0;
    // A bake's sunlit frames that were not rendered (`bake --adaptive`
    // skipped them; each lies between two rendered frames) judged by the
    // tile-sparse stage too: the thinning may not change them visibly from
    // the loop's pack (as stored; no noise band: they have no frame of their
    // own, and what the thinning removes there is not their noise), lit by
    // their rendered neighbours' interpolated direct light. Judged at the
    // rendered frames alone, within those frames' bands, the thinning moved
    // the frames between them by what the bands forgave, on top of the
    // interpolation's own error (the demo day's adaptive bake: 4 of its 100
    // skipped frames 7-16 pixels over through the pack, none as interpolated
    // from the bake's frames; judged: none, at 6.35 % of raw against 4.18 %).
    // The quantised basis needs no such rule: it is judged against the float
    // pack with no band, and a skipped frame's error is, pixel by pixel, a
    // blend of its two neighbours' (docs/import.md "Skipped frames in the
    // tile-sparse basis"). Off: `--judge-skipped off`.
    bool judge_skipped_frames = true;
    bool fix_nonfinite = false;
    PdiffOptions metric;  // viewing conditions, except the field of view:
    // The viewer's field of view across the image. Unset: 45 degrees x width /
    // 800, i.e. the angular pixel density of Yee's default (45 degrees) at the
    // paper's 800-pixel width, whatever the bake's size. A 64x48 test bake is
    // then judged as the same view would be at 800x600; with a fixed 45 degrees
    // its pixels would span 0.7 degrees each, where the eye's contrast
    // sensitivity is so low that the metric passes almost anything.
    std::optional<double> fov_degrees;
    StreamingOptions streaming;
};

// Progress per stage: begin(stage, items), then advance(n) as items finish.
struct ImportProgress {
    std::function<void(const std::string& stage, int items)> begin;
    std::function<void(int items)> advance;
    std::function<void()> end;
    std::function<void(const std::string& line)> note;
};

struct FrameReport {
    int index = 0;
    int minute = 0;
    bool usable = false;  // rendered and sun up: judged
    bool keyframe = false;
    long failing_pixels = 0;  // against the reference, from the pack as stored
    double psnr_db = 0;       // display composites, reconstruction vs reference (peak 1)
    // rms of bake - reference, linear units (0 when not denoised); with noise
    // images, the rms of the frame's noise image.
    double noise_rms = 0;
    // When denoised: the rms of the denoised frame's noise image (what the
    // judge's noise band then reads); 0 otherwise.
    double noise_rms_denoised = 0;
    // Times the closed loop doubled this keyframe's PCA weight
    // (ImportOptions::failing_keyframe_doublings); 0 for most frames.
    int weight_doublings = 0;
};

struct ClosedLoopStep {
    int components = 0;
    int keyframes = 0;
    bool passed = false;
    int first_failing_frame = -1;  // index of the frame that failed first, or -1
    long failing_pixels = 0;       // of that frame
};

// One step of the quantised basis's search (ImportOptions::basis_storage).
struct QuantizationTrial {
    int components = 0;            // K of the pack quantised
    double change_exposed = 0;     // the largest change per component term, exposed units
    bool passed = false;           // every usable frame passes from the pack as stored,
                                   // against the float pack and against its reference
    int first_failing_frame = -1;  // else the frame that failed first
    long failing_pixels = 0;       // of that frame
    // The frame failed against its own reference within its noise band (the
    // loop's judge); false: against the float pack's reconstruction of it, no
    // band (the storage judge, judged first; docs/pack.md "Quantised basis").
    bool failed_against_frames = false;
};

// One round of the tile-sparse basis's growth (ImportOptions::basis_sparsity).
struct SparsityIteration {
    int frames_failing = 0;       // frames failing from the sparse pack as stored
    int skipped_failing = 0;      // of them, not rendered (judge_skipped_frames)
    long failing_pixels = 0;      // their failing pixels, summed
    double mean_kept = 0;         // mean K_j over the image (pixel-weighted)
    double nonzero_fraction = 0;  // basis values kept, of K x pixels
    int tiles_grown = 0;          // tiles whose K_j grew after this round
    // A trim round: tiles tried with fewer components than passed (between
    // their last failing K_j and it); the frames judged are the trial's.
    bool trim = false;
};

struct StageTiming {
    std::string stage;
    double seconds = 0;
};

struct ImportReport {
    std::string bake_dir;
    int width = 0, height = 0;
    std::vector<FrameReport> frames;
    std::vector<double> eigenvalues;        // of the final keyframe PCA, descending
    std::vector<double> variance_captured;  // [K-1] = fraction captured by K components
    int components = 0, keyframes = 0;
    bool all_pass = true;
    long max_failing_pixels = 0;
    float exposure = 1;
    NoiseFloor noise;
    bool noise_band = false;  // judged beyond per-frame noise bands (noise images)
    bool denoised = false;    // the frames were denoised first (DenoiseMode)
    std::vector<ClosedLoopStep> closed_loop;
    std::vector<StageTiming> timings;
    std::vector<std::string> notes;
    std::uint64_t raw_bytes = 0;   // every frame of the bake's indirect light as float RGB
    std::uint64_t pack_bytes = 0;  // filled in once the pack is written
    // Quantised basis (ImportOptions::basis_storage): the largest change of a
    // component's term, in exposed units (x the day's exposure, tonemap.h) and in the
    // pack's linear units, and how many components were quantised; all 0 when
    // the basis is stored as half only.
    double basis_change_exposed = 0;
    double basis_change_linear = 0;
    int quantized_components = 0;
    std::vector<QuantizationTrial> quantization_trials;  // in the order tried
    // Quantised sky (with the quantised basis): the step in the pack's linear
    // units and as the largest sky term's change in exposed units; 0: half.
    double sky_step_linear = 0;
    double sky_change_exposed = 0;
    // Tile-sparse basis: the tile size (0: not applied, sparsity_reason says
    // why), the final mean K_j and nonzero fraction, every round, and K_j per
    // tile as an image of the pack's size (grey = K_j / K).
    int basis_tile_px = 0;
    std::string sparsity_reason;
    std::string sparsity_judge;  // "frames" or "float-pack" (--sparsity-judge) when applied
    double sparsity_mean_kept = 0;
    double sparsity_nonzero_fraction = 1;
    std::vector<SparsityIteration> sparsity_iterations;
    // Sunlit frames not rendered that the tile-sparse stage judged
    // (ImportOptions::judge_skipped_frames); 0: none, or off.
    int skipped_frames_judged = 0;
    Image sparsity_kept;
    // The worst frame (most failing pixels, then lowest PSNR) as the viewer sees it.
    int worst_frame = -1;
    Image worst_reference, worst_reconstruction, worst_failure_map;
};

struct ImportResult {
    Pack pack;
    ImportReport report;
};

// Everything except writing: throws Error for a bad bake before any work.
ImportResult import_bake(const std::filesystem::path& bake_dir, const ImportOptions& options,
                         const ImportProgress& progress = {});

}  // namespace sunlapse
