// Step 1 and 2 of `sunlapse import`: read and check a bake folder, then keep
// only the indirect light.
//
// Every file the manifest names is checked before anything is computed; the
// first problem throws Error with one line naming the frame, its minute, the
// file and what is wrong (missing or unreadable, wrong size, missing RGB
// channels, non-finite pixels with their count and the first position).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "sunlapse/files.h"
#include "sunlapse/image.h"
#include "sunlapse/manifest.h"

namespace sunlapse {

// Indirect = GI - direct, per channel. Negatives policy ("keep, clamp after
// reconstruction"): small negatives are Monte Carlo noise of zero mean, so
// they are KEPT in the indirect frames that PCA sees; clamping them here would
// add a positive bias wherever the indirect light is dim. Whatever is shown is
// clamped at zero after reconstruction (reconstruct.h, the runtime's max(0, .)).
struct IndirectFrame {
    Image image;               // GI - direct, RGB, signed
    long negative_values = 0;  // channel values below zero
    double negative_sum = 0;   // sum of those values (<= 0)
    double positive_sum = 0;   // sum of the values above zero
};

// How every message names a frame: "frame 5 (minute 650, 10:50)".
std::string frame_label(const ManifestFrame& frame);

// Throws Error (naming `where`) when the sizes differ.
IndirectFrame subtract_direct(const Image& gi, const Image& direct, const std::string& where);

struct BakeReadOptions {
    bool fix_nonfinite = false;  // zero non-finite pixels instead of refusing
    // Called once the manifest is read and checked, with its frame count,
    // before any image is read (a progress bar's total).
    std::function<void(int frames)> on_manifest;
};

// A frame whose manifest entry names neither a direct nor a GI file was not
// rendered (`bake --adaptive` renders only the frames its bisection asks for):
// it stays in the sun table, is not judged, and gets no keyframe. A frame that
// names only one of the two files is an error. A `noise` file is optional and
// checked like the others when named.
struct Bake {
    std::filesystem::path dir;
    Manifest manifest;
    std::vector<bool> rendered;  // per manifest frame
    std::vector<Image> direct;   // per manifest frame, RGB (empty when not rendered)
    std::vector<Image>
        indirect;  // per manifest frame, GI - direct, signed (empty when not rendered)
    // Per manifest frame, the frame's noise image when the manifest names one
    // (manifest.h: (I_a - I_b) / 2 of two half-sample renders, the standard
    // deviation of the frame's own noise); empty otherwise.
    std::vector<Image> noise;
    Image sky;                       // sky at scale 1, RGB
    long nonfinite_fixed = 0;        // pixels zeroed by fix_nonfinite
    std::vector<std::string> notes;  // one line each: fixes made, suspicious frames
};

// The files an output must not replace (files.h, check_output_path()): the
// bake's manifest and every file it names. A manifest that does not read
// names none; read_bake() then says what is wrong with it.
std::vector<NamedInput> bake_inputs(const std::filesystem::path& dir);

// Called once per frame read (for progress bars).
using FrameReadCallback = std::function<void(int frame)>;

Bake read_bake(const std::filesystem::path& dir, const BakeReadOptions& options = {},
               const FrameReadCallback& on_frame = {});

}  // namespace sunlapse
