// Yee's perceptual metric over float planes (structure of arrays): one pass
// converts both images to luminance (and CIE L*a*b* chroma), the pyramids are
// separable blurs over whole planes, and the per-pixel test is a few
// branch-free loops per row. Rows are shared among threads; the planes are
// kept per calling thread between calls, and nothing is allocated per pixel.
#include "sunlapse/pdiff.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "pdiff_math.h"
#include "sunlapse/error.h"
#include "sunlapse/pdiff_parts.h"

// The hot loops are compiled twice, for baseline x86-64 (SSE2, 4 floats a
// vector) and for x86-64-v3 (AVX2 + FMA, 8 floats), and the loader picks the
// one the CPU runs, so one binary is both portable and fast.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SUNLAPSE_PDIFF_HOT __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define SUNLAPSE_PDIFF_HOT
#endif

namespace sunlapse {

namespace pdiff {

int mirror_index(int i, int n) {
    if (i < 0) i = -i;
    if (i >= n) i = 2 * n - i - 1;
    // Only a 1-pixel-wide image reaches past the rule above (at i = +-2).
    return std::clamp(i, 0, n - 1);
}

namespace {

constexpr float k0 = kBlurKernel[0], k1 = kBlurKernel[1], k2 = kBlurKernel[2], k3 = kBlurKernel[3],
                k4 = kBlurKernel[4];

SUNLAPSE_PDIFF_HOT void blur_row_x(const float* source, float* destination, int width) {
    const auto tap = [&](int x) {
        float sum = 0.0f;
        for (int i = -2; i <= 2; ++i)
            sum += kBlurKernel[i + 2] * source[mirror_index(x + i, width)];
        return sum;
    };
    if (width < 5) {
        for (int x = 0; x < width; ++x) destination[x] = tap(x);
        return;
    }
    destination[0] = tap(0);
    destination[1] = tap(1);
#pragma omp simd
    for (int x = 2; x < width - 2; ++x)
        destination[x] = k0 * source[x - 2] + k1 * source[x - 1] + k2 * source[x] +
                         k3 * source[x + 1] + k4 * source[x + 2];
    destination[width - 2] = tap(width - 2);
    destination[width - 1] = tap(width - 1);
}

SUNLAPSE_PDIFF_HOT void blur_row_y(const float* source, float* destination, int width, int height,
                                   int y) {
    const std::size_t w = std::size_t(width);
    const float* r0 = source + std::size_t(mirror_index(y - 2, height)) * w;
    const float* r1 = source + std::size_t(mirror_index(y - 1, height)) * w;
    const float* r2 = source + std::size_t(y) * w;
    const float* r3 = source + std::size_t(mirror_index(y + 1, height)) * w;
    const float* r4 = source + std::size_t(mirror_index(y + 2, height)) * w;
    float* out = destination + std::size_t(y) * w;
#pragma omp simd
    for (std::size_t x = 0; x < w; ++x)
        out[x] = k0 * r0[x] + k1 * r1[x] + k2 * r2[x] + k3 * r3[x] + k4 * r4[x];
}

// Runs body(first_row, end_row) over [0, rows) on up to `threads` threads.
template <class Body>
void parallel_rows(int rows, int threads, const Body& body) {
    threads = std::clamp(threads, 1, std::max(1, rows / 16));
    if (threads == 1) {
        body(0, rows);
        return;
    }
    std::vector<std::jthread> workers;
    workers.reserve(std::size_t(threads - 1));
    for (int t = 1; t < threads; ++t)
        workers.emplace_back([&, t] { body(rows * t / threads, rows * (t + 1) / threads); });
    body(0, rows / threads);
}  // jthreads join here

int worker_count() {
    const unsigned hardware = std::thread::hardware_concurrency();
    return hardware == 0 ? 2 : int(std::min(hardware, 64u));
}

void blur_parallel(const float* source, float* destination, float* scratch, int width, int height,
                   int threads) {
    const std::size_t w = std::size_t(width);
    parallel_rows(height, threads, [&](int first, int end) {
        for (int y = first; y < end; ++y)
            blur_row_x(source + std::size_t(y) * w, scratch + std::size_t(y) * w, width);
    });
    parallel_rows(height, threads, [&](int first, int end) {
        for (int y = first; y < end; ++y) blur_row_y(scratch, destination, width, height, y);
    });
}

}  // namespace

void blur(const float* source, float* destination, float* scratch, int width, int height) {
    blur_parallel(source, destination, scratch, width, height, 1);
}

float csf(float cycles_per_degree, float adaptation_cd_m2) {
    return detail::csf_inline(cycles_per_degree, detail::csf_a(adaptation_cd_m2),
                              detail::csf_b(adaptation_cd_m2));
}

float tvi(float adaptation_cd_m2) {
    return detail::tvi_inline(adaptation_cd_m2);
}

float masking(float contrast) {
    return detail::masking_inline(contrast);
}

float field_width_degrees(double fov_degrees) {
    return float(2.0 * std::tan(0.5 * fov_degrees * std::numbers::pi / 180.0) * 180.0 /
                 std::numbers::pi);
}

float pixels_per_degree(int width_pixels, double fov_degrees) {
    return float(width_pixels) / field_width_degrees(fov_degrees);
}

int adaptation_level(float field_width_degrees) {
    float pixels = 1.0f;
    for (int level = 0; level < kPyramidLevels; ++level) {
        if (pixels > field_width_degrees) return level;
        pixels *= 2.0f;
    }
    return kPyramidLevels - 1;
}

float fast_exp2(float x) {
    return detail::exp2_inline(x);
}
float fast_log2(float x) {
    return detail::log2_inline(x);
}
float fast_pow(float x, float y) {
    return detail::pow_inline(x, y);
}

}  // namespace pdiff

namespace {

using namespace pdiff;

// Adobe RGB (1998), D65, linear RGB -> XYZ: the matrix the reference uses
// (Lindbloom's published values, to its six digits).
constexpr float kRgbToXyz[3][3] = {{0.576700f, 0.185556f, 0.188212f},
                                   {0.297361f, 0.627355f, 0.0752847f},
                                   {0.0270328f, 0.0706879f, 0.991248f}};

struct ImagePlanes {
    std::array<std::vector<float>, kPyramidLevels> luminance;  // cd/m², level 0 = unblurred
    std::vector<float> chroma_a, chroma_b;                     // CIE a*, b*
};

// Pixel i of an image as RGBA in [0, 1] (grey is R = G = B, no alpha is 1;
// NaN reads 0), as the identity test sees it.
std::array<float, 4> rgba_at(const Image& image, std::size_t i) {
    const float* p = image.pixels.data() + i * std::size_t(image.channels);
    const bool grey = image.channels < 3;
    const bool has_alpha = image.channels == 2 || image.channels == 4;
    std::array<float, 4> v = {p[0], p[grey ? 0 : 1], p[grey ? 0 : 2],
                              has_alpha ? p[image.channels - 1] : 1.0f};
    for (float& x : v) x = std::isnan(x) ? 0.0f : std::clamp(x, 0.0f, 1.0f);
    return v;
}

bool identical(const Image& a, const Image& b) {
    if (a.channels == b.channels) return a.pixels == b.pixels;
    for (std::size_t i = 0; i < a.pixel_count(); ++i)
        if (rgba_at(a, i) != rgba_at(b, i)) return false;
    return true;
}

// Display value -> linear. An 8-bit value (an exact k / 255, as read_image()
// gives for a PNG) reads a table made the reference's way, powf(k / 255,
// gamma), so both see the very same floats; anything else uses fast_pow.
struct GammaDecoder {
    float gamma;
    std::array<float, 256> table;

