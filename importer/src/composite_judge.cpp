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

JudgeOptions resolved(JudgeOptions options) {
    if (options.noise_band_sigmas <= 0) options.noise_band_sigmas = kNoiseBandSigmas;
    options.metric.threshold_pixels = options.max_failing_pixels + 1;
    return options;
}

Image composite(const JudgedFrame& frame, const Image& indirect) {
    Image out = *frame.direct;
    const float s = float(frame.sky_scale);
    for (std::size_t i = 0; i < out.pixels.size(); ++i)
        out.pixels[i] += s * frame.sky->pixels[i] + std::max(0.0f, indirect.pixels[i]);
    return out;
}

Image judged_candidate(const JudgedFrame& frame, const Image& candidate) {
    if (!frame.band) return candidate;
    const Image& band = *frame.band;
    const Image& source = *frame.reference;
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

PdiffResult judge_frame(const JudgedFrame& frame, const Image& candidate, float exposure,
                        const JudgeOptions& options, bool want_failure_map) {
    PdiffOptions metric = options.metric;
    metric.want_failure_map = want_failure_map;
    JudgedFrame lit = frame;
    if (frame.candidate_sky) lit.sky = frame.candidate_sky;
    return perceptual_diff(
        display_from_linear(composite(frame, *frame.reference), exposure),
        display_from_linear(composite(lit, judged_candidate(frame, candidate)), exposure), metric);
}

Image interpolated_indirect(const Image& first, const Image& last, double alpha) {
    Image out(first.width, first.height, 3);
    const float wa = float(1.0 - alpha), wb = float(alpha);
    for (std::size_t i = 0; i < out.pixels.size(); ++i)
        out.pixels[i] = wa * first.pixels[i] + wb * last.pixels[i];
    return out;
}

float day_exposure(const std::vector<JudgedFrame>& frames, const JudgeOptions& options) {
    float lowest = std::numeric_limits<float>::infinity();
    for (const JudgedFrame& frame : frames)
        lowest = std::min(
            lowest, auto_exposure(composite(frame, *frame.reference), options.exposure_percentile));
    return std::isfinite(lowest) ? lowest : 1.0f;
}

CompositeJudge::CompositeJudge(const Bake& bake, const std::vector<Image>& reference,
                               const std::vector<bool>& usable, const JudgeOptions& options,
                               const std::vector<Image>* noise)
    : bake_(&bake), reference_(&reference), noise_(noise), options_(options) {
    validate(options_.metric);
    options_ = resolved(options_);
    bands_.resize(reference.size());
    std::vector<JudgedFrame> usable_frames;
    for (int t = 0; t < int(usable.size()); ++t)
        if (usable[t]) usable_frames.push_back(frame(t));
    exposure_ = day_exposure(usable_frames, options_);
}

JudgedFrame CompositeJudge::frame(int t) const {
    JudgedFrame f;
    f.direct = &bake_->direct[std::size_t(t)];
    f.sky = &bake_->sky;
    f.sky_scale = bake_->manifest.frames[std::size_t(t)].sky_scale;
    f.reference = &(*reference_)[std::size_t(t)];
    return f;
}

Image CompositeJudge::composite(int t, const Image& indirect) const {
    return sunlapse::composite(frame(t), indirect);
}

Image CompositeJudge::display(int t, const Image& indirect) const {
    return display_from_linear(composite(t, indirect), exposure_);
}

bool CompositeJudge::has_noise(int t) const {
    return noise_ && std::size_t(t) < noise_->size() && !(*noise_)[std::size_t(t)].pixels.empty();
}

JudgedFrame CompositeJudge::frame_with_band(int t) const {
    JudgedFrame f = frame(t);
    if (has_noise(t)) {
        Image& band = bands_[std::size_t(t)];
        if (band.pixels.empty())
            band = noise_band((*noise_)[std::size_t(t)], options_.noise_band_sigmas);
        f.band = &band;
    }
    return f;
}

Image CompositeJudge::judged_candidate(int t, const Image& candidate) const {
    return sunlapse::judged_candidate(frame_with_band(t), candidate);
}

PdiffResult CompositeJudge::judge(int t, const Image& candidate, bool want_failure_map,
                                  const Image* candidate_sky) const {
    JudgedFrame f = frame_with_band(t);
    f.candidate_sky = candidate_sky;
    return judge_frame(f, candidate, exposure_, options_, want_failure_map);
}

PdiffResult CompositeJudge::judge_against(int t, const Image& reference, const Image& candidate,
                                          bool want_failure_map, const Image* candidate_sky) const {
    JudgedFrame f = frame(t);
    f.reference = &reference;
    f.candidate_sky = candidate_sky;
    return judge_frame(f, candidate, exposure_, options_, want_failure_map);
}

PdiffResult CompositeJudge::judge_unrendered(const Image& direct, double sky_scale,
                                             const Image& reference, const Image& candidate,
                                             bool want_failure_map) const {
    JudgedFrame f;
    f.direct = &direct;
    f.sky = &bake_->sky;
    f.sky_scale = sky_scale;
    f.reference = &reference;
    return judge_frame(f, candidate, exposure_, options_, want_failure_map);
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
