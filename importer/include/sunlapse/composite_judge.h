// How the importer decides "a viewer could not tell": the perceptual metric
// (pdiff.h) applied to what a viewer sees, never to raw indirect light.
//
//   composite_t(I) = direct_t + s(t) * sky + max(0, I)      linear RGB
//   display_t(I)   = display_from_linear(composite_t(I), exposure)
//
// with ONE exposure for the whole day: the smallest of the per-frame
// auto_exposure() values of the reference composites over the usable frames,
// i.e. the exposure that keeps the day's brightest frame unclipped (a viewer
// watching the whole day with a fixed exposure; dim frames then look dim and
// the metric, which adapts to luminance, is correspondingly less strict there).
// A candidate passes when at most max_failing_pixels pixels fail.
#pragma once

#include <vector>

#include "sunlapse/bake_reader.h"
#include "sunlapse/pdiff.h"

namespace sunlapse {

struct JudgeOptions {
    PdiffOptions metric;          // viewing conditions (Yee's defaults)
    long max_failing_pixels = 0;  // PASS when pixels_failed <= this
    double exposure_percentile = 0.95;
};

class CompositeJudge {
  public:
    // `reference` holds each frame's reference indirect image (the bake's, or
    // its denoised version); usable[t] says which frames exist and have sun.
    CompositeJudge(const Bake& bake, const std::vector<Image>& reference,
                   const std::vector<bool>& usable, const JudgeOptions& options);

    float exposure() const { return exposure_; }
    long max_failing_pixels() const { return options_.max_failing_pixels; }

    // The viewer's image of frame t lit with indirect light `indirect`.
    Image display(int t, const Image& indirect) const;
    // The viewer's image of frame t with its reference indirect light.
    Image reference_display(int t) const { return display(t, (*reference_)[t]); }

    // Candidate indirect light for frame t against the reference.
    PdiffResult judge(int t, const Image& candidate, bool want_failure_map = false) const;
    bool passes(const PdiffResult& result) const {
        return result.pixels_failed <= options_.max_failing_pixels;
    }

    // PSNR in dB of display images a against b (peak 1); +inf when equal.
    static double psnr_db(const Image& a, const Image& b);

    // The linear composite of frame t (direct + s(t) sky + max(0, indirect)).
    Image composite(int t, const Image& indirect) const;

  private:
    const Bake* bake_;
    const std::vector<Image>* reference_;
    JudgeOptions options_;
    float exposure_ = 1.0f;
};

}  // namespace sunlapse
