// `bake --adaptive` against a uniform bake of the same spec
// (docs/adaptive.md). Both bakes render a frame with the same seeds
// (blender_render.py frame_seeds), so a frame both rendered is the same.
//
//     build/bin/bench_adaptive --uniform=DIR [--adaptive=DIR] [--denoise] [--intervals]
//         [--exposure=first|running|VALUE] [--bake-max-failing=N|P%] [--middle-margin=N]
//         [--maps=DIR] [--pack=PACK] [--bounds[=MAX_GAP]] [--table=FILE]
//         [--write-predicted=DIR] [--quiet-halves=on|off]
//
// Without --adaptive: the bisection `bake --adaptive` would run, predicted
// from the uniform bake's frames (its judge, its decisions, its frames), in
// seconds and without a renderer (--bake-max-failing and --middle-margin are
// then `bake --adaptive`'s --max-failing, --middle-margin and --quiet-halves). With
// --adaptive: the real adaptive bake. Either way it prints the frames
// rendered against both of the uniform bake's counts (all its frames: it
// renders the night too; and its sunlit frames, the fair count against a
// uniform bake that skipped the night), the render seconds (the manifests'
// render_seconds: each renderer process's wall time per frame) of both and
// the uniform bake's seconds on the frames the adaptive bake rendered (the
// same machine load, which two bakes made hours apart do not share), and for
// every sunlit frame the
// adaptive bake skipped, its linear interpolation from the adaptive bake's
// rendered neighbours judged against the uniform bake's frame by the
// importer's judge (CompositeJudge, beyond the uniform frame's noise band,
// the importer's exposure over the uniform day, the default max_failing).
// --pack: also every sunlit frame as a viewer of the adaptive bake's pack
// sees it (reconstruct.h indirect_at(): PCA, interpolated coefficients, the
// stored basis) judged against the uniform bake's frame the same way, the
// skipped frames and the rendered ones counted apart.
// --bounds: how far any on-demand bake could go on the uniform frames, with
// the whole day at hand (keyframes.h): the fewest frames whose gaps skip no
// frame visibly different (the importer's judge above), and the fewest for a
// bake that, like the bisection, judges each span by its rendered middle
// (the bake's middle judge, MiddleFrameJudge, with its allowance and its band
// of the three frames' noise, here at the importer's exposure). Gaps of
// at most MAX_GAP steps (default 12); a minute or two.
// --table: the importer's judge on every sunlit frame t strictly inside every
// span [a, b] of usable frames of at most kTableMaxGap steps, t linearly
// interpolated from a and b: one line "a t b failing_pixels" each, after a
// header of the frames (usable, minute). Any rule that places spans and
// judges frames by interpolation can then be tried on the day in seconds
// without a renderer (bench/adaptive_rules.py); 4-6 minutes per day. Its
// judge is the importer's, with the judged frame's own noise band: the bake's
// middle judge has the three frames' noise in its band since 2026-12-13
// (session 12), so the table replays rules under the importer's judge only.
// --write-predicted: the predicted bake as a bake folder DIR, for `sunlapse
// import` and --adaptive=DIR --pack: the uniform manifest with the frames
// the bisection skips not rendered (no files, as `bake --adaptive` leaves
// them), every other entry of the uniform folder linked (symbolic links to
// the same files: the frames a real adaptive bake would render are the
// uniform bake's, same seeds), and the record `bake --adaptive` writes
// (adaptive.json, adaptive.svg). Refused where DIR already holds a manifest.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "bench_args.h"
#include "sunlapse/adaptive_bake.h"
#include "sunlapse/bake_reader.h"
#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/import_denoise.h"
#include "sunlapse/keyframes.h"
#include "sunlapse/pack.h"
#include "sunlapse/progress.h"
#include "sunlapse/reconstruct.h"

namespace fs = std::filesystem;
using namespace sunlapse;

