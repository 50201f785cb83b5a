// How the runtime's images are judged against Cycles (issue 6, "Quality"):
// shared by tests/RuntimeQualityBakeTest.cpp (tiny bake) and
// bench/bench_quality.cpp (the demo-size figures in docs/runtime.md).
//
// Both images are linear radiance, W/(m^2 sr). They are compared as a viewer
// sees them, with ONE exposure for both:
//
//     exposure = auto_exposure(Cycles' full frame at that minute)
//                (its 95th luminance percentile to tone level 0.8, tonemap.h;
//                 a direct-only image alone is mostly black in places, so its
//                 own percentile can be 0 and would give exposure 1)
//     display  = display_from_linear(image, exposure)      values in [0, 1]
//     PSNR     = 10 log10(1 / mean over pixels and RGB of (display_a - display_b)^2)
//     failing  = pixels Yee's metric flags (pdiff.h), viewer's field of view
//                45 deg x width / 800 (the importer's default: the same view
//                at 800x600), default luminance 100 cd/m^2, gamma 2.2
//
// The Cycles reference of the full composite at a minute t is
//
//     gi_t + s(t) sky
//
// (gi_t: the sun at t with its bounces, sky off; sky: the sky alone at scale
// 1 with all its bounces). Light transport is linear in the emitters, so
// this sum is exactly one Cycles render of sun + sky at s(t), up to noise.
#pragma once

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <vector>

#include "sunlapse/composite_judge.h"
#include "sunlapse/error.h"
#include "sunlapse/image.h"
#include "sunlapse/pdiff.h"
#include "sunlapse/tonemap.h"

namespace sunlapse::quality {

struct Figures {
    float exposure = 1;
    double psnr_db = 0;
    long pixels_failed = 0;
    long pixels = 0;
    double failing_percent() const { return pixels ? 100.0 * double(pixels_failed) / pixels : 0; }
};

// The first three channels of an image (the runtime writes RGBA, Cycles RGB).
inline Image rgb_of(const Image& image) {
    if (image.channels == 3) return image;
    if (image.channels < 3)
        throw Error("expected an RGB image, got " + std::to_string(image.channels) + " channel(s)");
    Image rgb(image.width, image.height, 3);
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x)
            for (int c = 0; c < 3; ++c) rgb.at(x, y, c) = image.at(x, y, c);
    return rgb;
}

inline Image read_rgb(const std::filesystem::path& path) {
    return rgb_of(read_image(path));
}

// gi + sky_scale * sky: the Cycles render of sun + sky at s(t) (see above).
inline Image sun_and_sky(const Image& gi, const Image& sky, double sky_scale) {
    if (gi.width != sky.width || gi.height != sky.height)
        throw Error("gi and sky images differ in size");
    Image out = rgb_of(gi);
    const Image sky_rgb = rgb_of(sky);
    for (std::size_t i = 0; i < out.pixels.size(); ++i)
        out.pixels[i] += float(sky_scale) * sky_rgb.pixels[i];
    return out;
}

