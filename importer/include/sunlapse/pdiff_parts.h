// The parts of Yee's metric (sunlapse/pdiff.h), exposed so that tests can
// check each one analytically. Not a stable API: perceptual_diff() is.
//
// Every function here is the very code the metric runs (its per-pixel loops
// inline these), in float, like the reference tool.
#pragma once

#include <cstddef>

namespace sunlapse::pdiff {

// The pyramid: 8 levels, all at full resolution, level k+1 = blur(level k).
inline constexpr int kPyramidLevels = 8;
// Levels whose band contrast enters the elevation factor (each needs k+2).
inline constexpr int kContrastLevels = kPyramidLevels - 2;

// The separable 5-tap kernel (a binomial-like low-pass that sums to 1).
inline constexpr float kBlurKernel[5] = {0.05f, 0.25f, 0.4f, 0.25f, 0.05f};

// Where an out-of-range tap reads: i < 0 reads -i; i >= n reads 2n - i - 1.
// So the edge pixel on the low side is not repeated and on the high side it
// is, as in the reference. A 1-pixel-wide image reads its one pixel.
int mirror_index(int i, int n);

// destination = source blurred by kBlurKernel along x, then along y, with
// mirror_index() at the edges. scratch holds width * height floats. The three
// buffers must not overlap.
void blur(const float* source, float* destination, float* scratch, int width, int height);

// Barten's contrast sensitivity (SPIE 1989) in Yee's form: sensitivity at
// `cycles_per_degree` for an eye adapted to `adaptation_cd_m2`.
//   A = 440 (1 + 0.7 / L)^-0.2,  B = 0.3 (1 + 100 / L)^0.15,
//   csf = A f e^(-B f) sqrt(1 + 0.06 e^(B f)).
float csf(float cycles_per_degree, float adaptation_cd_m2);

// Ward Larson's threshold-vs-intensity fit (1997), log10 in and out: the
// smallest visible luminance step, cd/m², at adaptation luminance L.
//   l = log10 L;  r = -2.86                          for l < -3.94
//                 (0.405 l + 1.6)^2.18 - 2.86         for l < -1.44
//                 l - 0.395                          for l < -0.0184
//                 (0.249 l + 0.65)^2.7 - 0.72        for l < 1.9
//                 l - 1.255                          otherwise;  tvi = 10^r.
float tvi(float adaptation_cd_m2);

// Daly's visual masking (1993) of a normalized contrast c:
//   (1 + (0.0153 (392.498 c)^0.7)^4)^(1/4).
float masking(float contrast);

// The width of the viewer's field measured on the image plane in units of
// one degree at its centre: 2 tan(fov / 2) * 180 / pi (= fov for small fov).
float field_width_degrees(double fov_degrees);

// Pixels of an image `width_pixels` wide per degree at the centre of the
// viewer's field: width / field_width_degrees(fov).
float pixels_per_degree(int width_pixels, double fov_degrees);

// The pyramid level whose blur sets the adaptation luminance: the first level
// i with 2^i greater than `value`, the last level if none is. The reference
// passes field_width_degrees(fov) here, not pixels per degree as its own
// comments and the conformance README suggest: the conformance table decides
// (10 of its 66 rows fall outside tolerance with pixels per degree, none with
// this), so the level depends on the field of view only, not on image width.
int adaptation_level(float value);

// Fast float math for the vectorized loops, accurate to a few ulp over the
// ranges the metric uses (tested against <cmath>). exp2 saturates: x <= -126
// gives 2^-126 and x >= 127 gives 2^127 (times at most sqrt 2); log2 of x <= 0
// (or NaN) is log2 of the smallest normal float, -126.
float fast_exp2(float x);
float fast_log2(float x);
float fast_pow(float x, float y);  // x >= 0

}  // namespace sunlapse::pdiff
