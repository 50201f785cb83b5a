// sunlapse diff A B: could a viewer tell the two images apart? Yee's
// perceptual metric (importer/include/sunlapse/pdiff.h) with the reference
// tool's options, one line (or --json) out, exit 0 on PASS and 1 on FAIL,
// and optionally a failure map a person can read. EXR inputs are tone-mapped
// with the one tone map (core/include/sunlapse/tonemap.h) first.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/image.h"
#include "sunlapse/pdiff.h"
#include "sunlapse/tonemap.h"
#include "verbs.h"

namespace sunlapse::cli {
namespace {

namespace fs = std::filesystem;

struct DiffVerbOptions {
    std::string a, b, map;
    PdiffOptions metric;
    std::optional<double> exposure;
    bool json = false;
};

bool is_hdr(const fs::path& path) {
    return lower_extension(path) == ".exr";
}

// The failure map: the first image as grey (its display luminance, dimmed to
// 80 % so that white areas stay distinguishable from marks), failing pixels
// in pure red, the strongest colour next to grey.
Image failure_picture(const Image& display, const std::vector<std::uint8_t>& failed) {
    Image picture(display.width, display.height, 3);
    const int channels = display.channels;
    for (std::size_t i = 0; i < display.pixel_count(); ++i) {
        float* out = picture.pixels.data() + i * 3;
        if (failed[i]) {
            out[0] = 1.0f;
            out[1] = 0.0f;
            out[2] = 0.0f;
            continue;
        }
        const float* p = display.pixels.data() + i * std::size_t(channels);
        const float alpha = (channels == 2 || channels == 4) ? p[channels - 1] : 1.0f;
        const float grey = channels >= 3 ? luminance(p[0], p[1], p[2]) : p[0];
        out[0] = out[1] = out[2] = 0.8f * grey * alpha;
    }
    return picture;
}

void run(const DiffVerbOptions& o) {
    validate(o.metric);  // bad options fail before any file is read
    if (o.exposure && !(*o.exposure > 0.0 && std::isfinite(*o.exposure)))
        throw Error("diff: --exposure " + format_number(*o.exposure) +
                    " must be a positive number");
    if (!o.map.empty() && lower_extension(o.map) != ".png")
        throw Error("diff: the failure map " + o.map + " must be a .png file");
    if (!o.map.empty())
        check_output_path(o.map, "-o", ".png",
                          {{o.a, "the first image"}, {o.b, "the second image"}});

    Image a = read_image(o.a);
    Image b = read_image(o.b);
    if (!a.same_size(b))
        throw Error("diff: the images differ in size: " + o.a + " is " + size_text(a) + ", " + o.b +
                    " is " + size_text(b));

    // HDR goes to display values first, both with one exposure: the one
    // given, else the first HDR image's automatic exposure, so a change in
    // brightness between the two stays visible to the metric.
    std::optional<float> exposure;
    if (is_hdr(o.a) || is_hdr(o.b)) {
        exposure = o.exposure ? float(*o.exposure) : auto_exposure(is_hdr(o.a) ? a : b);
        if (is_hdr(o.a)) a = display_from_linear(a, *exposure);
        if (is_hdr(o.b)) b = display_from_linear(b, *exposure);
    }

    PdiffOptions metric = o.metric;
    metric.want_failure_map = !o.map.empty();
    const PdiffResult result = perceptual_diff(a, b, metric);
    if (!o.map.empty()) {
        if (result.failure_map.empty())  // identical inputs: nothing failed
            write_png(o.map, failure_picture(a, std::vector<std::uint8_t>(a.pixel_count(), 0)));
        else
            write_png(o.map, failure_picture(a, result.failure_map));
    }

    const char* verdict = result.pass ? "PASS" : "FAIL";
    if (o.json) {
        nlohmann::json j;
        j["verdict"] = verdict;
        j["pixels_failed"] = result.pixels_failed;
        j["pixels"] = result.pixels;
        j["threshold_pixels"] = metric.threshold_pixels;
        j["a"] = o.a;
        j["b"] = o.b;
        j["fov_degrees"] = metric.fov_degrees;
        j["gamma"] = metric.gamma;
        j["luminance_cd_m2"] = metric.luminance_cd_m2;
        j["color_factor"] = metric.color_factor;
        j["luminance_only"] = metric.luminance_only;
        j["exposure"] = exposure ? nlohmann::json(*exposure) : nlohmann::json(nullptr);
        j["failure_map"] = o.map.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.map);
        // File names need not be UTF-8; JSON text must be (U+FFFD for such bytes).
        std::cout << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    } else {
        std::cout << verdict << ": " << result.pixels_failed << " of " << result.pixels
                  << " pixels fail (threshold " << metric.threshold_pixels << ")\n";
    }
    set_exit_code(result.pass ? 0 : 1);
}

const Registration registration(50, [](CLI::App& app) {
    auto o = std::make_shared<DiffVerbOptions>();
    CLI::App* verb = app.add_subcommand(
        "diff",
        "Could a viewer tell two images apart? Yee's perceptual metric; exit 0 PASS, 1 FAIL");
    verb->add_option("a", o->a, "First image (.png 8-bit display values, or .exr linear HDR)")
        ->required();
    verb->add_option("b", o->b, "Second image, same size")->required();
    verb->add_option("--fov", o->metric.fov_degrees,
                     "Horizontal field of view of the viewer, degrees, in (0, 180)")
        ->capture_default_str();
    verb->add_option("--gamma", o->metric.gamma, "Display gamma (plain power law), > 0")
        ->capture_default_str();
    verb->add_option("--luminance", o->metric.luminance_cd_m2,
                     "White luminance of the display, cd/m2, > 0")
        ->capture_default_str();
    verb->add_option("--threshold", o->metric.threshold_pixels,
                     "PASS when fewer than this many pixels fail")
        ->capture_default_str();
    verb->add_option("--colorfactor", o->metric.color_factor,
                     "Weight of the colour test, >= 0 (0 turns it off)")
        ->capture_default_str();
    verb->add_flag("--luminance-only", o->metric.luminance_only, "Skip the colour test");
    verb->add_option("--exposure", o->exposure,
                     "Exposure for EXR inputs before the tone map (default: automatic from the "
                     "first EXR image's 95th luminance percentile)");
    verb->add_option("-o,--output", o->map,
                     "Write a failure map (.png): the first image in grey, failures in red");
    verb->add_flag("--json", o->json,
                   "Print JSON: verdict, pixels_failed, pixels, threshold_pixels, options");
    verb->callback([o] { run(*o); });
});

}  // namespace
}  // namespace sunlapse::cli
