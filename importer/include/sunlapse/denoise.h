// The importer's own denoiser for the bake's indirect light (Debian's Blender
// has no OpenImageDenoise): dual-buffer non-local means.
//
// Rousselle, Knaus, Zwicker 2012, "Adaptive rendering with non-local means
// filtering" (variance-normalised patch distance) and Rousselle, Manzi,
// Zwicker 2013 (cross filtering of two half buffers). Per frame:
//
//   A = I + n, B = I - n            the two half-sample renders, rebuilt
//   v(p, c) = 2 mean_{5x5}(n^2)     per-pixel variance of ONE half buffer
//                                   (Var A = Var B = 2 Var I = 2 Var n)
//   d_u(p, q) = 1/C sum_c [ (u(p) - u(q))^2 - (v(p) + v(q)) ]
//                       / [ eps + k^2 (v(p) + v(q)) ]
//                                   (symmetric: the paper's min(v(p), v(q))
//                                   in the cancellation biased the demo day)
//   D_u(p, q) = mean of d_u(p + o, q + o) over the patch offsets o
//   w_u(p, q) = exp(-max(0, D_u(p, q)))
//   F(A)(p) = sum_q w_B(p, q) A(q) / sum_q w_B(p, q), F(B) likewise with w_A
//   denoised = (F(A) + F(B)) / 2,   noise = (F(A) - F(B)) / 2
//
// Weights for A come from B and vice versa, so each buffer is averaged with
// weights that do not depend on its own noise (no "weights follow the noise"
// bias), and the two filtered buffers stay two estimates with independent
// noise: half their difference is a noise image of the manifest's contract
// (docs/manifest.md) for the denoised frame. Values stay signed: negatives are
// kept (docs/import.md "Indirect"); whatever is shown is clamped later.
// docs/import.md "Denoising" has the measured choices.
#pragma once

#include <cstdint>
#include <vector>

#include "sunlapse/image.h"

namespace sunlapse {

struct DenoiseOptions {
    int search_radius = 7;   // pixels: the (2r+1)^2 window of candidate neighbours
    int patch_radius = 3;    // pixels: patches compared around pixel and neighbour
    double strength = 0.45;  // k of the variance-normalised patch distance
    int tile_height = 0;     // > 0: neighbours only from the same band of rows (cubemap faces: N)
};

struct DenoisedFrame {
    Image indirect;
    Image noise;
};

// indirect = I (mean of the two half renders), noise = n = (I_a - I_b)/2 (manifest "noise").
// Returns the denoised indirect light and a noise image OF THE SAME CONTRACT for it
// (half the difference of the two cross-filtered half buffers), so the judge's noise band
// works on denoised frames unchanged.
// Throws Error when the two images differ in size or channels (naming both) or
// the options are impossible (naming the option).
DenoisedFrame denoise_frame(const Image& indirect, const Image& noise, const DenoiseOptions& = {});

// What the renderer knows about the surface seen at each pixel, to keep the
// filter from averaging across geometric edges (features) or across surfaces
// that are not neighbours at all (regions: atlas charts, cubemap faces).
struct DenoiseFeature {
    Image image;       // same width and height as the frame; 1, 3 or 4 channels
    double sigma = 0;  // in the feature's units: a neighbour whose feature differs by
                       // sigma (Euclidean over the channels) weighs exp(-1/2) as much
};
struct DenoiseGuide {
    std::vector<DenoiseFeature>
        features;  // weight(p, q) *= prod_f exp(-|f(p) - f(q)|^2 / (2 sigma_f^2))
    // Empty, or width * height ids: neighbours q AND the patch pixels compared come
    // only from p's region; id 0 = outside every region: the pixel is returned as
    // it is, its noise unchanged, and is never a neighbour.
    std::vector<std::uint32_t> regions;
};

// The same filter with a guide. The feature factor multiplies the pair weight
// exp(-max(0, D(p, q))) (it is symmetric in p and q, so the noise image keeps
// its contract). With regions, the variance v is also averaged only over p's
// region, so a pixel's result depends on its own region's pixels alone (bit for
// bit). An empty guide gives exactly the 3-argument result.
// Throws Error naming the bad part: a feature of another size or channel count
// (not 1, 3 or 4), a sigma that is not > 0, a regions vector of the wrong length.
DenoisedFrame denoise_frame(const Image& indirect, const Image& noise,
                            const DenoiseOptions& options, const DenoiseGuide& guide);

}  // namespace sunlapse
