#include "sunlapse/import.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <set>

#include "sunlapse/atlas_import.h"
#include "sunlapse/basis_quantization.h"
#include "sunlapse/basis_sparsity.h"
#include "sunlapse/error.h"
#include "sunlapse/gltf.h"
#include "sunlapse/import_denoise.h"
#include "sunlapse/keyframes.h"
#include "sunlapse/pack_writer.h"
#include "sunlapse/probe_import.h"
#include "sunlapse/reconstruct.h"
#include "sunlapse/temporal_basis.h"
#include "sunlapse/weights.h"

namespace sunlapse {

namespace fs = std::filesystem;

double default_fov_degrees(int width) {
    // Yee's default 45 degrees over the paper's 800 pixels; capped below 180.
    return std::min(179.0, 45.0 * double(width) / 800.0);
}

long MaxFailing::pixels_for(long image_pixels) const {
    if (!is_fraction) return long(value);
    return long(std::floor(value * double(image_pixels)));
}

DenoiseMode parse_denoise_mode(const std::string& word) {
    if (word == "auto") return DenoiseMode::Auto;
    if (word == "on") return DenoiseMode::On;
    if (word == "off") return DenoiseMode::Off;
    throw Error("--denoise: '" + word + "' is not auto, on or off");
}

MaxFailing MaxFailing::parse(const std::string& text) {
    MaxFailing out;
    const bool percent = !text.empty() && text.back() == '%';
    const std::string number = percent ? text.substr(0, text.size() - 1) : text;
    const std::optional<double> parsed = parse_decimal(number);
    const double value = parsed.value_or(-1);
    // A count beyond any image (2^40 pixels) would overflow a long later.
    constexpr double kMostPixels = 1099511627776.0;
    if (value < 0 || (percent && value > 100) ||
        (!percent && (value != std::floor(value) || value > kMostPixels)))
        throw Error("--max-failing: '" + text +
                    "' is neither a whole pixel count (e.g. 100) nor a percentage (e.g. 0.02%)");
    out.is_fraction = percent;
    out.value = percent ? value / 100.0 : value;
    return out;
}

std::string MaxFailing::text() const {
    if (!is_fraction) return std::to_string(long(value)) + " pixels";
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%g%%", value * 100.0);
    return buffer;
}

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

class Importer {
  public:
    Importer(const fs::path& dir, const ImportOptions& options, const ImportProgress& progress)
        : dir_(dir), options_(options), progress_(progress) {}

    ImportResult run();

  private:
    void begin(const std::string& stage, int items) {
        stage_ = stage;
        stage_start_ = Clock::now();
        if (progress_.begin) progress_.begin(stage, items);
    }
    void advance(int items) {
        if (progress_.advance) progress_.advance(items);
    }
    void end() {
        if (progress_.end) progress_.end();
        report_.timings.push_back({stage_, seconds_since(stage_start_)});
    }
    void note(const std::string& line) {
        report_.notes.push_back(line);
        if (progress_.note) progress_.note(line);
    }

    int minute(int t) const { return bake_.manifest.frames[t].minute; }
    // Frame t's minute as a fraction of the way from frame a's to frame b's:
    // the weight of b in their linear interpolation.
    double alpha(int a, int t, int b) const {
        return double(minute(t) - minute(a)) / double(minute(b) - minute(a));
    }
    Image interpolated(int a, int b, int t) const;
    bool interval_invisible(int a, int b);
    // What every pack of this import starts from: mode, size, camera, the
    // scene's hash, the sky and the sun table (an atlas's exact one and its
    // sky environment). Made once into base_ when the keyframes are chosen.
    Pack base_pack() const;
    // The PCA's column weights for keyframes `keys` (options_.weighting; empty: none).
    std::vector<double> basis_weights(const TemporalSpectrum& plain,
                                      const std::vector<int>& keys) const;
    Pack build(const std::vector<int>& keys, const TemporalSpectrum& spectrum, int K) const;
    // The usable frames, the last judgement's failures first.
    std::vector<int> judging_order() const;
    // The usable frames that fail from `stored`; judges last failures first and,
    // with stop_early, returns at the first failure. Against each frame's
    // reference within its noise band, or, given `reference`, against
    // `reference`'s own reconstruction of the frame with no band
    // (CompositeJudge::judge_against; reconstructed frame by frame, so the
    // memory is one frame's, not the day's). The candidates are lit with
    // `stored`'s sky when `stored_sky` (its quantised sky judged), else with
    // the bake's.
    std::vector<std::pair<int, long>> failing(const Pack& stored, bool stop_early,
                                              const Pack* reference = nullptr,
                                              bool stored_sky = false);
    bool passes(const std::vector<int>& keys, const TemporalSpectrum& spectrum, int K, Pack* out);
    void verify(const Pack& stored, const std::vector<int>& keys);
    struct Quantized {
        BasisQuantization quantization;  // quantized_components 0: none passed
        double change_exposed = 0;
    };
    // The coarsest quantised basis (basis_quantization.h) of `pack` with which
    // every usable frame still passes, judged as stored against `reference`,
    // `pack` as stored (the float pack the loop verified), with no band.
    Quantized coarsest_passing_quantization(const Pack& pack, const Pack& reference);
    // Lossy storage's two judges, in order (coarsest_passing_quantization()
    // says why): `stored` against `reference` (the float pack as stored)
    // with no band, then against each frame's reference within its band;
    // the first failure of either. Its components and change are the caller's.
    QuantizationTrial judged_storage(const Pack& stored, const Pack& reference, bool stored_sky);
    // coarsest_passing_quantization() into the report; `pack` itself when no
    // quantisation passes.
    Pack quantized_pack(const Pack& pack);
    // `pack` (its basis as quantized_pack() left it) with the coarsest
    // quantised sky (quantized_sky()) with which every usable frame still
    // passes, lit with the sky as stored, against `reference` (the float
    // pack as stored) with no band and against its own reference; into the
    // report.
    Pack with_quantized_sky(const Pack& pack, const Pack& reference);
    // The tile-sparse basis of `pack` (basis_sparsity.h) with which every
    // usable frame passes as stored (options_.sparsity_judge), into the report.
    Pack sparse_pack(const Pack& pack);
    // A sunlit frame the bake did not render, between the rendered (usable)
    // frames it is interpolated from.
    struct SkippedFrame {
        int before = 0, t = 0, after = 0;
    };
    // The skipped frames, when ImportOptions::judge_skipped_frames.
    std::vector<SkippedFrame> skipped_frames() const;
    // How the tile-sparse stage judges one: `stored` against `reference`
    // (both packs as stored) at its minute, no band, lit by its neighbours'
    // interpolated direct light (CompositeJudge::judge_unrendered).
    PdiffResult judge_skipped(const SkippedFrame& s, const Pack& reference, const Pack& stored,
                              bool want_failure_map) const;

