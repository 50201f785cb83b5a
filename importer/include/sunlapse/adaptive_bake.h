// `sunlapse bake SPEC -o DIR --adaptive`: render only the frames the paper's
// bisection asks for (keyframes.h adaptive_bake()). The sky and each sunlit
// run's two ends first, then level by level the middle frame of every open
// interval; an interval is accepted when its middle frame, linearly
// interpolated from its ends, passes the importer's judge (composite_judge.h
// judge_frame(): tone-mapped composites, one exposure, Yee's metric at the
// importer's default viewing conditions, and beyond a noise band when the
// middle frame has a noise image, as the importer judges a bake whose frames
// all have one; the band is that of the three frames' noise together,
// interpolated_frame_noise() below), with a margin of pixels below the
// import's allowance (the middle frame stands for the frames not rendered
// around it); a failed interval's half is accepted without its own middle
// when its ends agree wherever the interval's middle failed
// (MiddleFrameJudge::judge_half(), "quiet halves"). The exposure is
// the importer's rule (day_exposure()) over the frames rendered so far,
// updated after every level (it can only go down). Night frames are
// not rendered (no sun, no light with the sky off). Frames not rendered keep
// empty file names in the manifest, which `sunlapse import` reads as "not
// rendered": interpolated, no keyframe (docs/import.md, "Skipped frames in
// the tile-sparse basis").
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sunlapse/bake.h"
#include "sunlapse/composite_judge.h"
#include "sunlapse/denoise.h"
#include "sunlapse/import.h"
#include "sunlapse/keyframes.h"

namespace sunlapse {

// The importer's judge options for a bake of this size: its default viewing
// conditions (default_fov_degrees) and max_failing in pixels.
JudgeOptions adaptive_judge_options(const Manifest& manifest, const MaxFailing& max_failing);

// The middle frame's room to spare (`bake --adaptive --middle-margin N`). An
// accepted interval's middle frame stands for the frames around it that are
// never rendered, and those fail the import's judge by a few pixels more or
// less than it does (edge clusters, a light patch moving): so the middle
// frame must pass with `margin` pixels fewer than the import allows, and the
// skipped frames then meet the import's allowance. Default: a sixth of the
// allowance, rounded up. Why a sixth: on the demo day (200 x 150, 6 pixels
// allowed) no margin left 2 of 97 skipped frames visibly different (8 and 37
// pixels) and one pixel none of 90, for 7 more frames rendered
// (docs/adaptive.md, measured with bench_adaptive);
// with the three frames' noise in the band, 1 of 102 (36 pixels) and none
// of 100, for 2 more;
// as a fraction of the allowance, since such clusters grow with the image's
// area as the allowance does. Not measured at other image sizes.
constexpr long kMiddleMarginDivisor = 6;
long default_middle_margin_pixels(long allowance_pixels);
// "N": a whole number of pixels, 0 or more; anything else is an Error naming
// --middle-margin.
long parse_middle_margin(const std::string& text);
// The pixels the middle frame may fail: allowance - margin (margin unset: the
// default above). An Error naming --middle-margin when the margin is more
// than the allowance (`where`: the image size, for the message).
long middle_frame_allowance_pixels(long allowance_pixels, std::optional<long> margin_pixels,
                                   const std::string& where = {});
// The judge of `bake --adaptive`: the import's (adaptive_judge_options) with
// max_failing_pixels = middle_frame_allowance_pixels().
JudgeOptions middle_frame_judge_options(const Manifest& manifest, const MaxFailing& max_failing,
                                        std::optional<long> margin_pixels);

// The noise image whose noise band judges a middle frame against the
// interpolation of its ends: per pixel and channel
//
//   sqrt((n_m^2 + (1 - alpha)^2 n_a^2 + alpha^2 n_b^2) / (1 + (1 - alpha)^2 + alpha^2))
//
// of the middle's, first's and last's noise images. The residual the judge
// forgives noise in, (1 - alpha) I_a + alpha I_b - I_m, carries the noise of
// all three frames; noise_band() of the middle's alone assumes the ends' is
// like it (composite_judge.h: "up to 1.22 sigma_b for an interpolated frame").
// Where it is, this is the middle's own band; where an end is noisier (a sun
// patch there and not at the middle: noise moves with the light), the band
// widens by what that end brings, and where both ends are quieter it narrows.
// The divisor keeps the band's tail where it was measured. On the demo day
// this judge renders 109 frames against 119 with the middle's band, none of
// the skipped frames failing (docs/adaptive.md "The ends' noise in the middle
// frame's band"). An empty first or last stands for the middle's.
Image interpolated_frame_noise(const Image& middle, const Image& first, const Image& last,
                               double alpha);

// The step model's ratio for a half of an interval whose middle frame sits at
// `alpha` of its way (in minutes). Where the light at a pixel steps once, by
// S, inside the second half, the middle frame is off the interval's
// interpolation by alpha S and the half's own middle is off the half's by
// S / 2 (the first half: (1 - alpha) S and S / 2), so the middle frame's
// residual stands for the half's when scaled by 1 / (2 alpha) (1 / (2 (1 -
// alpha))). A smooth change leaves the half less (a quadratic: a quarter).
// Never below 1, so that the half is judged at least as strictly as the
// interval was: 1 at an exact middle, 1.5 for the short half of a 3-step one.
double step_model_ratio(double alpha, Half half);

// How the adaptive bake judges an interval [first, last] by its middle frame.
// Frames are read from bake_dir as `manifest` names them (direct, gi and the
// optional noise image; the manifest is referenced, so frames rendered after
// construction are found), each once, and kept.
class MiddleFrameJudge {
  public:
    // With `denoise`, each frame that has a noise image is judged as `sunlapse
    // import` judges it when it denoises (import.cpp): denoise_frame()'s
    // indirect light, guided by bake_denoise_guide() (the manifest's screen
    // features or atlas charts, read when the first frame is denoised), and
    // the noise band of its noise image through band_equivalent_noise().
    MiddleFrameJudge(std::filesystem::path bake_dir, const Manifest& manifest,
                     const JudgeOptions& options,
                     const std::optional<DenoiseOptions>& denoise = std::nullopt);

