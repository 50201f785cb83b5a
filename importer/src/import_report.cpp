#include "sunlapse/import_report.h"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "sunlapse/bake.h"  // kAdaptivePlotName, kAdaptiveRecordName
#include "sunlapse/clock.h"
#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/svg_plot.h"

namespace sunlapse {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// JSON has no infinity: a perfect reconstruction's PSNR is written as null.
json finite_or_null(double v) {
    return std::isfinite(v) ? json(v) : json(nullptr);
}

// Three display images side by side with a 4-pixel grey gap.
Image side_by_side(const Image& a, const Image& b, const Image& c) {
    const int gap = 4;
    Image out(a.width * 3 + gap * 2, a.height, 3, 0.5f);
    const Image* parts[3] = {&a, &b, &c};
    for (int p = 0; p < 3; ++p)
        for (int y = 0; y < a.height; ++y)
            for (int x = 0; x < a.width; ++x)
                for (int ch = 0; ch < 3; ++ch)
                    out.at(p * (a.width + gap) + x, y, ch) = parts[p]->at(x, y, ch);
    return out;
}

}  // namespace

std::string summary_ratio(const ImportReport& r) {
    if (r.raw_bytes == 0) return "no raw frames";
    const double percent = 100.0 * double(r.pack_bytes) / double(r.raw_bytes);
    char text[64];
    if (percent <= 100.0)
        std::snprintf(text, sizeof text, "%.3g %% of raw, %.4g %% smaller", percent,
                      100.0 - percent);
    else  // a day so small that the pack's header outweighs its frames
        std::snprintf(text, sizeof text, "%.3g %% of raw, %.3g x larger", percent,
                      percent / 100.0);
    return text;
}

json report_json(const ImportReport& r) {
    json j;
    j["bake"] = r.bake_dir;
    j["width"] = r.width;
    j["height"] = r.height;
    j["components"] = r.components;
    j["keyframes"] = r.keyframes;
    j["all_frames_pass"] = r.all_pass;
    j["max_failing_pixels"] = r.max_failing_pixels;
    j["exposure"] = r.exposure;
    j["sizes"] = {{"raw_float_bytes", r.raw_bytes},
                  {"pack_bytes", r.pack_bytes},
                  {"ratio", r.raw_bytes ? double(r.pack_bytes) / double(r.raw_bytes) : 0.0}};
    json trials = json::array();
    for (const QuantizationTrial& q : r.quantization_trials)
        trials.push_back({{"components", q.components},
                          {"change_exposed", q.change_exposed},
                          {"passed", q.passed},
                          {"first_failing_frame", q.first_failing_frame},
                          {"failing_pixels", q.failing_pixels},
                          {"failed_against_frames", q.failed_against_frames}});
    j["basis_storage"] = {{"quantized_components", r.quantized_components},
                          {"change_exposed", r.basis_change_exposed},
                          {"change_linear", r.basis_change_linear},
                          {"trials", trials},
                          {"sky_step_linear", r.sky_step_linear},
                          {"sky_change_exposed", r.sky_change_exposed}};
    json rounds = json::array();
    for (const SparsityIteration& i : r.sparsity_iterations)
        rounds.push_back({{"frames_failing", i.frames_failing},
                          {"skipped_failing", i.skipped_failing},
                          {"failing_pixels", i.failing_pixels},
                          {"mean_kept", i.mean_kept},
                          {"nonzero_fraction", i.nonzero_fraction},
                          {"tiles_grown", i.tiles_grown},
                          {"trim", i.trim}});
    j["basis_sparsity"] = {{"applied", r.basis_tile_px > 0},
                           {"tile_px", r.basis_tile_px},
                           {"reason_off", r.sparsity_reason},
                           {"judge", r.sparsity_judge},
                           {"mean_kept", r.sparsity_mean_kept},
                           {"nonzero_fraction", r.sparsity_nonzero_fraction},
                           {"iterations", rounds}};
    // Sunlit frames not rendered that the lossy stages judged (import.h).
    j["skipped_frames_judged"] = r.skipped_frames_judged;
    j["noise"] = {{"applied", r.noise.applied},
                  {"per_frame_noise_band", r.noise_band},
                  {"denoised", r.denoised},
                  {"summary", r.noise.reason},
                  {"signal_components", r.noise.signal_components},
                  {"tail_median_eigenvalue", r.noise.tail_median},
                  {"threshold_eigenvalue", r.noise.threshold}};
    json frames = json::array();
    for (const FrameReport& f : r.frames)
        frames.push_back({{"index", f.index},
                          {"minute", f.minute},
                          {"judged", f.usable},
                          {"keyframe", f.keyframe},
                          {"failing_pixels", f.failing_pixels},
                          {"psnr_db", f.usable ? finite_or_null(f.psnr_db) : json(nullptr)},
                          {"noise_rms", f.noise_rms},
                          {"noise_rms_denoised", f.noise_rms_denoised},
                          {"pca_weight_doublings", f.weight_doublings}});
    j["frames"] = frames;
    json per_k = json::array();
    for (std::size_t k = 0; k < r.variance_captured.size(); ++k)
        per_k.push_back({{"components", k + 1},
                         {"eigenvalue", r.eigenvalues[k]},
                         {"variance_captured", r.variance_captured[k]}});
    j["per_component"] = per_k;
    json loop = json::array();
    for (const ClosedLoopStep& s : r.closed_loop)
        loop.push_back({{"components", s.components},
                        {"keyframes", s.keyframes},
                        {"passed", s.passed},
                        {"first_failing_frame", s.first_failing_frame},
                        {"failing_pixels", s.failing_pixels}});
    j["closed_loop"] = loop;
    json timings = json::object();
    for (const StageTiming& t : r.timings) timings[t.stage] = t.seconds;
    j["timings_seconds"] = timings;
    j["worst_frame"] = r.worst_frame;
    j["notes"] = r.notes;
    return j;
}

