// sunlapse import BAKEDIR -o PACK.exr [--keyframes adaptive|all]
//     [--components K | --variance V] [--quality invisible|none]
//     [--max-failing N|F%] [--reference denoised|baked] [--weighting noise|norm|none]
//     [--grow keyframes|components] [--boost-failing N [--boost-after M]]
//     [--basis-storage half|quantized|diffused] [--sky-storage half|quantized]
//     [--basis-sparsity tiles|none] [--basis-tile N] [--sparsity-judge float-pack|frames]
//     [--sparsity-start F] [--sparsity-trim N] [--sparsity-margin M] [--judge-skipped on|off]
//     [--denoise auto|on|off] [--denoise-search R] [--denoise-patch R] [--denoise-strength K]
//     [--fov DEG] [--fix-nonfinite] [--report DIR]
// A bake folder in, one verified pack out; see sunlapse/import.h and docs/import.md.
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sunlapse/bake_reader.h"
#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/import.h"
#include "sunlapse/import_report.h"
#include "sunlapse/pack.h"
#include "sunlapse/pack_writer.h"
#include "sunlapse/progress.h"
#include "verbs.h"

namespace sunlapse::cli {
namespace {

namespace fs = std::filesystem;

struct ImportVerbOptions {
    std::string bake_dir;
    std::string out;
    std::string keyframes = "adaptive";
    std::optional<int> components;
    std::optional<double> variance;
    std::string quality = "invisible";
    std::string max_failing;
    std::string reference = "denoised";
    std::string denoise = "auto";
    DenoiseOptions denoise_options = ImportOptions{}.denoise_options;
    std::string weighting = "noise";
    std::string grow = "keyframes";
    int failing_keyframe_doublings = ImportOptions{}.failing_keyframe_doublings;
    int boost_after_components = ImportOptions{}.boost_after_components;
    std::string sky_storage = "half";
    std::string basis_storage = "half";
    std::string basis_sparsity = "tiles";
    int basis_tile_px = ImportOptions{}.basis_tile_px;
    std::string sparsity_judge = "frames";
    double sparsity_start_energy = ImportOptions{}.sparsity_start_energy;
    int sparsity_trim_rounds = ImportOptions{}.sparsity_trim_rounds;
    double sparsity_margin = ImportOptions{}.sparsity_margin;
    std::string judge_skipped = "on";
    bool fix_nonfinite = false;
    std::string report_dir;
    std::optional<double> fov_degrees;
};

void run(const ImportVerbOptions& o);

// A refused or failed import leaves nothing behind: not the --report
// folders it made (a folder that was there stays).
void run_leaving_nothing_on_failure(const ImportVerbOptions& o) {
    FoldersMadeForOutput report_folders(o.report_dir);
    run(o);
    report_folders.keep();
}

void run(const ImportVerbOptions& o) {
    // Before minutes of work: where the pack and the report go.
    check_output_path(o.out, "-o", ".exr", bake_inputs(o.bake_dir));
    if (!o.report_dir.empty()) {
        if (resolved_path(o.report_dir) == resolved_path(o.out))
            throw Error("--report " + o.report_dir +
                        ": is the pack's -o; give the report a folder of its own");
        make_report_folder(o.report_dir, "--report");
    }

    ImportOptions options;
    options.keyframes = o.keyframes == "all" ? KeyframeMode::All : KeyframeMode::Adaptive;
    options.components = o.components;
    if (o.variance) options.variance = *o.variance;
    options.quality = o.quality == "none" ? QualityMode::None : QualityMode::Invisible;
    if (!o.max_failing.empty()) options.max_failing = MaxFailing::parse(o.max_failing);
    options.reference = o.reference == "baked" ? ReferenceMode::AsBaked : ReferenceMode::Denoised;
    options.weighting = o.weighting == "norm"    ? BasisWeighting::InverseNorm
                        : o.weighting == "noise" ? BasisWeighting::InverseNoise
                                                 : BasisWeighting::None;
    options.denoise = parse_denoise_mode(o.denoise);
    options.denoise_options = o.denoise_options;
    options.fix_nonfinite = o.fix_nonfinite;
    options.failing_frames_become_keyframes = o.grow == "keyframes";
    options.failing_keyframe_doublings = o.failing_keyframe_doublings;
    options.boost_after_components = o.boost_after_components;
    options.quantized_sky = o.sky_storage == "quantized";
    options.basis_storage = o.basis_storage == "half"        ? BasisStorage::Half
                            : o.basis_storage == "quantized" ? BasisStorage::Quantized
                                                             : BasisStorage::Diffused;
    options.basis_sparsity =
        o.basis_sparsity == "none" ? BasisSparsity::None : BasisSparsity::Tiles;
    options.basis_tile_px = o.basis_tile_px;
    options.sparsity_judge = o.sparsity_judge == "float-pack" ? SparsityJudge::FramesAndFloatPack
                                                              : SparsityJudge::Frames;
    options.sparsity_start_energy = o.sparsity_start_energy;
    options.sparsity_trim_rounds = o.sparsity_trim_rounds;
    options.sparsity_margin = o.sparsity_margin;
    options.judge_skipped_frames = o.judge_skipped == "on";
    options.fov_degrees = o.fov_degrees;

    const bool terminal = stderr_is_terminal();
    std::unique_ptr<Progress> bar;
    ImportProgress progress;
    progress.begin = [&](const std::string& stage, int items) {
        bar.reset();
        if (items > 0) bar = std::make_unique<Progress>("import: " + stage, items, terminal);
    };
    progress.advance = [&](int items) {
        if (bar) bar->advance(items);
    };
    progress.end = [&] { bar.reset(); };
    // Every note is "sunlapse import: ...", with a stage's bar open or not.
    progress.note = [&](const std::string& line) {
        if (bar)
            bar->note("sunlapse import: " + line);
        else
            std::cerr << "sunlapse import: " << line << "\n";
    };

    ImportResult result = import_bake(o.bake_dir, options, progress);
    // The pack goes into place once the report, which gives its size, is
    // written: a report that cannot be written leaves no pack (and replaces
    // none).
    validate_pack(result.pack, o.out);  // named as -o, not as the staged file
    write_atomically(o.out, [&](const fs::path& staged) {
        write_pack(staged, result.pack);
        result.report.pack_bytes = fs::file_size(staged);
        if (!o.report_dir.empty()) write_import_report(o.report_dir, result.report);
    });
    std::cout << "wrote " << o.out << ": " << result.pack.components() << " components, "
              << result.pack.keyframes() << " keyframes, " << result.report.pack_bytes
              << " bytes (raw indirect " << result.report.raw_bytes << " bytes, "
              << summary_ratio(result.report) << ")\n";
    if (!o.report_dir.empty())
        std::cout << "report: " << (fs::path(o.report_dir) / "index.html").string() << "\n";
    if (options.quality == QualityMode::Invisible && !result.report.all_pass) {
        std::cerr << "sunlapse import: warning: some frames remain visibly different ("
                  << (o.report_dir.empty()
                          ? std::string("--report DIR shows which")
                          : "see " + (fs::path(o.report_dir) / "index.html").string())
                  << ")\n";
        set_exit_code(1);
    }
}

const Registration registration(30, [](CLI::App& app) {
    auto o = std::make_shared<ImportVerbOptions>();
    CLI::App* verb = app.add_subcommand(
        "import", "Bake folder -> one pack: indirect light, keyframes, PCA over time, verified");
    verb->add_option("bake", o->bake_dir, "Bake folder (manifest.json and its images)")->required();
    verb->add_option("-o,--out", o->out, "Pack file to write (.exr)")->required();
    verb->add_option("--keyframes", o->keyframes, "adaptive (bisection, default) or all")
        ->check(CLI::IsMember({"adaptive", "all"}));
    auto* k = verb->add_option("--components", o->components,
                               "Components K (the closed loop's start with --quality invisible)")
                  ->check(whole_number(1));
    auto* v = verb->add_option("--variance", o->variance,
                               "Smallest K capturing this fraction of the variance (default 0.99)")
                  ->check(finite_number(1e-9, 1.0));
    k->excludes(v);
    v->excludes(k);
    verb->add_option("--quality", o->quality,
                     "invisible (default: every frame judged, K and keyframes grown) or none")
        ->check(CLI::IsMember({"invisible", "none"}));
    verb->add_option(
        "--max-failing", o->max_failing,
        "Failing pixels a frame may have: a count (100) or a fraction (0.02%, the default)");
    verb->add_option("--reference", o->reference,
                     "Judge against the denoised frames (default) or the frames as baked")
        ->check(CLI::IsMember({"denoised", "baked"}));
    verb->add_option("--denoise", o->denoise,
                     "Denoise every sunlit frame first from its noise image (dual-buffer "
                     "non-local means; docs/import.md \"Denoising\"): auto (default: when every "
                     "sunlit frame has one, except with --reference baked; atlases chart by "
                     "chart), on (an error names the first frame without one) or off")
        ->check(CLI::IsMember({"auto", "on", "off"}));
    verb->add_option("--denoise-search", o->denoise_options.search_radius,
                     "Denoiser: search radius, pixels (default 7)")
        ->check(whole_number(0, 64));
    verb->add_option("--denoise-patch", o->denoise_options.patch_radius,
                     "Denoiser: patch radius, pixels (default 3)")
        ->check(whole_number(0, 64));
    verb->add_option("--denoise-strength", o->denoise_options.strength,
                     "Denoiser: k of the variance-normalised patch distance (default 0.45)")
        ->check(finite_number(1e-3, 100.0));
    verb->add_option("--weighting", o->weighting,
                     "How much each keyframe counts in the PCA's basis: noise (default: 1 / its "
                     "noise rms), norm (1 / its norm) or none (plain PCA); see docs/import.md")
        ->check(CLI::IsMember({"none", "norm", "noise"}));
    verb->add_option("--fov", o->fov_degrees,
                     "Viewer's field of view across the image, degrees (default 45 x width / 800)")
        ->check(finite_number(0.01, 179.0));
    verb->add_option("--grow", o->grow,
                     "Closed loop, for a failing frame between keyframes: keyframes (default: it "
                     "becomes one before K grows) or components (K grows first)")
        ->check(CLI::IsMember({"keyframes", "components"}));
    verb->add_option("--boost-failing", o->failing_keyframe_doublings,
                     "Closed loop, for a keyframe that keeps failing: how many times its weight in "
                     "the PCA may double (default 0: never, K grows); see docs/import.md")
        ->check(whole_number(0, 16));
    verb->add_option("--boost-after", o->boost_after_components,
                     "With --boost-failing: the components K grows by for a keyframe that keeps "
                     "failing before its weight doubles (default 3)")
        ->check(whole_number(0));
    verb->add_option("--basis-storage", o->basis_storage,
                     "Basis images: half (default: each value rounded to half only), "
                     "quantized (the coarsest per-component step invisible against the float "
                     "pack's own frames, rounded to the nearest step) or diffused (the same, "
                     "rounding errors diffused); see docs/pack.md")
        ->check(CLI::IsMember({"diffused", "quantized", "half"}));
    verb->add_option("--sky-storage", o->sky_storage,
                     "Sky image: half (default) or quantized (with a quantized or diffused "
                     "basis: the coarsest power-of-two step with which every frame lit with the "
                     "sky as stored still passes); see docs/pack.md")
        ->check(CLI::IsMember({"quantized", "half"}));
    verb->add_option("--basis-sparsity", o->basis_sparsity,
                     "Basis images per tile: tiles (default: in each tile only the components "
                     "its frames need keep their values, the rest stored as 0, grown until "
                     "every frame passes) or none; see docs/import.md \"Tile-sparse basis\"")
        ->check(CLI::IsMember({"tiles", "none"}));
    // Validated by import_bake() (one line naming the option), not by CLI11,
    // so the library refuses it alike.
    verb->add_option("--basis-tile", o->basis_tile_px,
                     "Tile-sparse basis: tile size, pixels (default 8)");
    verb->add_option("--sparsity-judge", o->sparsity_judge,
                     "Tile-sparse basis judged against: frames (default: each frame within "
                     "its noise band, as the closed loop) or float-pack (that and the float "
                     "pack's own reconstruction of it, no band: larger, and closer to the "
                     "truth on noisy bakes; docs/import.md \"The pack's size\")")
        ->check(CLI::IsMember({"frames", "float-pack"}));
    verb->add_option("--sparsity-start", o->sparsity_start_energy,
                     "Tile-sparse basis: each tile starts with its strongest components "
                     "holding this fraction of its energy (default 0.99; 0: one component)")
        ->check(finite_number(0.0, 1.0));
    verb->add_option("--sparsity-trim", o->sparsity_trim_rounds,
                     "Tile-sparse basis: rounds bisecting each tile's components back below "
                     "what the growth reached (default 0: none)")
        ->check(whole_number(0, 16));
    verb->add_option("--sparsity-margin", o->sparsity_margin,
                     "Tile-sparse basis, judged against the float pack: the change judged at "
                     "this many times its size (default 1)")
        ->check(finite_number(1.0, 100.0));
    verb->add_option("--judge-skipped", o->judge_skipped,
                     "Sunlit frames the bake did not render (bake --adaptive): on (default: "
                     "the tile-sparse basis may not change them visibly from the closed "
                     "loop's pack) or off (a smaller pack, in which they may differ "
                     "visibly); docs/import.md \"Skipped frames in the tile-sparse basis\"")
        ->check(CLI::IsMember({"on", "off"}));
    verb->add_flag("--fix-nonfinite", o->fix_nonfinite, "Zero NaN/inf pixels instead of refusing");
    verb->add_option("--report", o->report_dir, "Write report.json, plots and index.html here");
    verb->callback([o] { run_leaving_nothing_on_failure(*o); });
});

}  // namespace
}  // namespace sunlapse::cli