    // The day's exposure: day_exposure() over the sunlit frames the manifest
    // names files for when update_exposure() was last called (at the first
    // judge() when never), or what set_exposure() fixed.
    float exposure();
    // Takes in the frames rendered since: the exposure can only go down (the
    // day's brightest frame so far sets it).
    void update_exposure();
    void set_exposure(float exposure) { exposure_ = exposure, exposure_fixed_ = true; }
    // The middle frame's render against its interpolation from first and last
    // (in time, with the importer's float weights), beyond the noise band of
    // interpolated_frame_noise() when the middle frame has a noise image.
    PdiffResult judge(int first, int middle, int last);
    // A half of an interval whose middle frame failed judge(), judged before
    // the half's own middle is rendered (`bake --adaptive --quiet-halves`,
    // docs/adaptive.md "Quiet halves"). Each pixel has two witnesses that
    // the half's frames look like its interpolation:
    // - the interval's middle frame, where it passes judge() with its
    //   residual (and band) scaled by step_model_ratio() for this half: the
    //   evidence on which the bisection accepts a whole interval;
    // - the half's two ends, where each one's indirect light, held at the
    //   other's minute, passes beyond the band of their noise: the light does
    //   not change there, and a pixel that changes monotonically stays
    //   within what its ends differ by.
    // pixels_failed (and the failure map) are the pixels that neither
    // witness passes; passes() applies the middle frame's allowance.
    PdiffResult judge_half(int first, int middle, int last, Half half);
    bool passes(const PdiffResult& result) const {
        return result.pixels_failed <= options_.max_failing_pixels;
    }
    // Whether frame t was judged beyond a noise band (it has a noise image).
    bool has_noise(int t);

  private:
    struct LoadedFrame {
        Image direct;
        Image indirect;
        Image noise;  // as the band reads it (denoised: band-equivalent); empty: none
    };
    const LoadedFrame& load(int t);
    JudgedFrame judged(int t);
    // judge() with the residual and its noise scaled by `scale`.
    PdiffResult judge_residual(int first, int middle, int last, double scale, bool want_map);
    // `from`'s indirect light as the candidate for frame `at`.
    PdiffResult judge_held(int from, int at);