    fs::path dir_;
    const ImportOptions& options_;
    const ImportProgress& progress_;
    std::string stage_;
    Clock::time_point stage_start_;
    Bake bake_;
    std::vector<bool> usable_;
    std::vector<SkippedFrame> skipped_;
    std::unique_ptr<CompositeJudge> judge_;
    std::vector<int> last_failures_;
    ImportReport report_;
    Pack base_;  // base_pack(): build() copies it, so no step reads the scene or the sky again
    // An atlas bake's sky environment, read and checked with the bake, not
    // after minutes of denoising and keyframes.
    std::optional<Image> atlas_sky_environment_;
};

Image Importer::interpolated(int a, int b, int t) const {
    return interpolated_indirect(bake_.indirect[a], bake_.indirect[b], alpha(a, t, b));
}

bool Importer::interval_invisible(int a, int b) {
    // The middle frame first: it is the likeliest to fail, and a failure ends the test.
    const int mid = a + (b - a) / 2;
    std::vector<int> order{mid};
    for (int t = a + 1; t < b; ++t)
        if (t != mid) order.push_back(t);
    for (int t : order) {
        if (!usable_[t]) continue;
        if (!judge_->passes(judge_->judge(t, interpolated(a, b, t)))) return false;
    }
    advance(b - a);
    return true;
}

Pack Importer::base_pack() const {
    const Manifest& m = bake_.manifest;
    Pack pack;
    pack.mode = m.mode.empty() ? "screen" : m.mode;
    pack.width = m.width;
    pack.height = m.height;
    pack.camera = m.camera;
    pack.scene = m.scene;
    std::error_code ec;
    if (!m.scene.empty() && fs::is_regular_file(m.scene, ec)) pack.scene_hash = file_hash(m.scene);
    pack.sky = bake_.sky;
    for (const ManifestFrame& f : m.frames) pack.sun.push_back(pack_sun_sample(f));
    // A free camera's minutes lie anywhere between frames (docs/atlas.md).
    if (pack.mode == "atlas") {
        pack.sun = exact_sun_table(m, pack.sun);
        pack.sky_environment = atlas_sky_environment_;
    }
    return pack;
}

std::vector<double> Importer::basis_weights(const TemporalSpectrum& plain,
                                            const std::vector<int>& keys) const {
    if (options_.weighting == BasisWeighting::None) return {};
    if (options_.weighting == BasisWeighting::InverseNoise && report_.noise_band) {
        // The noise images the judge's bands read (the denoised ones when denoised).
        std::vector<double> w;
        for (int t : keys)
            if (const double rms = image_rms(bake_.noise[t]); rms > 0) w.push_back(1 / rms);
        // A frame without noise (all-zero noise image) has no scale of its own.
        return w.size() == keys.size() ? w : std::vector<double>{};
    }
    if (options_.weighting == BasisWeighting::InverseNoise) return {};  // no noise images
    return inverse_norm_weights(plain);
}

Pack Importer::build(const std::vector<int>& keys, const TemporalSpectrum& spectrum, int K) const {
    Pack pack = base_;
    for (int t : keys) pack.keyframe_minutes.push_back(minute(t));
    for (double l : spectrum.eigenvalues) pack.variance.push_back(float(l));
    if (K == 0) return pack;
    std::vector<const Image*> columns;
    for (int t : keys) columns.push_back(&bake_.indirect[t]);
    const TemporalBasis basis =
        temporal_basis(spectrum, K, image_columns(columns), options_.streaming);
    UnitPeakBasis stored = unit_peak_basis(basis, pack.width, pack.height);
    pack.basis = std::move(stored.images);
    pack.coefficients = std::move(stored.coefficients);
    return pack;
}

std::vector<int> Importer::judging_order() const {
    std::vector<int> order = last_failures_;
    for (int t = 0; t < int(usable_.size()); ++t)
        if (usable_[t] &&
            std::find(last_failures_.begin(), last_failures_.end(), t) == last_failures_.end())
            order.push_back(t);
    return order;
}

std::vector<std::pair<int, long>> Importer::failing(const Pack& stored, bool stop_early,
                                                    const Pack* reference, bool stored_sky) {
    std::vector<std::pair<int, long>> failed;
    const Image* sky = stored_sky ? &stored.sky : nullptr;
    for (int t : judging_order()) {
        const Image candidate = indirect_at(stored, minute(t));
        const PdiffResult result =
            reference ? judge_->judge_against(t, indirect_at(*reference, minute(t)), candidate,
                                              /*want_failure_map=*/false, sky)
                      : judge_->judge(t, candidate, /*want_failure_map=*/false, sky);
        if (judge_->passes(result)) continue;
        failed.emplace_back(t, result.pixels_failed);
        if (stop_early) break;
    }
    last_failures_.clear();
    for (const auto& f : failed) last_failures_.push_back(f.first);
    return failed;
}

std::vector<Importer::SkippedFrame> Importer::skipped_frames() const {
    std::vector<SkippedFrame> out;
    int before = -1;
    for (int t = 0; t < int(usable_.size()); ++t) {
        if (!usable_[t]) continue;
        if (before >= 0)
            for (int s = before + 1; s < t; ++s)
                if (!bake_.rendered[s] && bake_.manifest.frames[s].sun_up())
                    out.push_back({before, s, t});
        before = t;
    }
    return out;
}

PdiffResult Importer::judge_skipped(const SkippedFrame& s, const Pack& reference,
                                    const Pack& stored, bool want_failure_map) const {
    // The direct light the viewer would see is the runtime's, exact at any
    // minute; the bake has none for this one, so its neighbours' stand in,
    // interpolated as the indirect light is (the same lerp). Formed anew in
    // every round, with the reference's reconstruction: kept for the day
    // they would make the stage's memory the skipped frames' count times a
    // frame's, not one frame's.
    const Image direct = interpolated_indirect(bake_.direct[s.before], bake_.direct[s.after],
                                               alpha(s.before, s.t, s.after));
    return judge_->judge_unrendered(direct, bake_.manifest.frames[s.t].sky_scale,
                                    indirect_at(reference, minute(s.t)),
                                    indirect_at(stored, minute(s.t)), want_failure_map);
}

bool Importer::passes(const std::vector<int>& keys, const TemporalSpectrum& spectrum, int K,
                      Pack* out) {
    *out = build(keys, spectrum, K);
    const auto failed = failing(as_stored(*out), /*stop_early=*/true);
    ClosedLoopStep step{K, int(keys.size()), failed.empty(), -1, 0};
    if (!failed.empty()) {
        step.first_failing_frame = failed.front().first;
        step.failing_pixels = failed.front().second;
    }
    report_.closed_loop.push_back(step);
    note("closed loop: K = " + std::to_string(K) + ", " + std::to_string(keys.size()) +
         " keyframes: " +
         (failed.empty() ? std::string("every frame passes")
                         : "frame " + std::to_string(step.first_failing_frame) + " fails (" +
                               std::to_string(step.failing_pixels) + " pixels)"));
    advance(1);
    return failed.empty();
}

void Importer::verify(const Pack& stored, const std::vector<int>& keys) {
    begin("verify", int(std::count(usable_.begin(), usable_.end(), true)));
    const std::set<int> key_set(keys.begin(), keys.end());
    // A quantised sky is judged as stored (with_quantized_sky()); a half one
    // as the loop judged it, with the bake's.
    const Image* sky = report_.sky_step_linear > 0 ? &stored.sky : nullptr;
    double worst_psnr = std::numeric_limits<double>::infinity();
    long worst_failed = -1;
    for (int t = 0; t < int(bake_.manifest.frames.size()); ++t) {
        FrameReport& f = report_.frames[t];
        f.keyframe = key_set.count(t) > 0;
        if (!usable_[t]) continue;
        const Image candidate = indirect_at(stored, minute(t));
        const PdiffResult result = judge_->judge(t, candidate, /*want_failure_map=*/false, sky);
        f.failing_pixels = result.pixels_failed;
        f.psnr_db =
            CompositeJudge::psnr_db(judge_->reference_display(t), judge_->display(t, candidate));
        if (!judge_->passes(result)) report_.all_pass = false;
        if (f.failing_pixels > worst_failed ||
            (f.failing_pixels == worst_failed && f.psnr_db < worst_psnr)) {
            worst_failed = f.failing_pixels;
            worst_psnr = f.psnr_db;
            report_.worst_frame = t;
        }
        advance(1);
    }
    if (report_.worst_frame >= 0) {
        const int t = report_.worst_frame;
        const Image candidate = indirect_at(stored, minute(t));
        const PdiffResult result = judge_->judge(t, candidate, /*want_failure_map=*/true);
        report_.worst_reference = judge_->reference_display(t);
        report_.worst_reconstruction = judge_->display(t, candidate);
        // Failed pixels red over a dimmed copy of the reference, so one sees where.
        Image map = report_.worst_reference;
        for (std::size_t i = 0; i < map.pixel_count(); ++i) {
            const bool failed = !result.failure_map.empty() && result.failure_map[i] != 0;
            for (int c = 0; c < 3; ++c)
                map.pixels[i * 3 + c] =
                    failed ? (c == 0 ? 1.0f : 0.0f) : 0.35f * map.pixels[i * 3 + c];
        }
        report_.worst_failure_map = std::move(map);
    }
    end();
}

// The ladder of largest changes per component that the quantised basis is
// tried with, in exposed units (the day's exposure x linear light, before the
// tone curve, tonemap.h; 1 = the tone curve's knee region): quarter-octave
// steps from 1/16, far beyond anything that passed on the demo day (1/512),
// down to 1/16384. Below 1/4096 the steps are finer than half's own rounding
// of the largest components' terms, but not of the small ones: the guided
// demo day (512-sample sky, screen features) passes at no step down to
// 1/4096 and first at 1/5793, 1.37 % of raw against 3.23 % as half
// (docs/import.md "Boosting failing keyframes and a quantised sky").
constexpr double kCoarsestBasisChange = 1.0 / 16.0;
constexpr int kBasisChangeSteps = 41;

double basis_change_at(int step) {
    return kCoarsestBasisChange * std::pow(2.0, -0.25 * step);
}

QuantizationTrial Importer::judged_storage(const Pack& stored, const Pack& reference,
                                           bool stored_sky) {
    QuantizationTrial trial;
    auto failed = failing(stored, /*stop_early=*/true, &reference, stored_sky);
    if (failed.empty()) {
        failed = failing(stored, /*stop_early=*/true, nullptr, stored_sky);
        trial.failed_against_frames = !failed.empty();
    }
    trial.passed = failed.empty();
    if (!failed.empty()) {
        trial.first_failing_frame = failed.front().first;
        trial.failing_pixels = failed.front().second;
    }
    return trial;
}

// A storage trial for the notes: "every frame passes", or which frame failed against what.
std::string storage_outcome(const QuantizationTrial& trial) {
    if (trial.passed) return "every frame passes";
    return "frame " + std::to_string(trial.first_failing_frame) + " fails (" +
           std::to_string(trial.failing_pixels) + " pixels against " +
           (trial.failed_against_frames ? "its reference)" : "the float pack)");
}

Importer::Quantized Importer::coarsest_passing_quantization(const Pack& pack,
                                                            const Pack& reference) {
    // Down the ladder from the coarsest, to the first step that passes. Not a
    // bisection: near the limit, passing is not monotone in the step (the
    // roundings are a new pattern at every step, and the frames that decide
    // fail by a pixel or two: on the demo day, nearest rounding to equal
    // largest changes, 1/512 passed where 1/609 failed frame 65 by 7 pixels
    // against 6). The steps that fail, fail early (each
    // trial judges the frame that failed last first).
    //
    // Judged against the float pack, not the frames: storage must be
    // invisible from what it stores. The closed loop verified the float pack
    // against the frames within their noise bands, which exist so that the
    // loop does not chase Monte Carlo noise; judged there too, the rounding
    // hid in the band (the runtime against clean Cycles: 1.4-8 % failing
    // pixels, 19-30 % diffused, where half gave < 1 %, docs/pack.md). The
    // rounding is not noise, so nothing is forgiven: same exposure, viewing
    // conditions and --max-failing, reference = the float pack's frame. A
    // step must also still pass the loop's own judge (the frames within their
    // bands): both errors together reach verify(), and each passing alone
    // does not make their sum pass (ClosedLoopTest's spectral-reference day).
    for (int step = 0; step < kBasisChangeSteps; ++step) {
        const double change = basis_change_at(step);
        BasisQuantization candidate = quantized_basis(
            pack, change / double(judge_->exposure()),
            options_.basis_storage == BasisStorage::Diffused ? BasisRounding::Diffused
                                                             : BasisRounding::Nearest);
        QuantizationTrial trial =
            judged_storage(as_stored(candidate.pack), reference, /*stored_sky=*/false);
        trial.components = pack.components();
        trial.change_exposed = change;
        report_.quantization_trials.push_back(trial);
        note("quantized basis, K = " + std::to_string(pack.components()) + ", change " +
             std::to_string(change) + " (exposed units): " + storage_outcome(trial));
        advance(1);
        if (trial.passed) return {std::move(candidate), change};
    }
    return {{pack, 0}, 0};
}

Pack Importer::quantized_pack(const Pack& pack) {
    begin("quantize", kBasisChangeSteps);
    // At the loop's K only. More components do not buy a coarser step: each
    // adds its own rounding to every frame (measured on the demo day, nearest
    // rounding to equal largest changes: K 91 passes at 1/1448 against K 73's
    // 1/512, and stores 3.74 MB against 1.99; docs/import.md).
    const Pack reference = as_stored(pack);
    Quantized best = coarsest_passing_quantization(pack, reference);
    end();
    if (best.quantization.quantized_components == 0) {
        note("quantized basis: no step passes; the basis is stored as half");
        return pack;
    }
    report_.basis_change_exposed = best.change_exposed;
    report_.basis_change_linear = best.change_exposed / double(judge_->exposure());
    report_.quantized_components = best.quantization.quantized_components;
    if (!options_.quantized_sky) return std::move(best.quantization.pack);
    return with_quantized_sky(best.quantization.pack, reference);
}

// The sky's ladder, in exposed units of the largest sky term (the step x the
// day's exposure x the largest s(t) of a usable frame): octaves from 1/16
// down to 1/4096; each step the power of two at or below (so that multiples
// are exact in half).
constexpr double kCoarsestSkyChange = 1.0 / 16.0;
constexpr int kSkyChangeSteps = 9;

Pack Importer::with_quantized_sky(const Pack& pack, const Pack& reference) {
    double brightest = 0;  // the largest s(t) over the judged frames
    for (int t = 0; t < int(usable_.size()); ++t)
        if (usable_[t])
            brightest = std::max(brightest, bake_.manifest.frames[std::size_t(t)].sky_scale);
    const double scale = double(judge_->exposure()) * brightest;
    if (!(scale > 0) || pack.sky.pixels.empty()) return pack;
    begin("quantize sky", kSkyChangeSteps);
    // Judged as the basis is (coarsest_passing_quantization()): against the
    // float pack's frames with no band (the sky's rounding is not noise),
    // then against the frames within their bands, the candidates lit with
    // the sky as stored. The sky is judged with the quantised basis, so both
    // roundings together are what passes.
    for (int i = 0; i < kSkyChangeSteps; ++i) {
        const double wanted = std::ldexp(kCoarsestSkyChange, -i) / scale;
        const double step = std::ldexp(1.0, int(std::floor(std::log2(wanted))));
        Pack candidate = pack;
        candidate.sky = quantized_sky(pack.sky, step);
        const QuantizationTrial trial =
            judged_storage(as_stored(candidate), reference, /*stored_sky=*/true);
        const double change = step * scale;
        note("quantized sky, step " + std::to_string(step) + " (" + std::to_string(change) +
             " exposed): " + storage_outcome(trial));
        advance(1);
        if (trial.passed) {
            end();
            report_.sky_step_linear = step;
            report_.sky_change_exposed = change;
            return candidate;
        }
    }
    end();
    note("quantized sky: no step passes; the sky is stored as half");
    return pack;
}

// How far the judge carries a tile's error into its neighbours: the noise
// band's residual blur (pdiff's 5-tap kernel, 2 pixels) reaches 2 pixels.
constexpr int kFailureReachPx = 2;

Pack Importer::sparse_pack(const Pack& pack) {
    const int K = pack.components();
    const BasisTiles tiles(pack.width, pack.height, options_.basis_tile_px);
    const std::vector<double> energies = tile_energies(pack, tiles);
    const std::vector<int> order = components_by_energy(energies, K);
    std::vector<int> kept =
        components_for_energy(energies, order, K, options_.sparsity_start_energy);
    const bool strict = options_.sparsity_judge == SparsityJudge::FramesAndFloatPack;
    report_.sparsity_judge = strict ? "float-pack" : "frames";
    // The pack as the loop left it, as stored: the float-pack judge's
    // reference, and the skipped frames' (ImportOptions::judge_skipped_frames).
    const Pack reference = strict || !skipped_.empty() ? as_stored(pack) : Pack{};
    report_.skipped_frames_judged = int(skipped_.size());
    // Rounds from one component to K grow geometrically (grown_components).
    int rounds = 1 + std::max(0, options_.sparsity_trim_rounds) + 1;
    for (int k = 1; k < K; k = grown_components(k, K)) ++rounds;
    const int usable = int(std::count(usable_.begin(), usable_.end(), true));
    begin("sparsify", rounds * (usable + int(skipped_.size())));

    // One round: every usable frame judged from the pack with `trial` as
    // stored; the tiles within reach of a failing pixel marked. Every failing
    // frame's map, not only the first: a round acts on all of them.
    auto judge_round = [&](const std::vector<int>& trial, std::vector<std::uint8_t>& marked,
                           SparsityIteration& round, Pack* out) {
        Pack candidate = sparse_basis(pack, tiles, order, trial);
        const Pack stored = as_stored(candidate);
        const std::vector<int> frames = judging_order();
        last_failures_.clear();
        marked.assign(std::size_t(tiles.count()), 0);
        for (int t : frames) {
            const Image reconstruction = indirect_at(stored, minute(t));
            PdiffResult result = judge_->judge(t, reconstruction, /*want_failure_map=*/true);
            bool failed = !judge_->passes(result);
            if (failed) mark_failing_tiles(tiles, result.failure_map, kFailureReachPx, marked);
            long pixels = failed ? result.pixels_failed : 0;
            if (strict) {
                const Image float_frame = indirect_at(reference, minute(t));
                // With a margin m, the float pack's frame plus m times the
                // change is judged: the change must stay invisible at m times
                // its size, so that it stays so added to the float pack's own
                // error (against clean Cycles, docs/import.md "Tile-sparse basis").
                Image judged = reconstruction;
                if (options_.sparsity_margin != 1.0)
                    for (std::size_t i = 0; i < judged.pixels.size(); ++i)
                        judged.pixels[i] = float_frame.pixels[i] +
                                           float(options_.sparsity_margin) *
                                               (reconstruction.pixels[i] - float_frame.pixels[i]);
                result = judge_->judge_against(t, float_frame, judged, /*want_failure_map=*/true);
                if (!judge_->passes(result)) {
                    failed = true;
                    pixels = std::max(pixels, result.pixels_failed);
                    mark_failing_tiles(tiles, result.failure_map, kFailureReachPx, marked);
                }
            }
            if (failed) {
                last_failures_.push_back(t);
                ++round.frames_failing;
                round.failing_pixels += pixels;
            }
            advance(1);
        }
        for (const SkippedFrame& s : skipped_) {
            const PdiffResult result =
                judge_skipped(s, reference, stored, /*want_failure_map=*/true);
            if (!judge_->passes(result)) {
                mark_failing_tiles(tiles, result.failure_map, kFailureReachPx, marked);
                ++round.frames_failing;
                ++round.skipped_failing;
                round.failing_pixels += result.pixels_failed;
            }
            advance(1);
        }
        round.mean_kept = mean_kept(tiles, trial);
        round.nonzero_fraction = nonzero_fraction(tiles, trial, K);
        if (out) *out = std::move(candidate);
    };
    auto record = [&](const SparsityIteration& round, const std::string& outcome) {
        report_.sparsity_iterations.push_back(round);
        char line[160];
        std::snprintf(
            line, sizeof line,
            "sparse basis, round %d%s: mean K_j %.2f of %d (%.1f %% of the values kept): ",
            int(report_.sparsity_iterations.size()), round.trim ? " (trim)" : "", round.mean_kept,
            K, 100.0 * round.nonzero_fraction);
        note(line + outcome);
    };
    // below[j]: a K_j with which tile j was last found within reach of a
    // failing pixel (0: none), what the trim rounds bisect up from.
    std::vector<int> below(kept.size(), 0);
    // Grow until every frame passes; ends at K everywhere at the latest,
    // which is the float pack the loop verified.
    auto grow_until_passing = [&]() {
        for (;;) {
            std::vector<std::uint8_t> marked;
            SparsityIteration round;
            Pack candidate;
            judge_round(kept, marked, round, &candidate);
            if (round.frames_failing == 0) {
                record(round, "every frame passes");
                return candidate;
            }
            for (int j = 0; j < tiles.count(); ++j)
                if (marked[j] && kept[j] < K) {
                    below[j] = kept[j];
                    kept[j] = grown_components(kept[j], K);
                    ++round.tiles_grown;
                }
            // Failing only where every tile is already whole (an error carried
            // further than kFailureReachPx): every tile grows.
            if (round.tiles_grown == 0)
                for (std::size_t j = 0; j < kept.size(); ++j)
                    if (kept[j] < K) {
                        below[j] = kept[j];
                        kept[j] = grown_components(kept[j], K);
                        ++round.tiles_grown;
                    }
            const std::string skipped =
                round.skipped_failing > 0
                    ? " (" + std::to_string(round.skipped_failing) + " not rendered)"
                    : "";
            record(round, std::to_string(round.frames_failing) + " frames fail" + skipped + "; " +
                              std::to_string(round.tiles_grown) + " tiles grow");
            // Every tile whole: this is the float pack, which the loop (and, as
            // its own reference, the float-pack judge) passed; not reached
            // unless the judges disagree with the loop's, and then not forever.
            if (round.tiles_grown == 0) return candidate;
        }
    };
    Pack sparse = grow_until_passing();
    // The geometric growth overshoots (a tile may need anything between its
    // last failing K_j and the 1.5x it grew to): bisect each tile's K_j
    // between the two, all tiles at once, a whole judged day per round.
    bool trimmed = false;
    for (int r = 0; r < options_.sparsity_trim_rounds; ++r) {
        std::vector<int> trial = kept;
        int tried = 0;
        for (std::size_t j = 0; j < kept.size(); ++j)
            if (kept[j] - below[j] > 1) {
                trial[j] = (below[j] + kept[j]) / 2;
                ++tried;
            }
        if (tried == 0) break;
        std::vector<std::uint8_t> marked;
        SparsityIteration round;
        round.trim = true;
        judge_round(trial, marked, round, nullptr);
        int kept_lower = 0;
        for (std::size_t j = 0; j < kept.size(); ++j) {
            if (trial[j] == kept[j]) continue;
            if (marked[j]) {
                below[j] = trial[j];
            } else {
                kept[j] = trial[j];
                ++kept_lower;
            }
        }
        trimmed = trimmed || kept_lower > 0;
        record(round, std::to_string(tried) + " tiles tried lower, " + std::to_string(kept_lower) +
                          " kept lower");
    }
    // The trimmed tiles together, judged again (and grown where they fail).
    if (trimmed) sparse = grow_until_passing();
    end();
    report_.basis_tile_px = tiles.tile_px;
    report_.sparsity_mean_kept = mean_kept(tiles, kept);
    report_.sparsity_nonzero_fraction = nonzero_fraction(tiles, kept, K);
    report_.sparsity_kept = kept_image(tiles, kept, K);
    return sparse;
}

ImportResult Importer::run() {
    // Stage 1-2: read, check, subtract.
    std::optional<AtlasPackScene> atlas_scene;  // loaded once, for the denoiser's charts
    {
        BakeReadOptions read;
        read.fix_nonfinite = options_.fix_nonfinite;
        read.on_manifest = [&](int frames) { begin("read", frames); };
        bake_ = read_bake(dir_, read, [&](int) { advance(1); });
        end();
        for (const std::string& n : bake_.notes) note(n);
        // Atlas mode: the pack is drawn with the scene the atlas was baked
        // through (its TEXCOORD_1), not the spec's; its path and hash go in the pack.
        if (bake_.manifest.mode == "atlas") {
            atlas_scene = atlas_pack_scene(dir_, bake_.manifest);
            bake_.manifest.scene = atlas_scene->path.string();
            atlas_sky_environment_ = atlas_sky_environment(dir_);
        }
    }
    // Irradiance probes (docs/probes.md): read and checked now, compressed on
    // the final keyframes below.
    const std::optional<ProbeDay> probe_day = read_probe_day(bake_);
    const Manifest& m = bake_.manifest;
    const int frames = int(m.frames.size());
    report_.bake_dir = dir_.string();
    report_.width = m.width;
    report_.height = m.height;
    report_.raw_bytes =
        std::uint64_t(frames) * std::uint64_t(m.width) * std::uint64_t(m.height) * 3u * 4u;
    report_.max_failing_pixels = options_.max_failing.pixels_for(long(m.width) * long(m.height));
    usable_.assign(std::size_t(frames), false);
    report_.frames.resize(std::size_t(frames));
    for (int t = 0; t < frames; ++t) {
        usable_[t] = bake_.rendered[t] && m.frames[t].sun_up();
        report_.frames[t].index = m.frames[t].index;
        report_.frames[t].minute = m.frames[t].minute;
        report_.frames[t].usable = usable_[t];
    }
    std::vector<int> usable_frames = all_keyframes(usable_);
    if (options_.judge_skipped_frames) skipped_ = skipped_frames();

    // Denoising (import_denoise.h, docs/import.md "Denoising"): each usable
    // frame's indirect light and noise image become denoise_frame()'s, and
    // every stage below (noise band, keyframes, PCA, closed loop, verify)
    // works on them.
    {
        const DenoiseDecision denoise = decide_denoise(
            bake_, usable_frames, options_.denoise, options_.reference, options_.denoise_options);
        if (denoise.apply) {
            begin("denoise", int(usable_frames.size()));
            for (int t : usable_frames) report_.frames[t].noise_rms = image_rms(bake_.noise[t]);
            // From here on the judge's noise band reads each frame's band-
            // equivalent noise: the denoised noise is smooth, not pixel-
            // independent (import_denoise.h).
            const DenoiseGuide guide = atlas_scene ? atlas_denoise_guide(atlas_scene->scene, m)
                                                   : bake_denoise_guide(bake_);
            denoise_bake_frames(bake_, usable_frames, denoise.options, guide,
                                [&](int t, double rms) {
                                    report_.frames[t].noise_rms_denoised = rms;
                                    advance(1);
                                });
            end();
        }
        report_.denoised = denoise.apply;
        note("denoise: " + denoise.reason);
    }

    // The reference every judgement uses. With a noise image for every usable
    // frame, the frames as baked, each judged beyond its own noise band
    // (composite_judge.h); the spectral estimate is for bakes without them.
    begin("reference", 1);
    const bool every_frame_has_noise =
        !usable_frames.empty() &&
        std::all_of(usable_frames.begin(), usable_frames.end(),
                    [&](int t) { return !bake_.noise[t].pixels.empty(); });
    const bool judge_beyond_noise =
        options_.reference == ReferenceMode::Denoised && every_frame_has_noise;
    if (judge_beyond_noise) {
        // Denoised, the frames are the denoiser's, and so are the bands (the
        // band-equivalent noise): "as baked" read as if they were not.
        report_.noise.reason =
            report_.denoised
                ? "the denoised frames; only what differs beyond each frame's noise band (its "
                  "noise image's, as the denoiser leaves it) is judged"
                : "the frames as baked; only what differs beyond each frame's noise band (from "
                  "its own noise image) is judged";
        report_.noise_band = true;
        // Denoised: noise_rms stays the bake's, noise_rms_denoised is this one.
        if (!report_.denoised)
            for (int t : usable_frames) report_.frames[t].noise_rms = image_rms(bake_.noise[t]);
    } else if (options_.reference == ReferenceMode::Denoised && !usable_frames.empty()) {
        std::vector<Image*> images;
        for (int t : usable_frames) images.push_back(&bake_.indirect[t]);
        report_.noise = denoise_to_reference(images, options_.streaming);
        for (std::size_t i = 0; i < usable_frames.size(); ++i)
            report_.frames[usable_frames[i]].noise_rms = report_.noise.frame_noise_rms[i];
    } else {
        report_.noise.reason = usable_frames.empty()
                                   ? "no usable frames"
                                   : "judged against the frames as baked (--reference baked)";
    }
    note("reference: " + report_.noise.reason);
    JudgeOptions judge_options;
    judge_options.metric = options_.metric;
    judge_options.metric.fov_degrees =
        options_.fov_degrees ? *options_.fov_degrees : default_fov_degrees(m.width);
    judge_options.max_failing_pixels = report_.max_failing_pixels;
    judge_ = std::make_unique<CompositeJudge>(bake_, bake_.indirect, usable_, judge_options,
                                              judge_beyond_noise ? &bake_.noise : nullptr);
    report_.exposure = judge_->exposure();
    advance(1);
    end();

    // Keyframes.
    std::vector<int> keys;
    begin("keyframes", int(usable_frames.size()) - int(usable_runs(usable_).size()));
    if (options_.keyframes == KeyframeMode::All) {
        keys = usable_frames;
    } else {
        KeyframeSelector selector{[this](int a, int b) { return interval_invisible(a, b); }};
        keys = selector.select(usable_);
    }
    end();
    note("keyframes: " + std::to_string(keys.size()) + " of " +
         std::to_string(usable_frames.size()) + " usable frames (" + std::to_string(frames) +
         " in the bake)");

    // PCA and the closed loop.
    base_ = base_pack();
    Pack pack = base_;
    TemporalSpectrum spectrum;
    if (keys.empty()) {
        note("no usable frames (night, or nothing rendered): the pack holds no indirect light");
        begin("pca", 1);
        advance(1);
        end();
    } else {
        begin("pca", 1);
        // Per frame, how often its column weight has doubled (closed loop below).
        std::map<int, int> doublings;
        // Per keyframe, the components K grew by while it failed first since
        // its weight last doubled (options_.boost_after_components).
        std::map<int, int> failed_since;
        auto spectrum_of = [&](const std::vector<int>& ks) {
            std::vector<const Image*> columns;
            for (int t : ks) columns.push_back(&bake_.indirect[t]);
            const TemporalSpectrum plain =
                temporal_spectrum(bake_.indirect[ks[0]].pixels.size(), int(ks.size()),
                                  image_columns(columns), false, options_.streaming);
            std::vector<double> weights = basis_weights(plain, ks);
            if (!doublings.empty()) {
                if (weights.empty()) weights.assign(ks.size(), 1.0);
                for (std::size_t i = 0; i < ks.size(); ++i) {
                    const auto it = doublings.find(ks[i]);
                    if (it != doublings.end()) weights[i] = std::ldexp(weights[i], it->second);
                }
            }
            return weights.empty() ? plain : reweighted(plain, weights);
        };
        spectrum = spectrum_of(keys);
        int K =
            options_.components ? *options_.components : spectrum.components_for(options_.variance);
        K = std::clamp(K, 1, int(keys.size()));
        advance(1);
        end();
        if (options_.quality == QualityMode::None) {
            pack = build(keys, spectrum, K);
        } else {
            begin("closed loop", 0);
            for (;;) {
                if (passes(keys, spectrum, K, &pack)) {
                    // The smallest K that passes (fewer components never pass more often).
                    int lo = 1, hi = K;
                    Pack candidate;
                    while (lo < hi) {
                        const int mid = (lo + hi) / 2;
                        if (passes(keys, spectrum, mid, &candidate)) {
                            hi = mid;
                            pack = candidate;
                        } else {
                            lo = mid + 1;
                        }
                    }
                    if (pack.components() != hi) pack = build(keys, spectrum, hi);
                    break;
                }
                // A failing frame between keyframes may fail by its interpolation
                // alone (the bisection accepted it at up to --max-failing pixels, so
                // any PCA change can tip it over); as a keyframe it costs K
                // coefficients, where one more component costs a whole image.
                const int first_failing = report_.closed_loop.back().first_failing_frame;
                if (options_.failing_frames_become_keyframes && first_failing >= 0 &&
                    !std::binary_search(keys.begin(), keys.end(), first_failing)) {
                    keys.insert(std::lower_bound(keys.begin(), keys.end(), first_failing),
                                first_failing);
                    spectrum = spectrum_of(keys);
                    continue;
                }
                // A keyframe that keeps failing as K grows has light of its own
                // (nothing to interpolate from): the PCA shares it out over many
                // small components, each a whole image; weighing the frame twice
                // as much buys it within K.
                const auto doubled = doublings.find(first_failing);
                if (options_.failing_keyframe_doublings > 0 && first_failing >= 0 &&
                    std::binary_search(keys.begin(), keys.end(), first_failing) &&
                    (doubled == doublings.end() ||
                     doubled->second < options_.failing_keyframe_doublings) &&
                    ++failed_since[first_failing] > options_.boost_after_components) {
                    failed_since[first_failing] = 0;
                    const int times = ++doublings[first_failing];
                    report_.frames[std::size_t(first_failing)].weight_doublings = times;
                    note("closed loop: keyframe " + std::to_string(first_failing) + " weighs " +
                         std::to_string(1 << times) + "x in the PCA");
                    spectrum = spectrum_of(keys);
                    continue;
                }
                if (K < int(keys.size())) {
                    ++K;
                    continue;
                }
                // Every component kept and still failing: interpolation between
                // keyframes is what fails, so the failing frames become keyframes.
                const auto failed = failing(as_stored(pack), /*stop_early=*/false);
                std::set<int> grown(keys.begin(), keys.end());
                for (const auto& f : failed) grown.insert(f.first);
                if (grown.size() == keys.size()) {
                    report_.all_pass = false;
                    note("closed loop: " + std::to_string(failed.size()) +
                         " frames still fail with every frame a keyframe and every component kept "
                         "(half-float storage is visible there); writing the best pack");
                    break;
                }
                keys.assign(grown.begin(), grown.end());
                spectrum = spectrum_of(keys);
                note("closed loop: " + std::to_string(failed.size()) +
                     " failing frames become keyframes");
            }
            end();
        }
    }
    const bool judged = options_.quality == QualityMode::Invisible && report_.all_pass;
    if (options_.basis_sparsity == BasisSparsity::None)
        report_.sparsity_reason = "--basis-sparsity none";
    else if (!judged)
        report_.sparsity_reason = "not every frame was judged passing (--quality none, or failing)";
    else if (pack.components() <= 1)
        report_.sparsity_reason = "one component or none: nothing to leave out";
    // Atlas packs keep every component (docs/atlas.md "Basis storage"): the
    // loop judges the atlas texel by texel, a view magnifies a texel to a
    // degree and more, and there the left-out components showed (the demo
    // view against Cycles: 3.7 % failing pixels against 1.5 % without).
    else if (pack.mode == "atlas")
        report_.sparsity_reason = "an atlas pack (a view magnifies its texels)";
    else
        pack = sparse_pack(pack);
    if (!report_.sparsity_reason.empty()) note("sparse basis: off, " + report_.sparsity_reason);
    // Atlas packs keep half floats (docs/atlas.md "Basis storage"): the loop
    // judges the atlas texel by texel, a view magnifies a texel to a degree
    // and more, and there the quantised basis's steps showed (the demo view:
    // 72.8 % failing pixels against 1.4 % with half floats).
    if (options_.basis_storage != BasisStorage::Half && pack.mode != "atlas" &&
        options_.quality == QualityMode::Invisible && report_.all_pass && pack.components() > 0)
        pack = quantized_pack(pack);
    if (probe_day && !keys.empty())
        pack.probes = compress_probes(*probe_day, keys, options_.streaming);
    report_.components = pack.components();
    report_.keyframes = pack.keyframes();
    report_.eigenvalues = spectrum.eigenvalues;
    for (int k = 1; k <= spectrum.frames; ++k)
        report_.variance_captured.push_back(spectrum.energy_captured(k));
    verify(as_stored(pack), keys);
    if (options_.quality == QualityMode::None) report_.all_pass = true;  // not asked
    return ImportResult{std::move(pack), std::move(report_)};
}

}  // namespace