namespace {

// --table's longest span: two hours at the demo day's 5-minute steps, twice
// the gaps within which the demo day's bounds already reach their best
// (docs/adaptive.md, "How far the bisection is from the best").
constexpr int kTableMaxGap = 24;

// --write-predicted (above): `rendered` of the uniform bake's frames.
void write_predicted_bake(const fs::path& dir, const fs::path& uniform_dir, Manifest manifest,
                          const std::vector<bool>& rendered) {
    for (std::size_t t = 0; t < manifest.frames.size(); ++t) {
        if (rendered[t]) continue;
        ManifestFrame& f = manifest.frames[t];
        f.direct = f.gi = f.noise = "";
        f.render_seconds = 0;
    }
    fs::create_directories(dir);
    const fs::path source = fs::absolute(uniform_dir);
    for (const fs::directory_entry& entry : fs::directory_iterator(source)) {
        const std::string name = entry.path().filename().string();
        if (name == "manifest.json" || name == ".lock" || fs::exists(dir / name)) continue;
        fs::create_symlink(entry.path(), dir / name);
    }
    write_manifest(dir / "manifest.json", manifest);
}

double render_seconds(const Manifest& m) {
    double sum = 0;
    for (const ManifestFrame& f : m.frames) sum += f.render_seconds;
    return sum;
}

// The frames `bake --adaptive` would render, decided on the uniform bake's
// frames: each "render" just names the uniform bake's files in a manifest
// that starts with none.
// exposure: "first" (fixed at the first judgement), "running" (updated after
// every level), or a number (fixed).
AdaptiveBakeSummary predicted_bake(const fs::path& uniform_dir, const Manifest& uniform,
                                   const std::string& exposure, const MaxFailing& max_failing,
                                   std::optional<long> middle_margin,
                                   const std::optional<DenoiseOptions>& denoise,
                                   bool quiet_halves) {
    Manifest growing = uniform;
    for (ManifestFrame& f : growing.frames) f.direct = f.gi = f.noise = "";
    const JudgeOptions options = middle_frame_judge_options(uniform, max_failing, middle_margin);
    MiddleFrameJudge judge(uniform_dir, growing, options, denoise);
    if (exposure != "first" && exposure != "running") judge.set_exposure(std::stof(exposure));
    std::vector<bool> sun_up;
    for (const ManifestFrame& f : uniform.frames) sun_up.push_back(f.sun_up());
    AdaptiveBakeSummary summary;
    summary.frame_count = int(uniform.frames.size());
    summary.allowance_pixels = adaptive_judge_options(uniform, max_failing).max_failing_pixels;
    summary.middle_allowance_pixels = options.max_failing_pixels;
    const auto render = [&](const std::vector<int>& frames) {
        for (int t : frames) growing.frames[t] = uniform.frames[t];
        if (exposure == "running") judge.update_exposure();
    };
    summary.rendered = judged_bisection(
        sun_up, render, [&]() -> MiddleFrameJudge& { return judge; }, quiet_halves, summary);
    summary.exposure = judge.exposure();
    return summary;
}

// What `sunlapse import` does to a bake when it denoises (import.cpp): every
// usable frame's indirect light and noise image replaced, the noise image as
// the judge's band reads it.
void denoise_as_the_importer_does(Bake& bake, const DenoiseOptions& options) {
    std::vector<int> frames;
    for (int t = 0; t < int(bake.manifest.frames.size()); ++t)
        if (bake.rendered[t] && bake.manifest.frames[t].sun_up()) frames.push_back(t);
    denoise_bake_frames(bake, frames, options, {});
}

double max_abs_difference(const Image& a, const Image& b) {
    double worst = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i)
        worst = std::max(worst, double(std::abs(a.pixels[i] - b.pixels[i])));
    return worst;
}

// For a failing skipped frame, what one needs to see whether the difference
// is the light's or the reference's noise: the frame as baked, as
// interpolated, what the metric was shown (the band applied), and the
// failed pixels (white), each a PNG at the judge's exposure.
void write_failure_maps(const fs::path& dir, int t, const CompositeJudge& judge,
                        const Image& interpolated, const PdiffResult& r) {
    fs::create_directories(dir);
    char stem[32];
    std::snprintf(stem, sizeof stem, "frame_%04d_", t);
    write_png(dir / (std::string(stem) + "baked.png"), judge.reference_display(t));
    write_png(dir / (std::string(stem) + "interpolated.png"), judge.display(t, interpolated));
    write_png(dir / (std::string(stem) + "judged.png"),
              judge.display(t, judge.judged_candidate(t, interpolated)));
    Image failed(judge.reference_display(t).width, judge.reference_display(t).height, 3);
    for (std::size_t i = 0; i < r.failure_map.size(); ++i)
        for (int c = 0; c < 3; ++c) failed.pixels[i * 3 + c] = r.failure_map[i] ? 1.0f : 0.0f;
    write_png(dir / (std::string(stem) + "failed.png"), failed);
}

}  // namespace

