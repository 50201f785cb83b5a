// The one tone map: how sunlapse turns a linear, scene-referred HDR image into
// the display values a person (or the perceptual metric) sees. The importer
// judges composites with it and the runtime's GLSL reproduces it exactly, so
// change both together (docs/metric.md, "Tone map").
//
// For each colour channel c (alpha, if present, is copied, clamped to [0, 1]):
//
//     x       = max(0, exposure * c)                 (NaN counts as 0)
//     tone(x) = x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14)
//                                  (Narkowicz 2015, "ACES filmic tone mapping
//                                   curve", fitted to the ACES RRT + ODT)
//     display = clamp(tone(x), 0, 1) ^ (1 / 2.2)
//
// The plain 1/2.2 power (no sRGB piecewise curve) is deliberate: the metric's
// default display gamma 2.2 then decodes the value back to tone(x) exactly.
#pragma once

#include "sunlapse/image.h"

namespace sunlapse {

// The display level, after the tone curve and before the 1/2.2 encoding, that
// auto_exposure() maps the chosen luminance percentile to.
inline constexpr float kAutoExposureToneLevel = 0.8f;

// The display gamma that display_from_linear() encodes with.
inline constexpr float kDisplayGamma = 2.2f;

// The tone curve alone (no exposure, no encoding); x >= 0.
float aces_tone(float x);

// Exact inverse of aces_tone() on [0, 1): the x with aces_tone(x) == level.
float aces_tone_inverse(float level);

// Display values in [0, 1], same size and channel count as `linear`.
Image display_from_linear(const Image& linear, float exposure);

// Luminance Y = 0.2126 R + 0.7152 G + 0.0722 B of linear RGB (Rec. 709
// primaries, as sun.h's luminance() of the sun's double RGB).
inline float luminance(float r, float g, float b) {
    return 0.2126f * r + 0.7152f * g + 0.0722f * b;
}

// The exposure that brings the `percentile` (in (0, 1]) of the image's
// luminance Y = 0.2126 R + 0.7152 G + 0.0722 B (Rec. 709 primaries; grey
// images use their one channel; negatives and NaN count as 0) to
// kAutoExposureToneLevel after the tone curve. A black image (that percentile
// is 0) gets exposure 1. Throws Error for a percentile outside (0, 1] or an
// empty image.
float auto_exposure(const Image& linear, double percentile = 0.95);

}  // namespace sunlapse
