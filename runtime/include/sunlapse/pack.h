// The pack: one multi-part OpenEXR file holding a day of indirect light,
// compressed over time with PCA. Written by `sunlapse import`, read here by
// the runtime without the importer. docs/pack.md documents the format.
//
// Indirect light at keyframe t (linear RGB, same units as the bake's EXRs):
//     I_t(p) = mean(p) + sum_k coefficients[k * T + t] * basis[k](p)
// and at any minute m, the coefficients are linearly interpolated between the
// two keyframes around m (PCA is linear, so this equals interpolating the
// reconstructed frames). The runtime clamps the sum at zero.
#pragma once

#include <array>
#include <filesystem>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "sunlapse/image.h"
#include "sunlapse/probes.h"

namespace sunlapse {

// Version 2 (2026-12-13) adds the integer coding of quantised parts
// (sunlapse/pack_coding.h) and one tile per part; version 1 packs, which
// have neither, read as before.
inline constexpr int kPackFormatVersion = 2;
inline constexpr int kOldestPackFormatVersion = 1;
inline constexpr int kFirstIntegerCodedPackFormatVersion = 2;

// The manifest's sun at one source frame, carried into the pack so the
// runtime needs nothing else.
struct PackSunSample {
    int minute = 0;
    glm::vec3 direction{0, 1, 0};  // toward the sun, glTF axes, unit
    glm::vec3 irradiance{0};       // linear RGB, W/m^2
    float sky_scale = 0;
};

// Irradiance probes (optional; docs/probes.md): a grid of P probes (layout and
// SH convention in sunlapse/probes.h), their indirect light compressed over
// time on the pack's own keyframes. At keyframe t, probe p's order-2 SH
// coefficient i (RGB) of the reflected radiance per unit albedo E/pi is
//     S_t(i, p) = sum_k coefficients[k * T + t] * basis[k](x = i, y = p)
// (no mean), interpolated between keyframes like the images' coefficients.
// `sky` is the probes' sky-only light at scale 1, times s(t) at run time.
// An added object's indirect light: albedo x max(0, sum_i S(i, p) Y_i(n)),
// trilinear in the probes around it.
struct PackProbes {
    glm::vec3 origin{0.0f};     // probe (0, 0, 0), world metres
    glm::vec3 spacing_m{1.0f};  // between neighbours along x, y, z
    std::array<int, 3> counts{1, 1, 1};
    int sh_order = kProbeShOrder;
    std::vector<float> coefficients;  // Kp x T row-major: [k * T + t]
    std::vector<Image> basis;         // Kp RGB images, kProbeShCoefficients x P
    Image sky;                        // RGB, kProbeShCoefficients x P

    int components() const { return int(basis.size()); }
    int count() const { return counts[0] * counts[1] * counts[2]; }
};

struct Pack {
    int format_version = kPackFormatVersion;
    std::string mode = "screen";  // screen | cubemap | atlas
    int width = 0, height = 0;    // of every basis image (and mean and sky)
    std::string camera;
    std::string scene;            // scene path as baked
    std::string scene_hash;       // hex digest of the scene file's bytes

    std::vector<int> keyframe_minutes;  // T, strictly increasing
    std::vector<float> coefficients;    // K x T, row-major: [k * T + t]
    std::vector<float> variance;        // eigenvalue spectrum, descending (all T)
    std::vector<Image> basis;           // K RGB images
    std::optional<Image> mean;          // present when the PCA was mean-centred
    Image sky;                          // sky-only image at scale 1
    // Atlas packs, optional (docs/atlas.md "The sky in atlas views"): the
    // sky-only background at scale 1, what a view sees where it meets no
    // surface, as a cubemap strip (N x 6N, sunlapse/cubemap.h's faces); the
    // runtime draws it x s(t). Absent: no background (black).
    std::optional<Image> sky_environment;
    std::vector<PackSunSample> sun;     // every source frame's sun, by minute
    std::optional<PackProbes> probes;   // absent: added objects take the screen-space light

    int components() const { return int(basis.size()); }
    int keyframes() const { return int(keyframe_minutes.size()); }
};

// Reads a pack; throws Error on anything inconsistent (sizes, counts,
// versions, truncation, absurd dimensions), never crashes.
Pack read_pack(const std::filesystem::path& path);

// Checks the invariants above; throws Error naming the first one broken.
void validate_pack(const Pack& pack, const std::string& where);

}  // namespace sunlapse
