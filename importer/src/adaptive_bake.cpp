#include "sunlapse/adaptive_bake.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/import_denoise.h"
#include "sunlapse/keyframes.h"
#include "sunlapse/progress.h"
#include "sunlapse/spec.h"
#include "sunlapse/svg_plot.h"

namespace sunlapse {

namespace fs = std::filesystem;

JudgeOptions adaptive_judge_options(const Manifest& manifest, const MaxFailing& max_failing) {
    // As `sunlapse import` sets them up by default (import.cpp), so that the
    // bake keeps the frames the import's judge will ask for.
    JudgeOptions options;
    options.metric.fov_degrees = default_fov_degrees(manifest.width);
    options.max_failing_pixels =
        max_failing.pixels_for(long(manifest.width) * long(manifest.height));
    return options;
}

long default_middle_margin_pixels(long allowance_pixels) {
    // Rounded up, so that any allowance above zero keeps at least one pixel
    // of room (integers: 6 / 6 is exactly 1, not 1.0000001 rounded up to 2).
    return (allowance_pixels + kMiddleMarginDivisor - 1) / kMiddleMarginDivisor;
}

long parse_middle_margin(const std::string& text) {
    std::size_t used = 0;
    long value = -1;
    try {
        value = std::stol(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (text.empty() || used != text.size() || value < 0)
        throw Error("--middle-margin: '" + text + "' is not a whole number of pixels (0 or more)");
    return value;
}

long middle_frame_allowance_pixels(long allowance_pixels, std::optional<long> margin_pixels,
                                   const std::string& where) {
    const long margin =
        margin_pixels ? *margin_pixels : default_middle_margin_pixels(allowance_pixels);
    if (margin < 0)
        throw Error("--middle-margin: " + std::to_string(margin) + " pixels is negative");
    if (margin > allowance_pixels)
        throw Error("--middle-margin: " + std::to_string(margin) + " pixels is more than the " +
                    std::to_string(allowance_pixels) + " pixels --max-failing allows" +
                    (where.empty() ? "" : " at " + where));
    return allowance_pixels - margin;
}

JudgeOptions middle_frame_judge_options(const Manifest& manifest, const MaxFailing& max_failing,
                                        std::optional<long> margin_pixels) {
    JudgeOptions options = adaptive_judge_options(manifest, max_failing);
    options.max_failing_pixels = middle_frame_allowance_pixels(
        options.max_failing_pixels, margin_pixels,
        std::to_string(manifest.width) + " x " + std::to_string(manifest.height));
    return options;
}

Image interpolated_frame_noise(const Image& middle, const Image& first, const Image& last,
                               double alpha) {
    for (const Image* end : {&first, &last})
        if (!end->pixels.empty() && (end->width != middle.width || end->height != middle.height ||
                                     end->channels != middle.channels))
            throw Error("interpolated_frame_noise: the noise images differ in size");
    const double wa = (1 - alpha) * (1 - alpha), wb = alpha * alpha;
    const double norm = 1.0 / (1.0 + wa + wb);
    Image out = middle;
    for (std::size_t i = 0; i < out.pixels.size(); ++i) {
        const double m = middle.pixels[i];
        const double a = first.pixels.empty() ? m : first.pixels[i];
        const double b = last.pixels.empty() ? m : last.pixels[i];
        out.pixels[i] = float(std::sqrt((m * m + wa * a * a + wb * b * b) * norm));
    }
    return out;
}

MiddleFrameJudge::MiddleFrameJudge(fs::path bake_dir, const Manifest& manifest,
                                   const JudgeOptions& options,
                                   const std::optional<DenoiseOptions>& denoise)
    : dir_(std::move(bake_dir)), manifest_(&manifest), options_(options), denoise_(denoise) {
    validate(options_.metric);
    options_ = resolved(options_);
}

const MiddleFrameJudge::LoadedFrame& MiddleFrameJudge::load(int t) {
    auto it = frames_.find(t);
    if (it != frames_.end()) return it->second;
    const ManifestFrame& entry = manifest_->frames.at(std::size_t(t));
    const std::string where = "frame " + std::to_string(t);
    if (entry.direct.empty() || entry.gi.empty())
        throw Error("bake --adaptive: " + where + " is judged but the manifest names no image");
    LoadedFrame f;
    f.direct = read_image(dir_ / entry.direct);
    f.indirect = subtract_direct(read_image(dir_ / entry.gi), f.direct, where).image;
    if (!entry.noise.empty()) {
        Image noise = read_image(dir_ / entry.noise);
        if (noise.width != f.indirect.width || noise.height != f.indirect.height)
            throw Error("bake --adaptive: " + where + ": " + entry.noise + " is " +
                        size_text(noise) + ", the frame " + size_text(f.indirect));
        if (denoise_) {
            // Guided as the import will be (its screen features or atlas
            // charts): unguided, the filter blurs the indirect light across
            // the window reveals and the judge fails skipped frames there for
            // the denoiser's blur (docs/adaptive.md).
            // Read at the first denoised frame: the features come with the
            // sky, which the bake renders with its first frames.
            if (!guide_) guide_ = bake_denoise_guide(dir_, *manifest_);
            DenoisedFrame d = denoise_for_judging(f.indirect, noise, *denoise_, nullptr, *guide_);
            f.indirect = std::move(d.indirect);
            noise = std::move(d.noise);
        }
        f.noise = std::move(noise);
    }
    return frames_.emplace(t, std::move(f)).first->second;
}

JudgedFrame MiddleFrameJudge::judged(int t) {
    if (!sky_) sky_ = read_image(dir_ / manifest_->sky);
    const LoadedFrame& f = load(t);
    JudgedFrame frame;
    frame.direct = &f.direct;
    frame.sky = &*sky_;
    frame.sky_scale = manifest_->frames[std::size_t(t)].sky_scale;
    frame.reference = &f.indirect;
    return frame;
}

bool MiddleFrameJudge::has_noise(int t) {
    return !load(t).noise.pixels.empty();
}

void MiddleFrameJudge::update_exposure() {
    if (exposure_fixed_) return;
    exposure_counted_.resize(manifest_->frames.size(), false);
    std::vector<JudgedFrame> added;
    for (int t = 0; t < int(manifest_->frames.size()); ++t) {
        const ManifestFrame& f = manifest_->frames[std::size_t(t)];
        if (!f.sun_up() || f.gi.empty() || exposure_counted_[std::size_t(t)]) continue;
        added.push_back(judged(t));
        exposure_counted_[std::size_t(t)] = true;
    }
    // day_exposure() is a minimum over frames, so taking it over the new
    // frames and the old value is taking it over all of them.
    if (added.empty()) return;
    const float lowest = day_exposure(added, options_);
    exposure_ = exposure_ ? std::min(*exposure_, lowest) : lowest;
}

float MiddleFrameJudge::exposure() {
    if (!exposure_) update_exposure();
    return exposure_.value_or(1.0f);  // day_exposure()'s value for no frames
}

PdiffResult MiddleFrameJudge::judge(int first, int middle, int last) {
    return judge_residual(first, middle, last, 1.0, /*want_map=*/false);
}

PdiffResult MiddleFrameJudge::judge_residual(int first, int middle, int last, double scale,
                                             bool want_map) {
    const float day = exposure();
    const auto minute = [&](int t) { return manifest_->frames[std::size_t(t)].minute; };
    const double alpha =
        double(minute(middle) - minute(first)) / double(minute(last) - minute(first));
    Image candidate = interpolated_indirect(load(first).indirect, load(last).indirect, alpha);
    const Image& rendered = load(middle).indirect;
    if (scale != 1.0)
        for (std::size_t i = 0; i < candidate.pixels.size(); ++i)
            candidate.pixels[i] = float(double(rendered.pixels[i]) +
                                        scale * double(candidate.pixels[i] - rendered.pixels[i]));
    JudgedFrame frame = judged(middle);
    Image band;
    if (has_noise(middle)) {
        Image noise = interpolated_frame_noise(load(middle).noise, load(first).noise,
                                               load(last).noise, alpha);
        if (scale != 1.0)
            for (float& v : noise.pixels) v = float(double(v) * scale);
        band = noise_band(noise, options_.noise_band_sigmas);
        frame.band = &band;
    }
    return judge_frame(frame, candidate, day, options_, want_map);
}

PdiffResult MiddleFrameJudge::judge_held(int from, int at) {
    const float day = exposure();
    JudgedFrame frame = judged(at);
    Image band;
    if (has_noise(at)) {
        // The residual I_from - I_at carries both frames' noise: the band of
        // a middle frame whose ends are both `from` (alpha 0).
        band = noise_band(
            interpolated_frame_noise(load(at).noise, load(from).noise, load(from).noise, 0.0),
            options_.noise_band_sigmas);
        frame.band = &band;
    }
    return judge_frame(frame, load(from).indirect, day, options_, /*want_failure_map=*/true);
}

PdiffResult MiddleFrameJudge::judge_half(int first, int middle, int last, Half half) {
    const auto minute = [&](int t) { return manifest_->frames[std::size_t(t)].minute; };
    const double alpha =
        double(minute(middle) - minute(first)) / double(minute(last) - minute(first));
    const PdiffResult curve = judge_residual(first, middle, last, step_model_ratio(alpha, half),
                                             /*want_map=*/true);
    const int a = half == Half::First ? first : middle;
    const int b = half == Half::First ? middle : last;
    const PdiffResult held_a = judge_held(a, b), held_b = judge_held(b, a);
    PdiffResult unvouched = curve;
    unvouched.pixels_failed = 0;
    for (std::size_t i = 0; i < unvouched.failure_map.size(); ++i) {
        unvouched.failure_map[i] =
            curve.failure_map[i] && (held_a.failure_map[i] || held_b.failure_map[i]);
        unvouched.pixels_failed += unvouched.failure_map[i];
    }
    unvouched.pass = passes(unvouched);
    return unvouched;
}

std::vector<int> judged_bisection(const std::vector<bool>& sun_up, const RenderFrames& render,
                                  const std::function<MiddleFrameJudge&()>& judge,
                                  bool quiet_halves, AdaptiveBakeSummary& summary) {
    const auto middle_ok = [&](int a, int mid, int b) {
        MiddleFrameJudge& j = judge();
        const PdiffResult r = j.judge(a, mid, b);
        summary.intervals.push_back({a, mid, b, r.pixels_failed, j.passes(r), j.exposure()});
        return j.passes(r);
    };
    const auto half_ok = [&](int a, int mid, int b, Half h) {
        MiddleFrameJudge& j = judge();
        const PdiffResult r = j.judge_half(a, mid, b, h);
        summary.halves.push_back({a, mid, b, h, r.pixels_failed, j.passes(r), j.exposure()});
        return j.passes(r);
    };
    return adaptive_bake(sun_up, render, middle_ok, quiet_halves ? HalfTest(half_ok) : HalfTest());
}

double step_model_ratio(double alpha, Half half) {
    const double share = half == Half::Second ? alpha : 1.0 - alpha;
    return std::max(1.0, 0.5 / share);
}

AdaptiveBakeSummary run_adaptive_bake(const BakeOptions& options, const MaxFailing& max_failing,
                                      DenoiseMode denoise, std::optional<long> middle_margin_pixels,
                                      bool quiet_halves) {
    // A margin the allowance cannot hold is refused from the spec's image
    // size, before the folder is touched.
    {
        const BakeSpec spec = read_bake_spec(options.spec_path);
        Manifest size;
        size.width = spec.width;
        size.height = spec.height;
        middle_frame_judge_options(size, max_failing, middle_margin_pixels);
    }
    BakeJob job = prepare_bake(options, /*with_programs=*/true);
    const Manifest& plan = job.manifest;
    const JudgeOptions judge_options =
        middle_frame_judge_options(plan, max_failing, middle_margin_pixels);
    const int n = int(plan.frames.size());
    std::vector<bool> sun_up(std::size_t(n), false);
    for (int i = 0; i < n; ++i) sun_up[i] = plan.frames[i].sun_up();

    bool sky_done = false;
    const auto render = [&](const std::vector<int>& wanted, const std::string& label) {
        // Frames already valid from an earlier (interrupted) run are not rendered again.
        const std::vector<int> todo = frames_to_render(job, wanted);
        const bool need_sky = !sky_done && !sky_problem(job).empty();
        if (!todo.empty() || need_sky) {
            Progress progress(label, int(todo.size()), options.terminal);
            render_frames(job, todo, need_sky, &progress);
        }
        sky_done = true;
    };

    // The exposure follows the frames as they come in (update_exposure) rather
    // than being fixed after the first level: the day's brightest frame need
    // not be one of the first three (measured on the demo day: fixed, the
    // exposure stayed 1.74 x the importer's and 90 % of the sunlit frames were
    // rendered; following, it ends within 0.3 % of it, docs/adaptive.md).
    // Denoised or not as `sunlapse import` will decide (import_denoise.h), from
    // the first frames rendered, so that the bake's decisions and the import's
    // agree (measured on the demo day, docs/adaptive.md: judging denoised frames
    // renders fewer frames and leaves fewer skipped frames visibly different).
    std::optional<MiddleFrameJudge> judge;
    AdaptiveBakeSummary summary;
    summary.allowance_pixels = adaptive_judge_options(plan, max_failing).max_failing_pixels;
    summary.middle_allowance_pixels = judge_options.max_failing_pixels;
    std::cerr << "sunlapse bake --adaptive: a middle frame passes with at most "
              << summary.middle_allowance_pixels << " failing pixels (the import allows "
              << summary.allowance_pixels << ", less a margin of "
              << summary.allowance_pixels - summary.middle_allowance_pixels << ")\n";
    // The bisection's levels as they go: the total is not known beforehand,
    // so each level has its own bar, and a line says what it decided.
    const int sunlit = int(std::count(sun_up.begin(), sun_up.end(), true));
    int level = -1;  // 0: the ends; then each level of middle frames
    int rendered_so_far = 0;
    std::size_t judged_before = 0, halves_before = 0;
    const auto report_level = [&] {
        if (level < 1 || summary.intervals.size() == judged_before) return;
        const auto first = summary.intervals.begin() + std::ptrdiff_t(judged_before);
        const long accepted = std::count_if(first, summary.intervals.end(),
                                            [](const JudgedInterval& i) { return i.passed; });
        const std::size_t judged = summary.intervals.size() - judged_before;
        std::cerr << "sunlapse bake --adaptive: level " << level << ": " << judged
                  << (judged == 1 ? " middle frame" : " middle frames") << " judged, " << accepted
                  << " accepted; ";
        if (quiet_halves) {
            const auto first_half = summary.halves.begin() + std::ptrdiff_t(halves_before);
            const std::size_t halves = summary.halves.size() - halves_before;
            std::cerr << halves << (halves == 1 ? " half" : " halves") << " judged by their ends, "
                      << std::count_if(first_half, summary.halves.end(),
                                       [](const JudgedHalf& h) { return h.passed; })
                      << " accepted; ";
            halves_before = summary.halves.size();
        }
        std::cerr << rendered_so_far << " of " << sunlit << " sunlit frames rendered\n";
        judged_before = summary.intervals.size();
    };
    const auto render_and_update = [&](const std::vector<int>& wanted) {
        report_level();  // the level before, judged since its frames were rendered
        ++level;
        rendered_so_far += int(wanted.size());
        render(wanted, level == 0 ? "bake --adaptive: the ends"
                                  : "bake --adaptive: level " + std::to_string(level));
        if (!judge) {
            Bake first;
            first.manifest = job.manifest;
            first.noise.resize(std::size_t(n));
            std::vector<int> usable;
            for (int t : wanted) {
                if (!sun_up[t]) continue;
                usable.push_back(t);
                const std::string& noise = job.manifest.frames[std::size_t(t)].noise;
                if (!noise.empty()) first.noise[std::size_t(t)] = read_image(job.bake_dir / noise);
            }
            const DenoiseDecision d =
                decide_denoise(first, usable, denoise, ReferenceMode::Denoised);
            summary.denoised = d.apply;
            std::cerr << "sunlapse bake --adaptive: judging with denoise "
                      << (d.apply ? "on" : "off") << " (as import would: " << d.reason << ")\n";
            judge.emplace(job.bake_dir, job.manifest, judge_options,
                          d.apply ? std::optional<DenoiseOptions>(d.options) : std::nullopt);
        }
        judge->update_exposure();
    };
    summary.frame_count = n;
    summary.rendered = judged_bisection(
        sun_up, render_and_update, [&]() -> MiddleFrameJudge& { return *judge; }, quiet_halves,
        summary);
    report_level();  // the last level
    if (summary.rendered.empty())
        render({}, "bake --adaptive: the sky");  // a night-only day still gets its sky
    if (judge) summary.exposure = judge->exposure();
    std::cerr << "sunlapse bake --adaptive: rendered " << summary.rendered.size() << " of " << n
              << " frames (" << sunlit << " with the sun up); " << summary.intervals.size()
              << " intervals judged, "
              << std::count_if(summary.intervals.begin(), summary.intervals.end(),
                               [](const JudgedInterval& i) { return i.passed; })
              << " accepted";
    if (quiet_halves)
        std::cerr << "; " << summary.halves.size() << " halves judged by their ends, "
                  << std::count_if(summary.halves.begin(), summary.halves.end(),
                                   [](const JudgedHalf& h) { return h.passed; })
                  << " accepted without their middle frame";
    std::cerr << "\n";
    write_adaptive_record(job.bake_dir, job.manifest, summary);
    remove_leftover_temporaries(job.bake_dir);  // every frame it asked for is there
    std::cerr << "sunlapse bake --adaptive: its decisions are in "
              << (job.bake_dir / kAdaptiveRecordName).string() << " and, drawn, "
              << (job.bake_dir / kAdaptivePlotName).string() << "\n";
    return summary;
}

void write_adaptive_record(const fs::path& bake_dir, const Manifest& manifest,
                           const AdaptiveBakeSummary& summary) {
    const auto minute = [&](int t) { return manifest.frames.at(std::size_t(t)).minute; };
    nlohmann::json intervals = nlohmann::json::array();
    for (const JudgedInterval& i : summary.intervals)
        intervals.push_back({{"first", i.first},
                             {"middle", i.middle},
                             {"last", i.last},
                             {"minutes", {minute(i.first), minute(i.middle), minute(i.last)}},
                             {"failing_pixels", i.pixels_failed},
                             {"exposure", i.exposure},
                             {"accepted", i.passed}});
    nlohmann::json halves = nlohmann::json::array();
    for (const JudgedHalf& h : summary.halves)
        halves.push_back({{"first", h.half_first()},
                          {"last", h.half_last()},
                          {"minutes", {minute(h.half_first()), minute(h.half_last())}},
                          {"interval", {h.first, h.middle, h.last}},
                          {"unvouched_pixels", h.pixels_failed},
                          {"exposure", h.exposure},
                          {"accepted", h.passed}});
    std::vector<int> rendered_minutes, sunlit_minutes;
    for (int t : summary.rendered) rendered_minutes.push_back(minute(t));
    for (const ManifestFrame& f : manifest.frames)
        if (f.sun_up()) sunlit_minutes.push_back(f.minute);
    const nlohmann::json record = {
        {"frames", manifest.frames.size()},
        {"sunlit_frames", sunlit_minutes.size()},
        {"rendered", summary.rendered},
        {"allowance_pixels", summary.allowance_pixels},
        {"middle_allowance_pixels", summary.middle_allowance_pixels},
        {"exposure", summary.exposure},
        {"denoised", summary.denoised},
        {"intervals", intervals},
        {"halves", halves},
    };
    write_text_file(bake_dir / kAdaptiveRecordName, record.dump(2) + "\n");

    // The middles: failing pixels clamped to the top of a chart four times the
    // allowance tall, where the decision is (a middle far over splits all the same).
    const long top = std::max(4 * summary.middle_allowance_pixels, 10L);
    SvgPlot middles = day_plot("Middle frames judged by bake --adaptive (over " +
                                   std::to_string(top) + " drawn at " + std::to_string(top) + ")",
                               "failing pixels");
    middles.x_min = 0;
    middles.x_max = 1440;
    middles.y_max = double(top);
    SvgSeries accepted{"accepted", "#2ca02c"}, split{"split", "#d62728"};
    accepted.markers = split.markers = true;
    accepted.line = split.line = false;
    for (const JudgedInterval& i : summary.intervals) {
        SvgSeries& s = i.passed ? accepted : split;
        s.x.push_back(minute(i.middle));
        s.y.push_back(double(i.pixels_failed));
    }
    // A half judged by its ends is drawn at its own middle minute, which was
    // not rendered when it was accepted.
    SvgSeries quiet{"half accepted by its ends", "#9467bd"};
    quiet.markers = true;
    quiet.line = false;
    for (const JudgedHalf& h : summary.halves) {
        if (!h.passed) continue;
        quiet.x.push_back(0.5 * (minute(h.half_first()) + minute(h.half_last())));
        quiet.y.push_back(double(h.pixels_failed));
    }
    SvgSeries allowance{"allowance", "#7f7f7f"};
    allowance.dashed = true;
    allowance.x = {0.0, 1440.0};
    allowance.y = {double(summary.middle_allowance_pixels),
                   double(summary.middle_allowance_pixels)};
    middles.add(accepted);
    middles.add(split);
    if (!quiet.x.empty()) middles.add(quiet);
    middles.add(allowance);

    SvgPlot per_hour = day_plot("Frames rendered per hour", "frames");
    per_hour.x_min = 0;
    per_hour.x_max = 1440;
    SvgSeries rendered_series = hourly_counts("rendered", "#1f77b4", rendered_minutes);
    SvgSeries lit_series = hourly_counts("sunlit", "#7f7f7f", sunlit_minutes);
    rendered_series.markers = true;
    lit_series.dashed = true;
    per_hour.add(rendered_series);
    per_hour.add(lit_series);
    write_svg_file(bake_dir / kAdaptivePlotName, svg_document({middles, per_hour}));
}

}  // namespace sunlapse
