// The import's "denoise" stage (docs/import.md "Denoising"): whether to
// denoise a bake, with which options, and replacing each usable frame's
// indirect light and noise image by denoise_frame()'s.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "sunlapse/bake_reader.h"
#include "sunlapse/denoise.h"
#include "sunlapse/import.h"

namespace sunlapse {

struct DenoiseDecision {
    bool apply = false;
    std::string reason;  // one line for the notes
    DenoiseOptions options;
};

// Auto: on when every usable frame has a noise image, the frames are judged
// beyond their noise (--reference denoised).
// On: throws Error naming the first usable frame without a noise image.
// Cubemap strips are denoised face by face (tile_height = the face size),
// atlases chart by chart (bake_denoise_guide(): regions = atlas_chart_ids()).
DenoiseDecision decide_denoise(const Bake& bake, const std::vector<int>& usable_frames,
                               DenoiseMode mode, ReferenceMode reference,
                               const DenoiseOptions& options = {});

// One frame denoised for judging: denoise_frame()'s indirect light, and as
// its noise image band_equivalent_noise() of the denoised noise (below), the
// image the judge's noise band must read for it. `noise_rms`, when given,
// receives the rms of the denoised noise image itself (for the report).
DenoisedFrame denoise_for_judging(const Image& indirect, const Image& noise,
                                  const DenoiseOptions& options, double* noise_rms = nullptr,
                                  const DenoiseGuide& guide = {});

// The screen features' sigmas (docs/import.md "Denoising", measured on the
// demo hall): normals are unit vectors (a 90-degree turn differs by 1.41),
// albedo is the Lambert reflectance in [0, 1].
constexpr double kFeatureNormalSigma = 0.3;
constexpr double kFeatureAlbedoSigma = 0.1;

// The guide a bake's manifest gives the denoiser: its screen features
// (manifest "features": normal and albedo images) with the sigmas above, in
// screen mode; in atlas mode the charts as regions (atlas_denoise_guide());
// an empty guide for a bake without them. Throws Error naming the file when
// a feature image is missing, unreadable or of another size.
DenoiseGuide bake_denoise_guide(const Bake& bake);
// The same from the bake's folder and manifest alone, for a judge that reads
// frames as they are rendered (bake --adaptive, adaptive_bake.h).
DenoiseGuide bake_denoise_guide(const std::filesystem::path& dir, const Manifest& manifest);

// denoise_for_judging() of every frame in `frames`, guided by
// bake_denoise_guide(bake), replacing bake.indirect[t]
// and bake.noise[t]; calls on_frame(t, rms of the denoised noise image) as
// each finishes. What `sunlapse import` and `bake --adaptive` judge.
void denoise_bake_frames(Bake& bake, const std::vector<int>& frames, const DenoiseOptions& options,
                         const std::function<void(int t, double noise_rms)>& on_frame);
// The same with the guide given (the importer's, built from the atlas scene
// it has already loaded).
void denoise_bake_frames(Bake& bake, const std::vector<int>& frames, const DenoiseOptions& options,
                         const DenoiseGuide& guide,
                         const std::function<void(int t, double noise_rms)>& on_frame);

// The noise image that the judge's noise band (composite_judge.h) should read
// for a frame whose noise is NOT independent from pixel to pixel, such as a
// denoised frame's. noise_band() takes the blurred noise's standard deviation
// to be the kernel's gain (0.29) x the local rms of the noise image over
// 5 x 5, which holds for independent pixels only: the denoiser's noise is
// smooth over its search window, so blurring barely lowers it, and 5 x 5 of
// it hold about one independent value. Returned per pixel and channel: the
// rms of blur(noise) over the (2 window_radius + 1)^2 around it divided by
// that gain, so noise_band() of it is the band of the blurred noise as it
// really is (docs/import.md "Denoising" has the window measured).
Image band_equivalent_noise(const Image& noise, int window_radius);

// The window for band_equivalent_noise() after denoise_frame(options): the
// denoiser's noise is correlated over its search window and patches
// (2 (r + p) + 1 = 21 px by default); a window wider than that holds several
// independent values of it.
int band_window_radius(const DenoiseOptions& options);

// The rms of an image's values (0 for an empty image).
double image_rms(const Image& image);

}  // namespace sunlapse