    explicit GammaDecoder(float g) : gamma(g) {
        for (int k = 0; k < 256; ++k) table[std::size_t(k)] = std::pow(float(k) / 255.0f, gamma);
    }
};

// Per-thread row buffers for convert_rows (deinterleaved, premultiplied).
struct RowBuffers {
    std::vector<float> red, green, blue;
    explicit RowBuffers(int width) : red(std::size_t(width)), green(red), blue(red) {}
};

// Clamped (NaN -> 0) and premultiplied by alpha before the gamma: a
// transparent pixel is black, as the reference sees it (its conformance
// table agrees; straight alpha fails 10 of the 66 rows).
void deinterleave_row(const Image& image, std::size_t row, RowBuffers& rows) {
    const int w = image.width, channels = image.channels;
    const float* p = image.pixels.data() + row * std::size_t(channels);
    const bool grey = channels < 3;
    const bool has_alpha = channels == 2 || channels == 4;
    const auto clamp01 = [](float x) { return x > 0.0f ? (x < 1.0f ? x : 1.0f) : 0.0f; };
    for (int x = 0; x < w; ++x) {
        const float* q = p + std::size_t(x) * std::size_t(channels);
        const float alpha = has_alpha ? clamp01(q[channels - 1]) : 1.0f;
        rows.red[std::size_t(x)] = clamp01(q[0]) * alpha;
        rows.green[std::size_t(x)] = clamp01(q[grey ? 0 : 1]) * alpha;
        rows.blue[std::size_t(x)] = clamp01(q[grey ? 0 : 2]) * alpha;
    }
}

SUNLAPSE_PDIFF_HOT void decode_row(float* values, int width, const GammaDecoder& decode) {
    const float* table = decode.table.data();
    const float gamma = decode.gamma;
#pragma omp simd
    for (int x = 0; x < width; ++x) {
        const float v = values[x];
        const int k = int(v * 255.0f + 0.5f);  // v is in [0, 1], so k is too
        const float from_table = table[k];
        const float computed = detail::pow_inline(v, gamma);
        values[x] = float(k) / 255.0f == v ? from_table : computed;
    }
}

// Adobe RGB (1998) D65 linear RGB -> Y (times white luminance) and CIE a*, b*
// with RGB (1, 1, 1) as the white point.
SUNLAPSE_PDIFF_HOT void colour_row(const RowBuffers& rows, int width, float luminance_cd_m2,
                                   float* luminance, float* chroma_a, float* chroma_b) {
    const float* r = rows.red.data();
    const float* g = rows.green.data();
    const float* b = rows.blue.data();
#pragma omp simd
    for (int x = 0; x < width; ++x)
        luminance[x] = (r[x] * kRgbToXyz[1][0] + g[x] * kRgbToXyz[1][1] + b[x] * kRgbToXyz[1][2]) *
                       luminance_cd_m2;
    if (chroma_a == nullptr) return;
    const float white[3] = {kRgbToXyz[0][0] + kRgbToXyz[0][1] + kRgbToXyz[0][2],
                            kRgbToXyz[1][0] + kRgbToXyz[1][1] + kRgbToXyz[1][2],
                            kRgbToXyz[2][0] + kRgbToXyz[2][1] + kRgbToXyz[2][2]};
    const float epsilon = 216.0f / 24389.0f;
    const float kappa = 24389.0f / 27.0f;
    // f(t) of CIE L*a*b*: cube root above (6/29)^3, the linear toe below.
    const auto lab_f = [epsilon, kappa](float t) {
        const float cube_root = detail::pow_inline(t, 1.0f / 3.0f);
        const float toe = (kappa * t + 16.0f) / 116.0f;
        return t > epsilon ? cube_root : toe;
    };
#pragma omp simd
    for (int x = 0; x < width; ++x) {
        const float fx = lab_f(
            (r[x] * kRgbToXyz[0][0] + g[x] * kRgbToXyz[0][1] + b[x] * kRgbToXyz[0][2]) / white[0]);
        const float fy = lab_f(
            (r[x] * kRgbToXyz[1][0] + g[x] * kRgbToXyz[1][1] + b[x] * kRgbToXyz[1][2]) / white[1]);
        const float fz = lab_f(
            (r[x] * kRgbToXyz[2][0] + g[x] * kRgbToXyz[2][1] + b[x] * kRgbToXyz[2][2]) / white[2]);
        chroma_a[x] = 500.0f * (fx - fy);
        chroma_b[x] = 200.0f * (fy - fz);
    }
}

void convert_rows(const Image& image, const GammaDecoder& decode, float luminance_cd_m2,
                  bool want_chroma, ImagePlanes& planes, int first, int end) {
    const int w = image.width;
    RowBuffers rows(w);
    for (int y = first; y < end; ++y) {
        const std::size_t row = std::size_t(y) * std::size_t(w);
        deinterleave_row(image, row, rows);
        decode_row(rows.red.data(), w, decode);
        decode_row(rows.green.data(), w, decode);
        decode_row(rows.blue.data(), w, decode);
        colour_row(rows, w, luminance_cd_m2, planes.luminance[0].data() + row,
                   want_chroma ? planes.chroma_a.data() + row : nullptr,
                   want_chroma ? planes.chroma_b.data() + row : nullptr);
    }
}

// Everything one comparison needs besides the inputs.
struct Workspace {
    ImagePlanes a, b;
    std::vector<float> scratch;
    std::vector<std::uint8_t> failed;
    std::vector<long> row_counts;
};

struct ViewingModel {
    int adaptation_level;
    std::array<float, kContrastLevels> cycles_per_degree;
    std::array<float, kContrastLevels> frequency_weight;  // csf(peak, 100) / csf(cpd_i, 100)
    float color_factor;
    bool colour_test;
};

// Per-thread row buffers for test_row: the test runs as a few simple loops
// over a row (each one easy to vectorize, all of it in L1) instead of one
// long loop body.
struct TestRowBuffers {
    std::vector<float> adaptation, csf_a, csf_b, sum_contrast, factor;
    std::vector<std::int32_t> failed;  // 32-bit like the floats: one vector width for all
    explicit TestRowBuffers(int width)
        : adaptation(std::size_t(width)),
          csf_a(adaptation),
          csf_b(adaptation),
          sum_contrast(adaptation),
          factor(adaptation),
          failed(std::size_t(width)) {}
};

// Adaptation luminance (mean of the two images at the adaptation level) and
// the CSF's A(L), B(L) for each pixel of a row.
SUNLAPSE_PDIFF_HOT void adaptation_row(const float* __restrict adapt_a,
                                       const float* __restrict adapt_b, int width,
                                       TestRowBuffers& buffers) {
    float* __restrict adaptation = buffers.adaptation.data();
    float* __restrict csf_a = buffers.csf_a.data();
    float* __restrict csf_b = buffers.csf_b.data();
    float* __restrict sum_contrast = buffers.sum_contrast.data();
    float* __restrict factor = buffers.factor.data();
#pragma omp simd
    for (int x = 0; x < width; ++x) {
        const float l = detail::max_inline(0.5f * (adapt_a[x] + adapt_b[x]), 1e-5f);
        adaptation[x] = l;
        csf_a[x] = detail::csf_a(l);
        csf_b[x] = detail::csf_b(l);
        sum_contrast[x] = 0.0f;
        factor[x] = 0.0f;
    }
}

// One band's share of the elevation factor: its contrast (the larger of the
// two images' band-pass magnitudes over the larger local mean two levels
// down), weighted by frequency and by masking.
SUNLAPSE_PDIFF_HOT void band_row(const float* __restrict a0, const float* __restrict a1,
                                 const float* __restrict a2, const float* __restrict b0,
                                 const float* __restrict b1, const float* __restrict b2,
                                 float cycles_per_degree, float weight, int width,
                                 TestRowBuffers& buffers) {
    const float* __restrict csf_a = buffers.csf_a.data();
    const float* __restrict csf_b = buffers.csf_b.data();
    float* __restrict sum_contrast = buffers.sum_contrast.data();
    float* __restrict factor = buffers.factor.data();
#pragma omp simd
    for (int x = 0; x < width; ++x) {
        const float band = detail::max_inline(std::fabs(a0[x] - a1[x]), std::fabs(b0[x] - b1[x]));
        const float mean =
            detail::max_inline(detail::max_inline(std::fabs(a2[x]), std::fabs(b2[x])), 1e-5f);
        const float contrast = band / mean;
        const float sensitivity = detail::csf_inline(cycles_per_degree, csf_a[x], csf_b[x]);
        factor[x] += contrast * weight * detail::masking_inline(contrast * sensitivity);
        sum_contrast[x] += contrast;
    }
}

// The verdict per pixel: the luminance step against the threshold elevated by
// the factor, and (where cones see colour) the a*b* distance.
SUNLAPSE_PDIFF_HOT void verdict_row(const float* __restrict a0, const float* __restrict b0,
                                    const float* __restrict chroma_aa,
                                    const float* __restrict chroma_ab,
                                    const float* __restrict chroma_ba,
                                    const float* __restrict chroma_bb, float color_factor,
                                    int width, TestRowBuffers& buffers) {
    const float* __restrict adaptation = buffers.adaptation.data();
    const float* __restrict sum_contrast = buffers.sum_contrast.data();
    const float* __restrict factor_sum = buffers.factor.data();
    std::int32_t* __restrict failed = buffers.failed.data();
#pragma omp simd
    for (int x = 0; x < width; ++x) {
        float factor = factor_sum[x] / detail::max_inline(sum_contrast[x], 1e-5f);
        factor = detail::min_inline(detail::max_inline(factor, 1.0f), 10.0f);
        const float delta = std::fabs(a0[x] - b0[x]);
        const bool luminance_fail = delta > factor * detail::tvi_inline(adaptation[x]);
        // Colour is not seen where rods dominate, below 10 cd/m²; without the
        // colour test the scale is 0 and the product never exceeds factor >= 1.
        const float scale = adaptation[x] < 10.0f ? 0.0f : color_factor;
        const float da = chroma_aa[x] - chroma_ba[x];
        const float db = chroma_ab[x] - chroma_bb[x];
        const bool colour_fail = (da * da + db * db) * scale > factor;
        failed[x] = std::int32_t(luminance_fail | colour_fail);  // no short circuit: no branch
    }
}

// The per-pixel test over one row: failed[x] = 1 where the viewer would see
// the change. Returns the row's count.
long test_row(const ImagePlanes& pa, const ImagePlanes& pb, const ViewingModel& model,
              std::size_t row, int width, TestRowBuffers& buffers, std::uint8_t* failed) {
    const auto a = [&](int k) { return pa.luminance[std::size_t(k)].data() + row; };
    const auto b = [&](int k) { return pb.luminance[std::size_t(k)].data() + row; };
    adaptation_row(a(model.adaptation_level), b(model.adaptation_level), width, buffers);
    for (int i = 0; i < kContrastLevels; ++i)
        band_row(a(i), a(i + 1), a(i + 2), b(i), b(i + 1), b(i + 2),
                 model.cycles_per_degree[std::size_t(i)], model.frequency_weight[std::size_t(i)],
                 width, buffers);
    // Without the colour test the chroma planes are empty: read level 0 with
    // a colour factor of 0 instead.
    const bool colour = model.colour_test;
    verdict_row(a(0), b(0), colour ? pa.chroma_a.data() + row : a(0),
                colour ? pa.chroma_b.data() + row : a(0), colour ? pb.chroma_a.data() + row : a(0),
                colour ? pb.chroma_b.data() + row : a(0), colour ? model.color_factor : 0.0f, width,
                buffers);
    long count = 0;
    for (int x = 0; x < width; ++x) {
        failed[x] = std::uint8_t(buffers.failed[std::size_t(x)]);
        count += buffers.failed[std::size_t(x)];
    }
    return count;
}

}  // namespace

void validate(const PdiffOptions& o) {
    if (!(o.fov_degrees > 0.0 && o.fov_degrees < 180.0))
        throw Error("perceptual diff: field of view " + format_number(o.fov_degrees) +
                    " degrees is outside (0, 180)");
    if (!(o.gamma > 0.0) || std::isinf(o.gamma))
        throw Error("perceptual diff: gamma " + format_number(o.gamma) + " must be greater than 0");
    if (!(o.luminance_cd_m2 > 0.0) || std::isinf(o.luminance_cd_m2))
        throw Error("perceptual diff: white luminance " + format_number(o.luminance_cd_m2) +
                    " cd/m2 must be greater than 0");
    if (o.threshold_pixels < 0)
        throw Error("perceptual diff: threshold " + std::to_string(o.threshold_pixels) +
                    " pixels is negative");
    if (!(o.color_factor >= 0.0) || std::isinf(o.color_factor))
        throw Error("perceptual diff: colour factor " + format_number(o.color_factor) +
                    " must be 0 or more");
}

PdiffResult perceptual_diff(const Image& a, const Image& b, const PdiffOptions& options) {
    validate(options);
    if (!a.same_size(b))
        throw Error("perceptual diff: the images differ in size: " + size_text(a) + " and " +
                    size_text(b));
    if (a.width <= 0 || a.height <= 0) throw Error("perceptual diff: the images are empty");
    assert(a.channels >= 1 && a.channels <= 4 && b.channels >= 1 && b.channels <= 4 &&
           "perceptual_diff: images need 1 to 4 channels");
    assert(a.pixels.size() == a.pixel_count() * std::size_t(a.channels) &&
           b.pixels.size() == b.pixel_count() * std::size_t(b.channels) &&
           "perceptual_diff: pixel buffer does not match the size");

    const int w = a.width, h = a.height;
    const std::size_t n = a.pixel_count();
    PdiffResult result;
    result.pixels = long(n);
    if (identical(a, b)) {
        if (options.want_failure_map) result.failure_map.assign(n, 0);
        return result;
    }

    ViewingModel model{};
    const float ppd = pixels_per_degree(w, options.fov_degrees);
    model.adaptation_level = adaptation_level(field_width_degrees(options.fov_degrees));
    const float peak_sensitivity = csf(3.248f, 100.0f);
    float cpd = 0.5f * ppd;  // the finest band: Nyquist
    for (int i = 0; i < kContrastLevels; ++i, cpd *= 0.5f) {
        model.cycles_per_degree[std::size_t(i)] = cpd;
        model.frequency_weight[std::size_t(i)] = peak_sensitivity / csf(cpd, 100.0f);
    }
    model.color_factor = float(options.color_factor);
    model.colour_test = !options.luminance_only && options.color_factor > 0.0;

    const int threads = worker_count();
    const GammaDecoder decode(float(options.gamma));
    // The planes are kept per calling thread for the next call: the importer
    // judges many frames of one size, and fresh pages cost more than the blur.
    thread_local Workspace workspace;
    Workspace& ws = workspace;
    for (ImagePlanes* p : {&ws.a, &ws.b}) {
        for (auto& level : p->luminance) level.resize(n);
        p->chroma_a.resize(model.colour_test ? n : 0);
        p->chroma_b.resize(model.colour_test ? n : 0);
    }
    ws.scratch.resize(n);
    ws.failed.resize(n);
    ws.row_counts.assign(std::size_t(h), 0);

    const float luminance = float(options.luminance_cd_m2);
    parallel_rows(h, threads, [&](int first, int end) {
        convert_rows(a, decode, luminance, model.colour_test, ws.a, first, end);
        convert_rows(b, decode, luminance, model.colour_test, ws.b, first, end);
    });
    for (ImagePlanes* p : {&ws.a, &ws.b})
        for (std::size_t k = 1; k < std::size_t(kPyramidLevels); ++k)
            blur_parallel(p->luminance[k - 1].data(), p->luminance[k].data(), ws.scratch.data(), w,
                          h, threads);

    parallel_rows(h, threads, [&](int first, int end) {
        TestRowBuffers buffers(w);
        for (int y = first; y < end; ++y) {
            const std::size_t row = std::size_t(y) * std::size_t(w);
            ws.row_counts[std::size_t(y)] =
                test_row(ws.a, ws.b, model, row, w, buffers, ws.failed.data() + row);
        }
    });
    for (long c : ws.row_counts) result.pixels_failed += c;
    result.pass = result.pixels_failed < options.threshold_pixels;
    if (options.want_failure_map) result.failure_map = ws.failed;
    return result;
}

}  // namespace sunlapse
