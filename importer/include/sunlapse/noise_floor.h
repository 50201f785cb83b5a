// Not chasing Monte Carlo noise. A bake's frames carry render noise that the
// perceptual metric can see, and that PCA with few components removes: judged
// against the noisy frames, every reconstruction would "fail" and the closed
// loop would keep every component. So the importer judges against a denoised
// reference: each frame projected onto the temporal components that stand
// above the noise floor.
//
// Noise floor (from the spectrum of all usable frames, uncentred): for noise
// of variance sigma^2 per value, independent between frames, the noise
// eigenvalues of the T x T Gram matrix of N rows lie near N sigma^2, within
// N sigma^2 (1 +- sqrt(T/N))^2 (Marchenko-Pastur). With signal of rank r < T/2,
// the lower half of the spectrum is noise; its median estimates N sigma^2 and
//     threshold = kNoiseMargin * median * (1 + sqrt(T/N))^2
// separates signal (above) from noise. Components above the threshold form
// the reference. Not applied (reference = the frames themselves) when T is
// under kMinFramesForNoise or the "signal" would fill half the spectrum (the
// estimate is then unreliable). docs/import.md discusses the choice.
#pragma once

#include <string>
#include <vector>

#include "sunlapse/image.h"
#include "sunlapse/temporal_basis.h"

namespace sunlapse {

inline constexpr int kMinFramesForNoise = 16;
// Headroom over the noise bulk's upper edge: heteroscedastic render noise
// (brighter frames are noisier) spreads the bulk beyond the iid edge.
inline constexpr double kNoiseMargin = 2.0;

struct NoiseFloor {
    bool applied = false;
    std::string reason;                   // why not applied, or a summary when applied
    int frames = 0;                       // T
    int signal_components = 0;            // kept in the reference
    double tail_median = 0;               // estimate of N sigma^2
    double threshold = 0;                 // eigenvalue threshold
    std::vector<double> frame_noise_rms;  // per frame, rms of frame - reference (linear units)
};

// Estimates the floor over `frames` and, when applied, replaces each frame by
// its projection onto the signal components (in place).
NoiseFloor denoise_to_reference(const std::vector<Image*>& frames,
                                const StreamingOptions& streaming = {});

}  // namespace sunlapse