// --help (bench_args.h): the usage lines of this file's head comment.
constexpr const char* kUsage =
    "usage: bench_adaptive --uniform=DIR [--adaptive=DIR] [--denoise] [--intervals]\n           "
    "[--exposure=first|running|VALUE] [--bake-max-failing=N|P%] [--middle-margin=N]\n           "
    "[--maps=DIR] [--pack=PACK] [--bounds[=MAX_GAP]] [--table=FILE]\n           "
    "[--write-predicted=DIR] [--quiet-halves=on|off]\n(what it measures: the head of "
    "bench/bench_adaptive.cpp; its "
    "figures: docs/)\n";

int main(int argc, char** argv) try {
    if (sunlapse::bench::asked_for_help(argc, argv, kUsage)) return 0;
    std::string uniform_text, adaptive_text, exposure = "running", bake_max_failing, maps_text,
                                             middle_margin, pack_text, table_text, predicted_text,
                                             quiet_halves = "on";
    bool print_intervals = false, denoise = false;
    int bounds_gap = 0;  // 0: no --bounds
    for (int i = 1; i < argc; ++i)
        if (std::string(argv[i]) == "--intervals") {
            print_intervals = true;
        } else if (std::string(argv[i]) == "--bounds") {
            bounds_gap = 12;
        } else if (std::string(argv[i]).rfind("--bounds=", 0) == 0) {
            const std::string text = std::string(argv[i]).substr(9);
            std::size_t used = 0;
            try {
                bounds_gap = std::stoi(text, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used == 0 || used != text.size() || bounds_gap < 1)
                throw Error("--bounds: '" + text + "' is not a largest gap of 1 step or more");
        } else if (std::string(argv[i]) == "--denoise") {
            denoise = true;
        } else if (!bench::parse_flag(argv[i], "--uniform", uniform_text) &&
                   !bench::parse_flag(argv[i], "--exposure", exposure) &&
                   !bench::parse_flag(argv[i], "--bake-max-failing", bake_max_failing) &&
                   !bench::parse_flag(argv[i], "--middle-margin", middle_margin) &&
                   !bench::parse_flag(argv[i], "--quiet-halves", quiet_halves) &&
                   !bench::parse_flag(argv[i], "--pack", pack_text) &&
                   !bench::parse_flag(argv[i], "--table", table_text) &&
                   !bench::parse_flag(argv[i], "--maps", maps_text) &&
                   !bench::parse_flag(argv[i], "--write-predicted", predicted_text) &&
                   !bench::parse_flag(argv[i], "--adaptive", adaptive_text)) {
            std::fprintf(stderr, "bench_adaptive: unknown argument %s\n", argv[i]);
            return 2;
        }
    if (quiet_halves != "on" && quiet_halves != "off")
        throw Error("--quiet-halves: '" + quiet_halves + "' is not on or off");
    if (uniform_text.empty()) {
        std::fprintf(stderr, "usage: bench_adaptive --uniform=DIR [--adaptive=DIR]\n");
        return 2;
    }
    if (!table_text.empty()) {
        // Before minutes of judging, not after.
        const fs::path folder = fs::absolute(table_text).parent_path();
        if (!fs::is_directory(folder))
            throw Error("--table: " + table_text + ": folder " + folder.string() +
                        " does not exist");
    }
    if (!predicted_text.empty()) {
        if (!adaptive_text.empty())
            throw Error("--write-predicted: writes the predicted bake, not with --adaptive");
        if (fs::exists(fs::path(predicted_text) / "manifest.json"))
            throw Error("--write-predicted: " + predicted_text +
                        " already holds a bake (manifest.json); name another folder");
    }
    const fs::path uniform_dir = uniform_text;
    Bake uniform = read_bake(uniform_dir);
    const Manifest& um = uniform.manifest;
    const int n = int(um.frames.size());

    // Which frames the adaptive bake has, and their indirect light.
    std::vector<bool> adaptive_rendered(std::size_t(n), false);
    std::optional<Bake> adaptive;
    std::printf("uniform bake %s: %d frames, %.0f render seconds\n", uniform_dir.c_str(), n,
                render_seconds(um));
    if (adaptive_text.empty()) {
        const AdaptiveBakeSummary predicted = predicted_bake(
            uniform_dir, um, exposure,
            bake_max_failing.empty() ? MaxFailing{} : MaxFailing::parse(bake_max_failing),
            middle_margin.empty() ? std::nullopt
                                  : std::optional<long>(parse_middle_margin(middle_margin)),
            denoise ? std::optional<DenoiseOptions>(DenoiseOptions{}) : std::nullopt,
            quiet_halves == "on");
        for (int t : predicted.rendered) adaptive_rendered[t] = true;
        std::printf(
            "predicted adaptive bake (from the uniform frames): %zu intervals judged, "
            "exposure %.4g, middle frames pass with <= %ld failing pixels (the import allows "
            "%ld)\n",
            predicted.intervals.size(), predicted.exposure, predicted.middle_allowance_pixels,
            predicted.allowance_pixels);
        if (quiet_halves == "on")
            std::printf(
                "halves of failed intervals judged by their ends: %zu, %ld accepted "
                "without their middle frame\n",
                predicted.halves.size(),
                long(std::count_if(predicted.halves.begin(), predicted.halves.end(),
                                   [](const JudgedHalf& h) { return h.passed; })));
        if (print_intervals) {
            for (const JudgedInterval& i : predicted.intervals)
                std::printf("  interval %d-%d (minutes %d-%d), middle %d: %ld pixels fail%s\n",
                            i.first, i.last, um.frames[i.first].minute, um.frames[i.last].minute,
                            i.middle, i.pixels_failed, i.passed ? "" : " (split)");
            for (const JudgedHalf& h : predicted.halves)
                std::printf(
                    "  half %d-%d of interval %d-%d-%d: %ld pixels neither witness "
                    "passes%s\n",
                    h.half_first(), h.half_last(), h.first, h.middle, h.last, h.pixels_failed,
                    h.passed ? " (accepted)" : "");
        }
        if (!predicted_text.empty()) {
            write_predicted_bake(predicted_text, uniform_dir, um, adaptive_rendered);
            write_adaptive_record(predicted_text, um, predicted);  // as the bake leaves it
            std::printf("wrote the predicted bake to %s\n", predicted_text.c_str());
        }
    } else {
        adaptive = read_bake(adaptive_text);
        if (int(adaptive->manifest.frames.size()) != n)
            throw Error("bench_adaptive: " + adaptive_text + " has " +
                        std::to_string(adaptive->manifest.frames.size()) + " frames, the uniform " +
                        std::to_string(n));
        adaptive_rendered = adaptive->rendered;
        std::printf("adaptive bake %s: %.0f render seconds\n", adaptive_text.c_str(),
                    render_seconds(adaptive->manifest));
        // The same seeds: a frame both rendered should be the same image.
        int compared = 0;
        double worst = 0;
        for (int t = 0; t < n; ++t)
            if (adaptive_rendered[t] && uniform.rendered[t] && um.frames[t].sun_up()) {
                worst = std::max({worst, max_abs_difference(adaptive->direct[t], uniform.direct[t]),
                                  max_abs_difference(adaptive->indirect[t], uniform.indirect[t])});
                ++compared;
            }
        std::printf("frames both rendered: %d, largest |difference| of direct or indirect: %g\n",
                    compared, worst);
    }
    if (denoise) {
        denoise_as_the_importer_does(uniform, DenoiseOptions{});
        if (adaptive) denoise_as_the_importer_does(*adaptive, DenoiseOptions{});
        // bake_denoise_guide(): the screen features when the manifest names them.
        std::printf("judged as `sunlapse import` judges denoised bakes (--denoise auto), %s\n",
                    um.features_normal.empty() ? "unguided (the bake has no screen features)"
                                               : "guided by the bake's screen features");
    }
    const Bake& rendered_source = adaptive ? *adaptive : uniform;

    std::vector<bool> usable(std::size_t(n), false);
    int sunlit = 0, rendered_sunlit = 0;
    for (int t = 0; t < n; ++t) {
        usable[t] = uniform.rendered[t] && um.frames[t].sun_up();
        sunlit += usable[t];
        rendered_sunlit += usable[t] && adaptive_rendered[t];
    }
    int uniform_frames = 0;
    double uniform_seconds_on_rendered = 0;
    for (int t = 0; t < n; ++t) {
        uniform_frames += uniform.rendered[t];
        if (adaptive_rendered[t]) uniform_seconds_on_rendered += um.frames[t].render_seconds;
    }
    // The goal's "against the uniform bake" is all the frames that bake
    // rendered (the night too); the sunlit count is the fair one against a
    // uniform bake that skipped the night (docs/adaptive.md).
    std::printf(
        "frames rendered: %d of the uniform bake's %d (%.1f %%; goal <= 50 %%), %d of its %d "
        "sunlit (%.1f %%)\n",
        rendered_sunlit, uniform_frames, 100.0 * rendered_sunlit / std::max(1, uniform_frames),
        rendered_sunlit, sunlit, 100.0 * rendered_sunlit / std::max(1, sunlit));
    std::printf("render seconds at the uniform bake's cost per frame: %.0f of %.0f (%.1f %%)%s\n",
                uniform_seconds_on_rendered, render_seconds(um),
                100.0 * uniform_seconds_on_rendered / std::max(1e-9, render_seconds(um)),
                adaptive ? "" : " (predicted)");
    if (adaptive)
        std::printf(
            "render seconds as measured: %.0f adaptive, %.0f uniform (%.1f %%; the two "
            "bakes' machine loads differ)\n",
            render_seconds(adaptive->manifest), render_seconds(um),
            100.0 * render_seconds(adaptive->manifest) / std::max(1e-9, render_seconds(um)));

    // Frame t's indirect light as interpolated from a and b of `source`.
    const auto interpolated_between = [&](const Bake& source, int a, int t, int b) {
        const double alpha = double(um.frames[t].minute - um.frames[a].minute) /
                             double(um.frames[b].minute - um.frames[a].minute);
        return interpolated_indirect(source.indirect[a], source.indirect[b], alpha);
    };
    const JudgeOptions options = adaptive_judge_options(um, MaxFailing{});
    const CompositeJudge judge(uniform, uniform.indirect, usable, options, &uniform.noise);
    int skipped = 0, failing = 0;
    long worst_pixels = 0, total_pixels = 0;
    int worst_frame = -1;
    for (int t = 0; t < n; ++t) {
        if (!usable[t] || adaptive_rendered[t]) continue;
        int a = t, b = t;
        while (a >= 0 && !adaptive_rendered[a]) --a;
        while (b < n && !adaptive_rendered[b]) ++b;
        if (a < 0 || b >= n)
            throw Error("bench_adaptive: sunlit frame " + std::to_string(t) +
                        " has no rendered frame on both sides");
        const Image interpolated = interpolated_between(rendered_source, a, t, b);
        const PdiffResult r = judge.judge(t, interpolated, /*want_failure_map=*/!maps_text.empty());
        ++skipped;
        if (!judge.passes(r)) {
            ++failing;
            if (!maps_text.empty()) write_failure_maps(maps_text, t, judge, interpolated, r);
            total_pixels += r.pixels_failed;
            std::printf("  frame %d (minute %d, from %d and %d): %ld pixels fail\n", t,
                        um.frames[t].minute, a, b, r.pixels_failed);
        }
        if (r.pixels_failed > worst_pixels) {
            worst_pixels = r.pixels_failed;
            worst_frame = t;
        }
    }
    std::printf(
        "skipped sunlit frames: %d; failing the importer's judge (> %ld pixels): %d, %ld pixels "
        "in all; worst frame %d with %ld pixels (exposure %.4g)\n",
        skipped, judge.max_failing_pixels(), failing, total_pixels, worst_frame, worst_pixels,
        judge.exposure());

    if (!table_text.empty()) {
        std::vector<std::pair<int, int>> spans;
        for (int a = 0; a < n; ++a) {
            if (!usable[a]) continue;
            const int last = std::min(n - 1, a + kTableMaxGap);
            for (int b = a + 2; b <= last && usable[b - 1] && usable[b]; ++b)
                spans.emplace_back(a, b);
        }
        std::string text = "# bench_adaptive --table " + uniform_dir.string() +
                           ": frames, then per line: first t last failing_pixels\n";
        text += "frames " + std::to_string(n) + " allowance " +
                std::to_string(judge.max_failing_pixels()) + "\n";
        for (int t = 0; t < n; ++t)
            text += std::to_string(t) + " " + std::to_string(int(usable[t])) + " " +
                    std::to_string(um.frames[t].minute) + "\n";
        Progress progress("bench_adaptive --table", int(spans.size()));
        for (const auto& [a, b] : spans) {
            for (int t = a + 1; t < b; ++t)
                text += std::to_string(a) + " " + std::to_string(t) + " " + std::to_string(b) +
                        " " +
                        std::to_string(
                            judge.judge(t, interpolated_between(uniform, a, t, b)).pixels_failed) +
                        "\n";
            progress.advance();
        }
        progress.finish();
        write_text_file(table_text, text);
        std::printf("table of %zu spans written to %s\n", spans.size(), table_text.c_str());
    }
    if (bounds_gap > 0) {
        std::map<std::pair<int, int>, bool> known;
        const IntervalTest all_inside_pass = [&](int a, int b) {
            const auto key = std::make_pair(a, b);
            if (const auto it = known.find(key); it != known.end()) return it->second;
            bool pass = true;
            for (int t = a + 1; t < b && pass; ++t)
                pass = judge.passes(judge.judge(t, interpolated_between(uniform, a, t, b)));
            return known[key] = pass;
        };
        // The bake's own middle judge (its band of the three frames' noise,
        // its allowance) at the importer's exposure.
        const JudgeOptions middle_options = middle_frame_judge_options(
            um, bake_max_failing.empty() ? MaxFailing{} : MaxFailing::parse(bake_max_failing),
            middle_margin.empty() ? std::nullopt
                                  : std::optional<long>(parse_middle_margin(middle_margin)));
        const long middle_allowance = middle_options.max_failing_pixels;
        MiddleFrameJudge middle_judge(
            uniform_dir, um, middle_options,
            denoise ? std::optional<DenoiseOptions>(DenoiseOptions{}) : std::nullopt);
        middle_judge.set_exposure(judge.exposure());
        const MiddleTest middle_ok = [&](int a, int m, int b) {
            return middle_judge.passes(middle_judge.judge(a, m, b));
        };
        const auto print = [&](const char* what, const std::vector<int>& frames) {
            std::printf("%s: %zu of the %d sunlit frames (%.1f %%):", what, frames.size(), sunlit,
                        100.0 * double(frames.size()) / std::max(1, sunlit));
            for (int t : frames) std::printf(" %d", t);
            std::printf("\n");
        };
        print("bound, fewest frames with no skipped frame visibly different",
              fewest_frames(usable, all_inside_pass, bounds_gap));
        char what[160];
        std::snprintf(what, sizeof what,
                      "bound, fewest frames judged by rendered middles (<= %ld pixels)",
                      middle_allowance);
        print(what, fewest_middle_verified_frames(usable, all_inside_pass, middle_ok, bounds_gap));
    }

    if (!pack_text.empty()) {
        // What the viewer finally sees: the pack's reconstruction, whose
        // closed loop judged only the frames the adaptive bake rendered.
        const Pack pack = read_pack(pack_text);
        if (int(pack.sun.size()) != n)
            throw Error("bench_adaptive: " + pack_text + " has " + std::to_string(pack.sun.size()) +
                        " frames, the uniform bake " + std::to_string(n));
        int counted[2] = {0, 0}, failed[2] = {0, 0};  // [0]: skipped, [1]: rendered
        long worst[2] = {0, 0};
        int worst_at[2] = {-1, -1};
        for (int t = 0; t < n; ++t) {
            if (!usable[t]) continue;
            const int rendered = adaptive_rendered[t] ? 1 : 0;
            const PdiffResult r = judge.judge(t, indirect_at(pack, um.frames[t].minute));
            ++counted[rendered];
            if (!judge.passes(r)) {
                ++failed[rendered];
                std::printf("  pack, %s frame %d (minute %d): %ld pixels fail\n",
                            rendered ? "rendered" : "skipped", t, um.frames[t].minute,
                            r.pixels_failed);
            }
            if (r.pixels_failed > worst[rendered])
                worst[rendered] = r.pixels_failed, worst_at[rendered] = t;
        }
        std::printf(
            "the pack %s against the uniform frames: skipped frames failing %d of %d (worst "
            "frame %d, %ld pixels), rendered frames failing %d of %d (worst frame %d, %ld "
            "pixels)\n",
            pack_text.c_str(), failed[0], counted[0], worst_at[0], worst[0], failed[1], counted[1],
            worst_at[1], worst[1]);
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_adaptive: %s\n", e.what());
    return 1;
}