ImportResult import_bake(const fs::path& bake_dir, const ImportOptions& options,
                         const ImportProgress& progress) {
    if (options.components && *options.components < 1)
        throw Error("--components: must be at least 1, got " + std::to_string(*options.components));
    // Past a few thousand a tile is the whole image; past 2^31 minus the
    // image's width the tile count overflowed to no tile at all (a crash).
    if (options.basis_tile_px < 1 || options.basis_tile_px > kMaxBasisTilePx)
        throw Error("--basis-tile: must be 1 to " + std::to_string(kMaxBasisTilePx) +
                    " pixels, got " + std::to_string(options.basis_tile_px));
    if (options.failing_keyframe_doublings < 0 || options.failing_keyframe_doublings > 16)
        throw Error("--boost-failing: must be 0 to 16 doublings, got " +
                    std::to_string(options.failing_keyframe_doublings));
    if (options.boost_after_components < 0)
        throw Error("--boost-after: must be 0 components or more, got " +
                    std::to_string(options.boost_after_components));
    if (options.quantized_sky && options.basis_storage == BasisStorage::Half)
        throw Error(
            "--sky-storage quantized: needs --basis-storage quantized or diffused (the "
            "sky is judged with the quantised basis)");
    if (!(options.variance > 0 && options.variance <= 1))
        throw Error("--variance: must be in (0, 1], got " + std::to_string(options.variance));
    Importer importer(bake_dir, options, progress);
    return importer.run();
}

}  // namespace sunlapse
