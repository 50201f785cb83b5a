#include "sunlapse/composite_judge.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sunlapse/tonemap.h"

namespace sunlapse {

CompositeJudge::CompositeJudge(const Bake& bake, const std::vector<Image>& reference,
                               const std::vector<bool>& usable, const JudgeOptions& options)
    : bake_(&bake), reference_(&reference), options_(options) {
    validate(options_.metric);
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

PdiffResult CompositeJudge::judge(int t, const Image& candidate, bool want_failure_map) const {
    PdiffOptions metric = options_.metric;
    metric.want_failure_map = want_failure_map;
    return perceptual_diff(reference_display(t), display(t, candidate), metric);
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