    std::filesystem::path dir_;
    const Manifest* manifest_;
    JudgeOptions options_;
    std::optional<DenoiseOptions> denoise_;
    std::optional<DenoiseGuide> guide_;  // read at the first denoised frame
    std::optional<Image> sky_;
    std::optional<float> exposure_;
    bool exposure_fixed_ = false;
    std::vector<bool> exposure_counted_;  // per frame: in exposure_ already
    std::map<int, LoadedFrame> frames_;
};

// One interval the bake judged.
struct JudgedInterval {
    int first = 0, middle = 0, last = 0;  // frame indices
    long pixels_failed = 0;
    bool passed = false;
    float exposure = 0.0f;  // the judge's then (it follows the frames rendered)
};

// One half of a failed interval, judged without its middle (judge_half()).
struct JudgedHalf {
    int first = 0, middle = 0, last = 0;  // the interval's frame indices
    Half half = Half::First;
    long pixels_failed = 0;  // the pixels neither witness passes
    bool passed = false;     // accepted: its middle is not rendered
    float exposure = 0.0f;
    int half_first() const { return half == Half::First ? first : middle; }
    int half_last() const { return half == Half::First ? middle : last; }
};

struct AdaptiveBakeSummary {
    int frame_count = 0;                    // frames in the plan
    std::vector<int> rendered;              // frames rendered (or already valid), in time order
    std::vector<JudgedInterval> intervals;  // in the order judged
    std::vector<JudgedHalf> halves;         // in the order judged (none without quiet halves)
    float exposure = 1.0f;                  // the judge's
    bool denoised = false;                  // the judge judged denoised frames
    long allowance_pixels = 0;              // the import's max_failing, in pixels
    long middle_allowance_pixels = 0;       // the middle frames': allowance - margin
};

// `denoise`: as `sunlapse import --denoise` (Auto: on when the frames have
// noise images, import_denoise.h decide_denoise()), decided on the first
// frames rendered; the middle frames are then judged as MiddleFrameJudge does
// with DenoiseOptions.
// `max_failing` is the import's allowance, the one the skipped frames are to
// meet (default: the import's default); the middle frames are judged with
// `middle_margin_pixels` fewer (unset: default_middle_margin_pixels()). Both
// are checked against the spec's image size before anything is rendered.
// What the bake decided, written beside its manifest when it ends (and
// rewritten by a run that resumes it):
// - adaptive.json: the judge's allowances and final exposure, the frames
//   rendered, and every interval judged, in order, with its frames, their
//   minutes, the middle frame's failing pixels, the exposure then and whether
//   it was accepted;
// - adaptive.svg: the judged middle frames over the day against their
//   allowance (accepted and split), and the frames rendered per hour against
//   the sunlit frames, to see where the renders went.
// Both written to a temporary and renamed (file names kAdaptiveRecordName and
// kAdaptivePlotName, bake.h).
void write_adaptive_record(const std::filesystem::path& bake_dir, const Manifest& manifest,
                           const AdaptiveBakeSummary& summary);

// The bisection (keyframes.h adaptive_bake()) judged by a MiddleFrameJudge:
// each interval's middle by judge(), and with `quiet_halves` each failed
// interval's halves by judge_half(); every judgement is recorded in
// `summary` (intervals, halves) with the judge's exposure then. `judge`
// gives the judge at each judgement (run_adaptive_bake() makes it once the
// first frames are rendered). Returns the frames rendered, in time order.
std::vector<int> judged_bisection(const std::vector<bool>& sun_up, const RenderFrames& render,
                                  const std::function<MiddleFrameJudge&()>& judge,
                                  bool quiet_halves, AdaptiveBakeSummary& summary);

// `quiet_halves`: a failed interval's halves are judged by judge_half()
// before their middles are rendered (`--quiet-halves on`, the default).
AdaptiveBakeSummary run_adaptive_bake(const BakeOptions& options,
                                      const MaxFailing& max_failing = {},
                                      DenoiseMode denoise = DenoiseMode::Auto,
                                      std::optional<long> middle_margin_pixels = std::nullopt,
                                      bool quiet_halves = true);

}  // namespace sunlapse
