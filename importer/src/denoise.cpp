#include "sunlapse/denoise.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "sunlapse/error.h"

namespace sunlapse {

namespace {

// The window over which n^2 is averaged into a variance: one n^2 is a
// one-sample (chi-square, 1 dof) estimate; 25 of them have a relative
// standard deviation of sqrt(2 / 25) = 0.28 per channel, the judge's noise
// band uses the same 5 x 5 (composite_judge.h), and a wider window smears
// the variance across the edges where it changes.
constexpr int kVarianceRadius = 2;
// Keeps d finite where both pixels have no noise at all (n = 0): any
// difference then gives a weight of exp(-huge) = 0, so noise-free input
// comes back as it was. Far below any float difference of light values.
constexpr float kEpsilon = 1e-20f;

struct Rows {
    int first, end;  // [first, end)
};

// The bands of rows that neighbours and patches may not leave.
std::vector<Rows> bands_of(int height, int tile_height) {
    std::vector<Rows> bands;
    const int step = tile_height > 0 ? tile_height : height;
    for (int y = 0; y < height; y += step) bands.push_back({y, std::min(height, y + step)});
    return bands;
}

// Mean over the (2r+1)^2 window around each value inside `rows` of a W x H
// map of `stride` interleaved values (the window is clipped to the image and
// the band; the mean is over what remains). In place, separable.
void box_mean(std::vector<float>& map, int width, Rows rows, int x_first, int x_end, int stride,
              int r, std::vector<float>& scratch) {
    const int w = x_end - x_first;
    const int h = rows.end - rows.first;
    if (w <= 0 || h <= 0 || r <= 0) return;
    scratch.resize(std::size_t(w) * std::size_t(h) * std::size_t(stride));
    auto m = [&](int x, int y, int c) -> float& {
        return map[(std::size_t(y) * width + x) * stride + c];
    };
    auto s = [&](int x, int y, int c) -> float& {
        return scratch[(std::size_t(y - rows.first) * w + (x - x_first)) * stride + c];
    };
    // Running sums in double: a window slides over ~200 values whose sizes
    // differ by many orders (a patch over an edge), and float would drift.
    for (int y = rows.first; y < rows.end; ++y)
        for (int c = 0; c < stride; ++c) {
            double sum = 0;
            int lo = x_first, hi = x_first;  // window [lo, hi)
            for (int x = x_first; x < x_end; ++x) {
                const int want_lo = std::max(x_first, x - r), want_hi = std::min(x_end, x + r + 1);
                for (; hi < want_hi; ++hi) sum += m(hi, y, c);
                for (; lo < want_lo; ++lo) sum -= m(lo, y, c);
                s(x, y, c) = float(sum / double(hi - lo));
            }
        }
    for (int x = x_first; x < x_end; ++x)
        for (int c = 0; c < stride; ++c) {
            double sum = 0;
            int lo = rows.first, hi = rows.first;
            for (int y = rows.first; y < rows.end; ++y) {
                const int want_lo = std::max(rows.first, y - r);
                const int want_hi = std::min(rows.end, y + r + 1);
                for (; hi < want_hi; ++hi) sum += s(x, hi, c);
                for (; lo < want_lo; ++lo) sum -= s(x, lo, c);
                m(x, y, c) = float(sum / double(hi - lo));
            }
        }
}

// The weighted sums of one thread's share of the neighbour offsets.
struct Accumulator {
    std::vector<float> sum_a, sum_b;                     // sum of w_B A(q), w_A B(q), per value
    std::vector<float> weight_a, weight_b;               // sum of w_B, w_A, per pixel
    std::vector<float> distance_a, distance_b, scratch;  // per offset, per pixel
    // Regions only: 1 where p and q share a region (not 0), the patch means
    // and the row sums they are built from.
    std::vector<float> same, patch_a, patch_b, rows_a, rows_b, rows_same;

