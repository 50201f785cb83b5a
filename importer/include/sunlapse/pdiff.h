// Yee's perceptual difference metric ("A perceptual metric for production
// testing", Journal of Graphics Tools 9(4), 2004): the test sunlapse uses to
// decide whether a viewer could tell two images apart. It keeps the
// keyframes the viewer could tell apart and judges every reconstructed frame;
// `sunlapse diff` surfaces it. docs/metric.md describes the model, the
// options and how it matches the reference tool (perceptualdiff 2.1).
#pragma once

#include <cstdint>
#include <vector>

#include "sunlapse/image.h"

namespace sunlapse {

// The viewing conditions and the verdict's threshold. Defaults are Yee's.
struct PdiffOptions {
    double fov_degrees = 45;        // horizontal field of view of the viewer, in (0, 180)
    double gamma = 2.2;             // display gamma: linear = value ^ gamma (plain power law)
    double luminance_cd_m2 = 100;   // luminance of display white
    double color_factor = 1.0;      // weight of the colour test; 0 turns it off
    bool luminance_only = false;    // skip the colour test
    long threshold_pixels = 100;    // PASS when strictly fewer pixels fail
    bool want_failure_map = false;  // fill PdiffResult::failure_map
};

struct PdiffResult {
    bool pass = true;
    long pixels_failed = 0;
    long pixels = 0;                        // width * height
    std::vector<std::uint8_t> failure_map;  // width * height, row 0 at the top; 1 = failed
};

// Throws Error (one line naming the option and its value) for a field of view
// outside (0, 180), gamma <= 0, luminance <= 0, or a negative threshold or
// colour factor. NaN is refused everywhere.
void validate(const PdiffOptions& options);

// Compares two display-referred images of the same size, values in [0, 1]
// (what read_image() returns for a PNG: 8-bit / 255; tone-map HDR first with
// display_from_linear()). Grey, RGB or RGBA; colour is premultiplied by alpha
// before the gamma, as the reference does. Values outside [0, 1] are clamped,
// NaN reads 0. Identical inputs PASS at once with 0 failures. Throws Error
// for invalid options, images of different sizes (both named) or empty ones.
//
// Uses every core. Thread-safe; each calling thread keeps its working planes
// (about 85 bytes a pixel) for its next call, since the importer judges many
// frames of one size.
PdiffResult perceptual_diff(const Image& a, const Image& b, const PdiffOptions& options);

}  // namespace sunlapse
