#include "sunlapse/composite_judge.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sunlapse/pdiff_parts.h"
#include "sunlapse/tonemap.h"

namespace sunlapse {

namespace {

// Each channel blurred by pdiff's 5-tap kernel along x, then y.
Image blurred_channels(const Image& image) {
    const std::size_t n = image.pixel_count();
    std::vector<float> plane(n), blurred(n), scratch(n);
    Image out(image.width, image.height, image.channels);
    for (int c = 0; c < image.channels; ++c) {
        for (std::size_t i = 0; i < n; ++i) plane[i] = image.pixels[i * image.channels + c];
        pdiff::blur(plane.data(), blurred.data(), scratch.data(), image.width, image.height);
        for (std::size_t i = 0; i < n; ++i) out.pixels[i * image.channels + c] = blurred[i];
    }
    return out;
}

}  // namespace

Image noise_band(const Image& noise, double sigmas) {
    // Blurring pixel-independent noise of sigma gives sigma x sqrt(sum w^2)
    // for the 2-D kernel w = k x k: the gain is sum(k^2) = 0.29.
    double gain = 0;
    for (float k : pdiff::kBlurKernel) gain += double(k) * double(k);
    const float scale = float(sigmas * gain);
    Image band(noise.width, noise.height, noise.channels, 0.0f);
    for (int y = 0; y < noise.height; ++y)
        for (int x = 0; x < noise.width; ++x)
            for (int c = 0; c < noise.channels; ++c) {
                double sum = 0;
                int count = 0;
                for (int yy = std::max(0, y - 2); yy <= std::min(noise.height - 1, y + 2); ++yy)
                    for (int xx = std::max(0, x - 2); xx <= std::min(noise.width - 1, x + 2);
                         ++xx) {
                        const double v = noise.at(xx, yy, c);
                        sum += v * v;
                        ++count;
                    }
                band.at(x, y, c) = scale * float(std::sqrt(sum / count));
            }
    return band;
}

CompositeJudge::CompositeJudge(const Bake& bake, const std::vector<Image>& reference,
                               const std::vector<bool>& usable, const JudgeOptions& options,
                               const std::vector<Image>* noise)
    : bake_(&bake), reference_(&reference), noise_(noise), options_(options) {
    validate(options_.metric);
    if (options_.noise_band_sigmas <= 0) options_.noise_band_sigmas = kNoiseBandSigmas;
    bands_.resize(reference.size());
    // PASS/FAIL is decided here (<= max_failing_pixels); the metric's own
    // threshold is set to agree so its `pass` field does too.
    options_.metric.threshold_pixels = options_.max_failing_pixels + 1;
    float lowest = std::numeric_limits<float>::infinity();
    for (int t = 0; t < int(usable.size()); ++t) {
        if (!usable[t]) continue;
        lowest = std::min(lowest,
                          auto_exposure(composite(t, reference[t]), options_.exposure_percentile));
    }
    exposure_ = std::isfinite(lowest) ? lowest : 1.0f;
}

Image CompositeJudge::composite(int t, const Image& indirect) const {
    Image out = bake_->direct[t];
    const float s = float(bake_->manifest.frames[t].sky_scale);
    for (std::size_t i = 0; i < out.pixels.size(); ++i)
        out.pixels[i] += s * bake_->sky.pixels[i] + std::max(0.0f, indirect.pixels[i]);
    return out;
}

Image CompositeJudge::display(int t, const Image& indirect) const {
    return display_from_linear(composite(t, indirect), exposure_);
}

bool CompositeJudge::has_noise(int t) const {
    return noise_ && std::size_t(t) < noise_->size() && !(*noise_)[std::size_t(t)].pixels.empty();
}

Image CompositeJudge::judged_candidate(int t, const Image& candidate) const {
    if (!has_noise(t)) return candidate;
    Image& band = bands_[std::size_t(t)];
    if (band.pixels.empty())
        band = noise_band((*noise_)[std::size_t(t)], options_.noise_band_sigmas);
    const Image& source = (*reference_)[std::size_t(t)];
    Image residual(source.width, source.height, 3);
    for (std::size_t i = 0; i < residual.pixels.size(); ++i)
        residual.pixels[i] = candidate.pixels[i] - source.pixels[i];
    residual = blurred_channels(residual);
    Image out = source;
    for (std::size_t i = 0; i < out.pixels.size(); ++i) {
        const float r = residual.pixels[i];
        const float beyond = std::max(0.0f, std::abs(r) - band.pixels[i]);
        out.pixels[i] += r < 0 ? -beyond : beyond;
    }
    return out;
}

PdiffResult CompositeJudge::judge(int t, const Image& candidate, bool want_failure_map) const {
    PdiffOptions metric = options_.metric;
    metric.want_failure_map = want_failure_map;
    return perceptual_diff(reference_display(t), display(t, judged_candidate(t, candidate)),
                           metric);
}

double CompositeJudge::psnr_db(const Image& a, const Image& b) {
    double sum = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) {
        const double d = double(a.pixels[i]) - double(b.pixels[i]);
        sum += d * d;
    }
    if (sum == 0 || a.pixels.empty()) return std::numeric_limits<double>::infinity();
    return 10.0 * std::log10(double(a.pixels.size()) / sum);
}

}  // namespace sunlapse