    explicit Accumulator(std::size_t values, std::size_t pixels)
        : sum_a(values, 0.0f),
          sum_b(values, 0.0f),
          weight_a(pixels, 0.0f),
          weight_b(pixels, 0.0f),
          distance_a(pixels, 0.0f),
          distance_b(pixels, 0.0f) {}
};

// One feature as the pair loop reads it.
struct FeatureView {
    const float* values;
    int channels;
    float inv_two_sigma2;  // 1 / (2 sigma^2)
};

struct Buffers {
    int width, height, channels;
    std::vector<float> a, b, variance;  // interleaved like the images
    std::vector<FeatureView> features;
    const std::uint32_t* regions = nullptr;  // null: one region, no id 0
    // Regions only: 1 where every pixel of the patch window (clipped to the
    // image and the band) is in the pixel's own region, so the separable
    // patch sums see that region alone.
    std::vector<std::uint8_t> pure;
};

// The patch means D(p, q) for pairs that share a region, from the per-pixel
// distances d times `same` (p + o and q + o in one region): the separable sums
// over the window for a pure p (its whole window is its region, so d * same
// there is exactly "both in p's region"), a direct masked sum elsewhere. Sums
// are over each pixel's own window in a fixed order, never running sums that
// carry other regions' values in their rounding, so the result is bit for bit
// a function of p's region.
void region_patch_mean(const Buffers& f, Rows rows, int x_first, int x_end, int dx, int dy, int r,
                       const std::vector<float>& distance, std::vector<float>& row_sum,
                       std::vector<float>& patch, Accumulator& acc) {
    const int W = f.width;
    const std::uint32_t* id = f.regions;
    row_sum.resize(distance.size());
    acc.rows_same.resize(distance.size());
    for (int y = rows.first; y < rows.end; ++y)
        for (int x = x_first; x < x_end; ++x) {
            double sum = 0, count = 0;
            for (int xx = std::max(x_first, x - r); xx < std::min(x_end, x + r + 1); ++xx) {
                const std::size_t i = std::size_t(y) * W + xx;
                sum += double(distance[i]) * acc.same[i];
                count += acc.same[i];
            }
            row_sum[std::size_t(y) * W + x] = float(sum);
            acc.rows_same[std::size_t(y) * W + x] = float(count);
        }
    for (int y = rows.first; y < rows.end; ++y)
        for (int x = x_first; x < x_end; ++x) {
            const std::size_t p = std::size_t(y) * W + x;
            if (acc.same[p] == 0.0f) continue;
            double sum = 0, count = 0;
            const int y_lo = std::max(rows.first, y - r), y_hi = std::min(rows.end, y + r + 1);
            if (f.pure[p]) {
                for (int yy = y_lo; yy < y_hi; ++yy) {
                    sum += row_sum[std::size_t(yy) * W + x];
                    count += acc.rows_same[std::size_t(yy) * W + x];
                }
            } else {
                const std::uint32_t own = id[p];
                for (int yy = y_lo; yy < y_hi; ++yy)
                    for (int xx = std::max(x_first, x - r); xx < std::min(x_end, x + r + 1); ++xx) {
                        const std::size_t i = std::size_t(yy) * W + xx;
                        const std::size_t j = std::size_t(yy + dy) * W + (xx + dx);
                        if (id[i] != own || id[j] != own) continue;
                        sum += distance[i];
                        count += 1;
                    }
            }
            patch[p] = float(sum / count);  // p itself counts: count >= 1
        }
}

// Weights below this are left out (exp(-20) = 2e-9 of the pixel's own).
constexpr float kMaxDistance = 20.0f;

// Adds the pairs (p, p + (dx, dy)) to `acc`, band by band, in both
// directions: the distance is symmetric, so q's weight for p is p's for q and
// half of the search window covers all of it.
void add_offset(const Buffers& f, const std::vector<Rows>& bands, int dx, int dy,
                const DenoiseOptions& options, Accumulator& acc) {
    const int W = f.width, C = f.channels;
    const float k2 = float(options.strength * options.strength);
    const float inv_c = 1.0f / float(C);
    const int x_first = std::max(0, -dx), x_end = std::min(W, W - dx);
    for (const Rows& band : bands) {
        // Pixels whose neighbour at (dx, dy) lies in the image and the same band.
        const Rows rows{std::max(band.first, band.first - dy), std::min(band.end, band.end - dy)};
        if (x_first >= x_end || rows.first >= rows.end) continue;
        for (int y = rows.first; y < rows.end; ++y)
            for (int x = x_first; x < x_end; ++x) {
                const std::size_t p = std::size_t(y) * W + x;
                const std::size_t q = std::size_t(y + dy) * W + (x + dx);
                float da = 0, db = 0;
                for (int c = 0; c < C; ++c) {
                    // Two equal values differ by v(p) + v(q) in the mean square:
                    // cancelled exactly. Rousselle et al. 2012 cancel
                    // v(p) + min(v(p), v(q)) instead; on the demo day that
                    // let bright noisy pixels take dark neighbours but not the
                    // reverse and darkened the frame by 5 % (docs/import.md).
                    const float vp = f.variance[p * C + c], vq = f.variance[q * C + c];
                    const float norm = 1.0f / (kEpsilon + k2 * (vp + vq));
                    const float ea = f.a[p * C + c] - f.a[q * C + c];
                    const float eb = f.b[p * C + c] - f.b[q * C + c];
                    da += (ea * ea - (vp + vq)) * norm;
                    db += (eb * eb - (vp + vq)) * norm;
                }
                acc.distance_a[p] = da * inv_c;
                acc.distance_b[p] = db * inv_c;
            }
        const std::vector<float>* patch_a = &acc.distance_a;
        const std::vector<float>* patch_b = &acc.distance_b;
        if (f.regions) {
            acc.same.assign(acc.distance_a.size(), 0.0f);
            for (int y = rows.first; y < rows.end; ++y)
                for (int x = x_first; x < x_end; ++x) {
                    const std::size_t p = std::size_t(y) * W + x;
                    const std::size_t q = std::size_t(y + dy) * W + (x + dx);
                    acc.same[p] = f.regions[p] != 0 && f.regions[p] == f.regions[q] ? 1.0f : 0.0f;
                }
            acc.patch_a.resize(acc.distance_a.size());
            acc.patch_b.resize(acc.distance_b.size());
            region_patch_mean(f, rows, x_first, x_end, dx, dy, options.patch_radius, acc.distance_a,
                              acc.rows_a, acc.patch_a, acc);
            region_patch_mean(f, rows, x_first, x_end, dx, dy, options.patch_radius, acc.distance_b,
                              acc.rows_b, acc.patch_b, acc);
            patch_a = &acc.patch_a;
            patch_b = &acc.patch_b;
        } else {
            box_mean(acc.distance_a, W, rows, x_first, x_end, 1, options.patch_radius, acc.scratch);
            box_mean(acc.distance_b, W, rows, x_first, x_end, 1, options.patch_radius, acc.scratch);
        }
        // Both pixels of the pair take each other with weight
        // exp(-max(0, D) - feature distance).
        auto add_pair = [C](std::size_t p, std::size_t q, float distance, float feature,
                            const std::vector<float>& u, std::vector<float>& weight,
                            std::vector<float>& sum) {
            const float total = std::max(0.0f, distance) + feature;
            if (total >= kMaxDistance) return;
            const float w = std::exp(-total);
            weight[p] += w;
            weight[q] += w;
            for (int c = 0; c < C; ++c) {
                sum[p * C + c] += w * u[q * C + c];
                sum[q * C + c] += w * u[p * C + c];
            }
        };
        for (int y = rows.first; y < rows.end; ++y)
            for (int x = x_first; x < x_end; ++x) {
                const std::size_t p = std::size_t(y) * W + x;
                const std::size_t q = std::size_t(y + dy) * W + (x + dx);
                if (f.regions && acc.same[p] == 0.0f) continue;
                float feature = 0;
                for (const FeatureView& g : f.features) {
                    float d2 = 0;
                    for (int c = 0; c < g.channels; ++c) {
                        const float e = g.values[p * g.channels + c] - g.values[q * g.channels + c];
                        d2 += e * e;
                    }
                    feature += d2 * g.inv_two_sigma2;
                }
                // Cross filtering: A is averaged with B's weights and B with A's.
                add_pair(p, q, (*patch_b)[p], feature, f.a, acc.weight_a, acc.sum_a);
                add_pair(p, q, (*patch_a)[p], feature, f.b, acc.weight_b, acc.sum_b);
            }
    }
}

void check_options(const DenoiseOptions& o) {
    if (o.search_radius < 0)
        throw Error("denoise: search_radius must be >= 0, got " + std::to_string(o.search_radius));
    if (o.patch_radius < 0)
        throw Error("denoise: patch_radius must be >= 0, got " + std::to_string(o.patch_radius));
    if (!(o.strength > 0) || !std::isfinite(o.strength))
        throw Error("denoise: strength must be > 0, got " + format_number(o.strength));
    if (o.tile_height < 0)
        throw Error("denoise: tile_height must be >= 0, got " + std::to_string(o.tile_height));
}

void check_guide(const DenoiseGuide& guide, const Image& frame) {
    for (std::size_t i = 0; i < guide.features.size(); ++i) {
        const DenoiseFeature& feature = guide.features[i];
        const std::string name = "denoise: guide feature " + std::to_string(i);
        if (!feature.image.same_size(frame))
            throw Error(name + " is " + size_and_channels_text(feature.image) +
                        " but the frame is " + size_and_channels_text(frame));
        const int c = feature.image.channels;
        if (c != 1 && c != 3 && c != 4)
            throw Error(name + " has " + std::to_string(c) + " channels, not 1, 3 or 4");
        if (!(feature.sigma > 0) || !std::isfinite(feature.sigma))
            throw Error(name + ": sigma must be > 0, got " + format_number(feature.sigma));
    }
    if (!guide.regions.empty() && guide.regions.size() != frame.pixel_count())
        throw Error("denoise: guide regions has " + std::to_string(guide.regions.size()) +
                    " ids but the frame has " + std::to_string(frame.pixel_count()) + " pixels (" +
                    size_text(frame) + ")");
}

// The band a row belongs to.
const Rows& band_of(const std::vector<Rows>& bands, int y) {
    for (const Rows& band : bands)
        if (y < band.end) return band;
    return bands.back();
}

// Mean of each value over the (2r+1)^2 window clipped to the image, the band
// and the pixel's own region (id 0 pixels: left as they are, never used).
std::vector<float> region_mean(const std::vector<float>& map, const std::vector<std::uint32_t>& id,
                               int width, int stride, const std::vector<Rows>& bands, int r) {
    std::vector<float> out = map;
    const int height = int(id.size() / std::size_t(width));
    for (int y = 0; y < height; ++y) {
        const Rows& band = band_of(bands, y);
        for (int x = 0; x < width; ++x) {
            const std::size_t p = std::size_t(y) * width + x;
            if (id[p] == 0) continue;
            for (int c = 0; c < stride; ++c) {
                double sum = 0;
                int count = 0;
                for (int yy = std::max(band.first, y - r); yy < std::min(band.end, y + r + 1); ++yy)
                    for (int xx = std::max(0, x - r); xx < std::min(width, x + r + 1); ++xx) {
                        const std::size_t q = std::size_t(yy) * width + xx;
                        if (id[q] != id[p]) continue;
                        sum += map[q * stride + c];
                        ++count;
                    }
                out[p * stride + c] = float(sum / double(count));
            }
        }
    }
    return out;
}

// Buffers::pure for patches of radius r.
std::vector<std::uint8_t> pure_windows(const std::vector<std::uint32_t>& id, int width,
                                       const std::vector<Rows>& bands, int r) {
    const int height = int(id.size() / std::size_t(width));
    std::vector<std::uint8_t> pure(id.size(), 0);
    for (int y = 0; y < height; ++y) {
        const Rows& band = band_of(bands, y);
        for (int x = 0; x < width; ++x) {
            const std::size_t p = std::size_t(y) * width + x;
            bool all = id[p] != 0;
            for (int yy = std::max(band.first, y - r); all && yy < std::min(band.end, y + r + 1);
                 ++yy)
                for (int xx = std::max(0, x - r); all && xx < std::min(width, x + r + 1); ++xx)
                    all = id[std::size_t(yy) * width + xx] == id[p];
            pure[p] = all ? 1 : 0;
        }
    }
    return pure;
}

}  // namespace

DenoisedFrame denoise_frame(const Image& indirect, const Image& noise,
                            const DenoiseOptions& options) {
    return denoise_frame(indirect, noise, options, DenoiseGuide{});
}

DenoisedFrame denoise_frame(const Image& indirect, const Image& noise,
                            const DenoiseOptions& options, const DenoiseGuide& guide) {
    if (!indirect.same_size(noise) || indirect.channels != noise.channels)
        throw Error("denoise: the indirect image is " + size_and_channels_text(indirect) +
                    " but its noise image is " + size_and_channels_text(noise));
    check_options(options);
    if (options.tile_height > 0 && indirect.height % options.tile_height != 0)
        throw Error("denoise: tile_height " + std::to_string(options.tile_height) +
                    " does not divide the image height " + std::to_string(indirect.height));
    check_guide(guide, indirect);
    const int W = indirect.width, H = indirect.height, C = indirect.channels;
    const std::size_t pixels = indirect.pixel_count();
    const std::size_t values = pixels * std::size_t(C);
    if (values == 0) return {indirect, noise};

    Buffers f{W,
              H,
              C,
              std::vector<float>(values),
              std::vector<float>(values),
              std::vector<float>(values)};
    for (std::size_t i = 0; i < values; ++i) {
        f.a[i] = indirect.pixels[i] + noise.pixels[i];
        f.b[i] = indirect.pixels[i] - noise.pixels[i];
        f.variance[i] = noise.pixels[i] * noise.pixels[i];
    }
    const std::vector<Rows> bands = bands_of(H, options.tile_height);
    for (const DenoiseFeature& feature : guide.features)
        f.features.push_back({feature.image.pixels.data(), feature.image.channels,
                              float(1.0 / (2.0 * feature.sigma * feature.sigma))});
    if (!guide.regions.empty()) {
        f.regions = guide.regions.data();
        f.variance = region_mean(f.variance, guide.regions, W, C, bands, kVarianceRadius);
        f.pure = pure_windows(guide.regions, W, bands, options.patch_radius);
    } else {
        std::vector<float> scratch;
        for (const Rows& band : bands)
            box_mean(f.variance, W, band, 0, W, C, kVarianceRadius, scratch);
    }
    // E[n^2] = Var(I); each half buffer has twice that.
    for (float& v : f.variance) v *= 2.0f;

    // Half the window (the other half is the same pairs seen from q); the
    // pixel itself, with weight exp(0) = 1, starts the sums below.
    std::vector<std::pair<int, int>> offsets;
    const int r = options.search_radius;
    for (int dy = 0; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx)
            if (dy > 0 || dx > 0) offsets.emplace_back(dx, dy);
    // Threads split the offsets, each summing into its own accumulator: no
    // locks, and a small frame (tests) stays on one thread.
    const double work = double(values) * double(offsets.size());
    const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
    const int threads =
        int(std::clamp<double>(std::floor(work / 2e6), 1.0, double(std::min(hardware, 16u))));
    std::vector<Accumulator> accumulators;
    for (int t = 0; t < threads; ++t) accumulators.emplace_back(values, pixels);
    accumulators[0].sum_a = f.a;
    accumulators[0].sum_b = f.b;
    std::fill(accumulators[0].weight_a.begin(), accumulators[0].weight_a.end(), 1.0f);
    std::fill(accumulators[0].weight_b.begin(), accumulators[0].weight_b.end(), 1.0f);
    auto run = [&](int t) {
        for (std::size_t i = std::size_t(t); i < offsets.size(); i += std::size_t(threads))
            add_offset(f, bands, offsets[i].first, offsets[i].second, options, accumulators[t]);
    };
    {
        std::vector<std::jthread> workers;
        for (int t = 1; t < threads; ++t) workers.emplace_back(run, t);
        run(0);
    }
    Accumulator& total = accumulators[0];
    for (int t = 1; t < threads; ++t) {
        for (std::size_t i = 0; i < values; ++i) {
            total.sum_a[i] += accumulators[t].sum_a[i];
            total.sum_b[i] += accumulators[t].sum_b[i];
        }
        for (std::size_t i = 0; i < pixels; ++i) {
            total.weight_a[i] += accumulators[t].weight_a[i];
            total.weight_b[i] += accumulators[t].weight_b[i];
        }
    }

    DenoisedFrame out{Image(W, H, C), Image(W, H, C)};
    for (std::size_t p = 0; p < pixels; ++p)
        for (int c = 0; c < C; ++c) {
            const std::size_t i = p * C + c;
            // The pixel itself has weight 1, so no division by zero.
            const float fa = total.sum_a[i] / total.weight_a[p];
            const float fb = total.sum_b[i] / total.weight_b[p];
            out.indirect.pixels[i] = 0.5f * (fa + fb);
            out.noise.pixels[i] = 0.5f * (fa - fb);
        }
    if (f.regions)
        for (std::size_t p = 0; p < pixels; ++p)
            if (f.regions[p] == 0)
                for (int c = 0; c < C; ++c) {
                    // Outside every region: as it came, bit for bit (the
                    // sums above would give back a + b halves' rounding).
                    out.indirect.pixels[p * C + c] = indirect.pixels[p * C + c];
                    out.noise.pixels[p * C + c] = noise.pixels[p * C + c];
                }
    return out;
}

}  // namespace sunlapse
