#include "sunlapse/composite_judge.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sunlapse/tonemap.h"

namespace sunlapse {

CompositeJudge::CompositeJudge(const Bake& bake, const std::vector<Image>& reference,
                               const std::vector<bool>& usable, const JudgeOptions& options,
                               const std::vector<Image>* noise)
    : bake_(&bake), reference_(&reference), noise_(noise), options_(options) {
    validate(options_.metric);
    if (options_.noise_probe_scale <= 0) options_.noise_probe_scale = kNoiseProbeScale;
    allowances_.assign(reference.size(), -1);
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

long CompositeJudge::noise_allowance(int t) const {
    if (!has_noise(t)) return 0;
    long& allowance = allowances_[std::size_t(t)];
    if (allowance < 0) {
        Image probed = (*reference_)[std::size_t(t)];
        const Image& noise = (*noise_)[std::size_t(t)];
        const float scale = float(options_.noise_probe_scale);
        for (std::size_t i = 0; i < probed.pixels.size(); ++i)
            probed.pixels[i] += scale * noise.pixels[i];
        allowance = perceptual_diff(reference_display(t), display(t, probed), options_.metric)
                        .pixels_failed;
    }
    return allowance;
}

PdiffResult CompositeJudge::judge(int t, const Image& candidate, bool want_failure_map) const {
    PdiffOptions metric = options_.metric;
    metric.want_failure_map = want_failure_map;
    PdiffResult result = perceptual_diff(reference_display(t), display(t, candidate), metric);
    if (has_noise(t) && result.pixels_failed > 0) {
        result.pixels_failed = std::max(0L, result.pixels_failed - noise_allowance(t));
        result.pass = result.pixels_failed < metric.threshold_pixels;
    }
    return result;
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