// What Cycles makes of a pixel, from an image rendered `factor` times larger:
// Cycles integrates each pixel with its default pixel filter, Blackman-Harris
// of filter_width 1.5 pixels, which Cycles' filter table doubles for this
// filter (film.cpp: "width *= 2"), so a window 3 pixels across (standard
// deviation about 0.42 pixel), separable (x and y from one 1D table), so
// edges are soft; the runtime takes one sample at the pixel centre, so they
// are hard. This is the runtime's image with Cycles' anti-aliasing.
inline Image cycles_pixel_filter(const Image& large, int factor) {
    constexpr double kWidthPixels = 3.0;
    const Image in = rgb_of(large);
    Image out(in.width / factor, in.height / factor, 3);
    // Weights of the large image's samples around a pixel centre, one axis.
    const int reach = int(std::ceil(kWidthPixels / 2 * factor));
    std::vector<double> w;
    for (int i = -reach; i < reach; ++i) {
        const double x = (i + 0.5) / factor;  // sample centre - pixel centre, pixels
        const double u = x / kWidthPixels + 0.5;
        const double pi = 3.14159265358979323846;
        w.push_back(u <= 0 || u >= 1
                        ? 0.0
                        : 0.35875 - 0.48829 * std::cos(2 * pi * u) +
                              0.14128 * std::cos(4 * pi * u) - 0.01168 * std::cos(6 * pi * u));
    }
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x)
            for (int c = 0; c < 3; ++c) {
                double sum = 0, weight = 0;
                for (int j = 0; j < 2 * reach; ++j)
                    for (int i = 0; i < 2 * reach; ++i) {
                        const int sx = x * factor + factor / 2 - reach + i;
                        const int sy = y * factor + factor / 2 - reach + j;
                        if (sx < 0 || sy < 0 || sx >= in.width || sy >= in.height) continue;
                        const double ww = w[i] * w[j];
                        sum += ww * in.at(sx, sy, c);
                        weight += ww;
                    }
                out.at(x, y, c) = float(sum / weight);
            }
    return out;
}

// `image` against `reference`, both linear, as defined at the top, with the
// given exposure (a direct-only image is judged with the exposure of the
// full frame at its minute, as a viewer who toggles the indirect light off).
inline Figures compare(const Image& image, const Image& reference, float exposure) {
    const Image a = rgb_of(image), b = rgb_of(reference);
    if (a.width != b.width || a.height != b.height)
        throw Error("images differ in size: " + std::to_string(a.width) + "x" +
                    std::to_string(a.height) + " and " + std::to_string(b.width) + "x" +
                    std::to_string(b.height));
    Figures f;
    f.exposure = exposure;
    const Image da = display_from_linear(a, f.exposure);
    const Image db = display_from_linear(b, f.exposure);
    f.psnr_db = CompositeJudge::psnr_db(da, db);
    PdiffOptions options;
    options.fov_degrees = 45.0 * a.width / 800.0;
    const PdiffResult r = perceptual_diff(da, db, options);
    f.pixels_failed = r.pixels_failed;
    f.pixels = r.pixels;
    return f;
}

// The same over the pixels where mask (first channel) > 0.5 only: PSNR of
// those pixels, and those of Yee's failing pixels that lie there (the metric
// itself runs on the whole image, as a viewer sees it). For the error of an
// added object (scripts/measure_add.sh: the mask is blender_reference.py's
// --object-mask).
inline Figures compare_in_mask(const Image& image, const Image& reference, float exposure,
                               const Image& mask) {
    const Image a = rgb_of(image), b = rgb_of(reference);
    if (!a.same_size(b) || !a.same_size(mask))
        throw Error("image, reference and mask differ in size");
    Figures f;
    f.exposure = exposure;
    const Image da = display_from_linear(a, exposure), db = display_from_linear(b, exposure);
    PdiffOptions options;
    options.fov_degrees = 45.0 * a.width / 800.0;
    options.want_failure_map = true;
    const PdiffResult r = perceptual_diff(da, db, options);
    double squared = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            if (!(mask.at(x, y, 0) > 0.5f)) continue;
            ++f.pixels;
            f.pixels_failed +=
                r.failure_map[std::size_t(y) * std::size_t(a.width) + std::size_t(x)];
            for (int c = 0; c < 3; ++c) {
                const double d = double(da.at(x, y, c)) - double(db.at(x, y, c));
                squared += d * d;
            }
        }
    if (f.pixels == 0) throw Error("the mask selects no pixel");
    const double mse = squared / (3.0 * double(f.pixels));
    f.psnr_db = mse > 0 ? 10.0 * std::log10(1.0 / mse) : std::numeric_limits<double>::infinity();
    return f;
}

// The same with the exposure auto_exposure(reference).
inline Figures compare(const Image& image, const Image& reference) {
    return compare(image, reference, auto_exposure(rgb_of(reference)));
}

}  // namespace sunlapse::quality
