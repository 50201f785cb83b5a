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
//
// Per-frame noise (when the bake has noise images, manifest.h): the source
// frame I = truth + e carries Monte Carlo noise e that the metric can see, and
// a good reconstruction R ~ truth differs from I by about -e. The noise image
// n has e's statistics (not its values), so each frame gets, once, a noise
// allowance: the metric's failing pixels between display_t(I) and
// display_t(I + kNoiseProbeScale n). A candidate's failing pixels count only
// beyond that allowance. Counts, not positions: e and n are independent
// draws, so the pixels where each happens to be visible differ (a per-pixel
// mask of n's failures measured useless, docs/import.md "Noise").
#pragma once

#include <cstdint>
#include <vector>

#include "sunlapse/bake_reader.h"
#include "sunlapse/pdiff.h"

namespace sunlapse {

struct JudgeOptions {
    PdiffOptions metric;          // viewing conditions (Yee's defaults)
    long max_failing_pixels = 0;  // PASS when pixels_failed <= this
    double exposure_percentile = 0.95;
    double noise_probe_scale = 0;  // 0: kNoiseProbeScale
};

// The noise probe is this many times the frame's noise image. Above 1
// because what a reconstruction is judged with carries more than the
// source's own noise: an interpolated frame also carries its ends' noise
// (rms up to sqrt(1.5) = 1.22 sigma at an interval's middle), a PCA basis
// the keyframes' leftover noise. On the synthetic day of ClosedLoopTest the
// clean signal passes at 40 of 40 frames from 1.25 on; 1.5 leaves headroom.
inline constexpr double kNoiseProbeScale = 1.5;

class CompositeJudge {
  public:
    // `reference` holds each frame's reference indirect image (the bake's, or
    // its denoised version); usable[t] says which frames exist and have sun.
    // `noise`, when given, holds per frame the frame's noise image (empty:
    // none, that frame is judged without an allowance). It must outlive the judge.
    CompositeJudge(const Bake& bake, const std::vector<Image>& reference,
                   const std::vector<bool>& usable, const JudgeOptions& options,
                   const std::vector<Image>* noise = nullptr);

    float exposure() const { return exposure_; }
    long max_failing_pixels() const { return options_.max_failing_pixels; }

    // The viewer's image of frame t lit with indirect light `indirect`.
    Image display(int t, const Image& indirect) const;
    // The viewer's image of frame t with its reference indirect light.
    Image reference_display(int t) const { return display(t, (*reference_)[t]); }

    // Candidate indirect light for frame t against the reference. With a
    // noise image for t, pixels_failed is the count beyond the frame's noise
    // allowance (pass and passes() follow it); the failure map stays the
    // metric's own.
    PdiffResult judge(int t, const Image& candidate, bool want_failure_map = false) const;

    // Whether frame t has a noise image (and so an allowance).
    bool has_noise(int t) const;
    // Frame t's noise allowance in pixels (0 without a noise image): one
    // metric call, the first time it is asked for.
    long noise_allowance(int t) const;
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
    const std::vector<Image>* noise_;
    JudgeOptions options_;
    float exposure_ = 1.0f;
    // Filled on first use (-1: not yet; the importer judges from one thread).
    mutable std::vector<long> allowances_;
};

}  // namespace sunlapse
