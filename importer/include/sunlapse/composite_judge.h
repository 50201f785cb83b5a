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

// The options as judged: the noise band's default filled in, and the
// metric's own threshold set to agree with max_failing_pixels (so its `pass`
// field says what passes() does).
JudgeOptions resolved(JudgeOptions options);

// One frame as the judge sees it, without a whole Bake (`bake --adaptive`
// judges frames as they are rendered): the light that is not indirect, the
// reference indirect light, and the noise band of its noise image if any.
// CompositeJudge judges each frame through these functions, so both judge alike.
struct JudgedFrame {
    const Image* direct = nullptr;     // linear RGB
    const Image* sky = nullptr;        // sky at scale 1
    double sky_scale = 0;              // s(t)
    const Image* reference = nullptr;  // the frame's reference indirect light
    const Image* band = nullptr;       // noise_band() of its noise image; null: none
    // The sky the CANDIDATE is lit with (a pack's sky as stored, judged with
    // its indirect light); null: `sky`, the reference's.
    const Image* candidate_sky = nullptr;
};

// direct + s(t) sky + max(0, indirect), linear RGB.
Image composite(const JudgedFrame& frame, const Image& indirect);
// What the metric is shown for `candidate`: the candidate itself, or with a
// band the reference plus the blurred residual beyond the band.
Image judged_candidate(const JudgedFrame& frame, const Image& candidate);
// The metric on display images at `exposure`; `options` as resolved().
PdiffResult judge_frame(const JudgedFrame& frame, const Image& candidate, float exposure,
                        const JudgeOptions& options, bool want_failure_map = false);
// The linear interpolation of two frames' indirect light, (1 - alpha) first +
// alpha last, in float weights as the importer's keyframe test forms it
// (alpha: the minute's fraction of the way from first to last).
Image interpolated_indirect(const Image& first, const Image& last, double alpha);

// The day's ONE exposure (above): the smallest auto_exposure() at
// options.exposure_percentile of the frames' reference composites; 1 when
// there are none.
float day_exposure(const std::vector<JudgedFrame>& frames, const JudgeOptions& options);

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
    // `candidate_sky` (null: the bake's) lights the candidate's composite only.
    PdiffResult judge(int t, const Image& candidate, bool want_failure_map = false,
                      const Image* candidate_sky = nullptr) const;

    // Frame t's candidate judged against `reference` in place of the frame's
    // own reference indirect light, with NO noise band: the same direct light,
    // sky, exposure, metric and max_failing_pixels. For an error that is not
    // Monte Carlo noise, so there is nothing to forgive (import.cpp: the
    // quantised pack against the float pack's own reconstruction).
    PdiffResult judge_against(int t, const Image& reference, const Image& candidate,
                              bool want_failure_map = false,
                              const Image* candidate_sky = nullptr) const;

    // A frame the bake did not render (`bake --adaptive` skipped it): its
    // candidate judged against `reference` with NO band, lit by `direct`
    // (the caller's stand-in for its direct light: its rendered neighbours'
    // interpolated) and the bake's sky at `sky_scale`; the same exposure,
    // metric and max_failing_pixels as every frame.
    PdiffResult judge_unrendered(const Image& direct, double sky_scale, const Image& reference,
                                 const Image& candidate, bool want_failure_map = false) const;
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
    JudgedFrame frame(int t) const;            // without its noise band
    JudgedFrame frame_with_band(int t) const;  // with it, when t has a noise image

    const Bake* bake_;
    const std::vector<Image>* reference_;
    const std::vector<Image>* noise_;
    JudgeOptions options_;
    float exposure_ = 1.0f;
    // Noise bands, filled on first use (the importer judges from one thread).
    mutable std::vector<Image> bands_;
};

}  // namespace sunlapse