void make_report_folder(const fs::path& dir, const std::string& option) {
    const std::string named = option + " " + dir.string();
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir))
        throw Error(named + ": cannot make the folder" +
                    (ec ? ": " + ec.message() : ": a file of that name is in the way"));
    if (::access(dir.c_str(), W_OK | X_OK) != 0)
        throw Error(named + ": cannot write into it: " + std::strerror(errno));
}

void write_import_report(const fs::path& dir, const ImportReport& r) {
    write_text_file(dir / "report.json", report_json(r).dump(2) + "\n");

    SvgPlot variance;
    variance.title = "Variance of the temporal components (paper Fig. 5)";
    variance.x_label = "component k";
    variance.y_label = "eigenvalue (log)";
    variance.log_y = true;
    SvgSeries spectrum{"eigenvalue", "#1f77b4"};
    spectrum.markers = true;
    for (std::size_t k = 0; k < r.eigenvalues.size(); ++k) {
        spectrum.x.push_back(double(k + 1));
        spectrum.y.push_back(r.eigenvalues[k]);
    }
    variance.add(spectrum);
    if (r.components > 0) {
        SvgSeries kept{"kept (K = " + std::to_string(r.components) + ")", "#d62728"};
        kept.markers = true;
        for (int k = 0; k < r.components && k < int(r.eigenvalues.size()); ++k) {
            kept.x.push_back(double(k + 1));
            kept.y.push_back(r.eigenvalues[k]);
        }
        variance.add(kept);
    }
    write_svg_file(dir / "variance.svg", variance.svg());

    SvgPlot per_hour = day_plot("Keyframes per hour (paper Fig. 6)", "keyframes");
    per_hour.x_min = 0;
    per_hour.x_max = 1440;
    std::vector<int> keyframe_minutes;
    for (const FrameReport& f : r.frames)
        if (f.keyframe) keyframe_minutes.push_back(f.minute);
    SvgSeries hours = hourly_counts("keyframes in the hour", "#2ca02c", keyframe_minutes);
    hours.markers = true;
    per_hour.add(hours);
    write_svg_file(dir / "keyframes_per_hour.svg", per_hour.svg());

    SvgPlot failing = day_plot("Failing pixels per frame (reconstruction vs reference)", "pixels");
    SvgSeries fail_series{"failing pixels", "#d62728"};
    fail_series.markers = true;
    SvgSeries limit{"allowed (--max-failing)", "#7f7f7f"};
    limit.dashed = true;
    SvgPlot psnr = day_plot("PSNR per frame (display composites)", "dB");
    SvgSeries psnr_series{"PSNR", "#1f77b4"};
    psnr_series.markers = true;
    for (const FrameReport& f : r.frames) {
        if (!f.usable) continue;
        fail_series.x.push_back(f.minute);
        fail_series.y.push_back(double(f.failing_pixels));
        limit.x.push_back(f.minute);
        limit.y.push_back(double(r.max_failing_pixels));
        psnr_series.x.push_back(f.minute);
        psnr_series.y.push_back(std::isfinite(f.psnr_db) ? f.psnr_db : std::nan(""));
    }
    failing.add(fail_series);
    failing.add(limit);
    psnr.add(psnr_series);
    write_svg_file(dir / "error.svg", svg_document({failing, psnr}));

    std::string worst_html = "<p>No frame was judged (night, or nothing rendered).</p>\n";
    if (r.worst_frame >= 0 && r.worst_reference.width > 0) {
        write_png(dir / "worst_frame.png",
                  side_by_side(r.worst_reference, r.worst_reconstruction, r.worst_failure_map));
        const FrameReport& f = r.frames[r.worst_frame];
        worst_html = "<p>Frame " + std::to_string(f.index) + " at " + clock_text(f.minute) + ": " +
                     std::to_string(f.failing_pixels) + " failing pixels (allowed " +
                     std::to_string(r.max_failing_pixels) +
                     "). Left: reference; middle: reconstruction from the pack as stored; right: "
                     "failing pixels in red.</p>\n<img src=\"worst_frame.png\" alt=\"worst frame\" "
                     "style=\"image-rendering: pixelated; width: 100%; max-width: 1200px\">\n";
    }
    std::string sparsity_html =
        "<p>Not applied: " + (r.sparsity_reason.empty() ? "-" : r.sparsity_reason) + ".</p>\n";
    if (r.basis_tile_px > 0 && r.sparsity_kept.width > 0) {
        write_png(dir / "basis_tiles.png", r.sparsity_kept);
        char text[200];
        std::snprintf(text, sizeof text,
                      "<p>Tiles of %d pixels; mean K_j %.2f of K = %d (%.1f %% of the basis "
                      "values kept) after %d rounds, judged against the %s. Each tile's K_j, "
                      "white = K:</p>\n",
                      r.basis_tile_px, r.sparsity_mean_kept, r.components,
                      100.0 * r.sparsity_nonzero_fraction, int(r.sparsity_iterations.size()),
                      r.sparsity_judge == "frames" ? "frames within their noise bands"
                                                   : "frames and the float pack");
        std::string skipped;
        if (r.skipped_frames_judged > 0)
            skipped = "<p>Also judged: the " + std::to_string(r.skipped_frames_judged) +
                      " sunlit frames the bake did not render, against the closed loop's pack "
                      "(no band; --judge-skipped).</p>\n";
        sparsity_html = std::string(text) + skipped +
                        "<img src=\"basis_tiles.png\" alt=\"components per tile\" "
                        "style=\"image-rendering: pixelated; width: 400px\">\n";
    }
    // An adaptive bake's picture of its decisions (adaptive_bake.h), beside
    // the import's own.
    std::string adaptive_html;
    const fs::path adaptive_plot = fs::path(r.bake_dir) / kAdaptivePlotName;
    if (std::error_code ec; fs::is_regular_file(adaptive_plot, ec)) {
        write_text_file(dir / "adaptive_bake.svg", read_text_file(adaptive_plot));
        adaptive_html =
            "<h2>The adaptive bake</h2>\n<p>What <code>bake --adaptive</code> rendered and "
            "judged (" +
            std::string(kAdaptivePlotName) + " and " + kAdaptiveRecordName +
            " in the bake).</p>\n<img src=\"adaptive_bake.svg\" alt=\"the adaptive bake\">\n";
    }
    std::string html =
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>sunlapse import "
        "report</title>\n"
        "<style>body{font-family:sans-serif;max-width:1000px;margin:2em "
        "auto}img{display:block;margin:1em 0}</style>\n"
        "</head><body>\n<h1>sunlapse import report</h1>\n<p>Bake: " +
        r.bake_dir + " (" + size_text(r) + ")<br>\n" + std::to_string(r.components) +
        " components, " + std::to_string(r.keyframes) + " keyframes; pack " +
        std::to_string(r.pack_bytes) + " bytes, raw " + std::to_string(r.raw_bytes) + " bytes (" +
        summary_ratio(r) + ")<br>\n" +
        (r.all_pass ? "Every judged frame passes."
                    : "<b>Some frames remain visibly different.</b>") +
        "<br>\nReference: " + r.noise.reason + "</p>\n" + adaptive_html +
        "<h2>Variance spectrum</h2>\n<img src=\"variance.svg\" alt=\"variance spectrum\">\n"
        "<h2>Keyframes per hour</h2>\n<img src=\"keyframes_per_hour.svg\" alt=\"keyframes per "
        "hour\">\n"
        "<h2>Error over the day</h2>\n<img src=\"error.svg\" alt=\"error per frame\">\n"
        "<h2>Components per tile (tile-sparse basis)</h2>\n" +
        sparsity_html + "<h2>Worst frame</h2>\n" + worst_html +
        "<p>All numbers: <a href=\"report.json\">report.json</a></p>\n</body></html>\n";
    write_text_file(dir / "index.html", html);
}

}  // namespace sunlapse
