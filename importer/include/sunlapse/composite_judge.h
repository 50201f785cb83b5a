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
// a good reconstruction R ~ truth differs from I by about -e. What may count
// against R is only the part of R - I that noise cannot explain. The residual
// is blurred (pdiff's 5-tap kernel, 2 px: indirect light is smooth, noise is
// not) and shrunk toward zero, per pixel and channel, by a noise band of
// kNoiseBandSigmas standard deviations of the blurred noise there (from the
// frame's noise image: local rms over 5 x 5, times the kernel's noise gain).
// The metric then compares display_t(I) with display_t(I + shrunk residual):
// both carry the source's own noise, so only the unexplained change differs.
// Measured alternatives (docs/import.md "Noise"): a per-pixel mask of where
// I + n fails, and a count allowance, both fail a 30 % dimming or pass noise.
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
    double noise_band_sigmas = 0;  // 0: kNoiseBandSigmas
};

// The noise band's half width in standard deviations of the blurred noise.
// A residual that is noise alone has, blurred, a standard deviation of
// sigma_b = 0.29 sigma (the kernel's gain) for the source's noise, up to
// 1.22 sigma_b for an interpolated frame (its ends' noise too, at an
// interval's middle); 4 sigma_b then leaves a Gaussian tail of ~1e-3 per
// value, which exceeds the band by a fraction of sigma_b, far below
// visibility. Real errors of more than ~1.2 sigma (4 x 0.29) still show.
inline constexpr double kNoiseBandSigmas = 4.0;

// The noise band of a noise image (composite_judge.cpp): per pixel and
// channel, sigmas x kernel gain x rms of `noise` over the 5 x 5 around it.
Image noise_band(const Image& noise, double sigmas);

class CompositeJudge {
  public:
    // `reference` holds each frame's reference indirect image (the bake's, or
    // its denoised version); usable[t] says which frames exist and have sun.
    // `noise`, when given, holds per frame the frame's noise image (empty:
    // none, that frame is judged as it is). It must outlive the judge.
    CompositeJudge(const Bake& bake, const std::vector<Image>& reference,
                   const std::vector<bool>& usable, const JudgeOptions& options,
                   const std::vector<Image>* noise = nullptr);

    float exposure() const { return exposure_; }
    long max_failing_pixels() const { return options_.max_failing_pixels; }

    // The viewer's image of frame t lit with indirect light `indirect`.
    Image display(int t, const Image& indirect) const;
    // The viewer's image of frame t with its reference indirect light.
    Image reference_display(int t) const { return display(t, (*reference_)[t]); }

    // Candidate indirect light for frame t against the reference; with a
    // noise image for t, only the part of candidate - reference beyond the
    // frame's noise band (above) is judged.
    PdiffResult judge(int t, const Image& candidate, bool want_failure_map = false) const;

    // Whether frame t has a noise image (and so a noise band).
    bool has_noise(int t) const;
    // What judge() shows the metric for frame t: the candidate itself, or
    // with a noise image the reference plus the residual beyond the band.
    Image judged_candidate(int t, const Image& candidate) const;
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
    // Noise bands, filled on first use (the importer judges from one thread).
    mutable std::vector<Image> bands_;
};

}  // namespace sunlapse
