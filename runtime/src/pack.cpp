// Reading and validating packs. The layout (docs/pack.md):
//   parts   "basis_<k>" for k = 0..K-1, "mean" (optional), "sky"; RGB half float,
//           integer-coded where the header has integer_coding_<part> (pack_coding.h)
//   header  format_version, mode, camera, scene, scene_hash (strings/ints),
//           width, height, components (K), keyframe_count (T), has_mean,
//           keyframe_minutes[T], coefficients[K*T], variance[T],
//           sun_minutes[N], sun_direction[3N], sun_irradiance[3N], sun_sky_scale[N]
//   sky_environment (optional, atlas packs, docs/atlas.md): RGB N x 6N cubemap strip
//   probes  (optional, docs/probes.md) parts "probe_basis_<k>", "probe_sky" (9 x P);
//           header probe_components (Kp), probe_sh_order, probe_origin[3],
//           probe_spacing[3], probe_counts[3], probe_coefficients[Kp*T]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <set>

#include "sunlapse/cubemap.h"
#include "sunlapse/error.h"
#include "sunlapse/pack.h"
#include "sunlapse/pack_coding.h"
#include "sunlapse/pack_layout.h"

namespace sunlapse {

namespace fs = std::filesystem;

namespace {

// The largest image a pack may hold (pixels per part). Far above any bake we
// make (4096 x 4096), far below what a corrupt header could ask for.
constexpr std::size_t kMaxPackPixels = std::size_t(1) << 25;

[[noreturn]] void fail(const std::string& where, const std::string& what) {
    throw Error(where + ": " + what);
}

const ExrAttribute& attribute(const ExrAttributes& attributes, const std::string& where,
                              const std::string& name) {
    const auto it = attributes.find(name);
    if (it == attributes.end()) fail(where, "missing header attribute '" + name + "'");
    return it->second;
}

int int_attribute(const ExrAttributes& attributes, const std::string& where,
                  const std::string& name) {
    const int* value = std::get_if<int>(&attribute(attributes, where, name));
    if (!value) fail(where, "header attribute '" + name + "' is not an int");
    return *value;
}

// Text from the file as a message shows it: control bytes (a NUL would end
// the line early) and bytes past ASCII as \xNN.
std::string escaped(const std::string& text) {
    std::string out;
    for (const char c : text) {
        const auto byte = static_cast<unsigned char>(c);
        if (byte >= 0x20 && byte < 0x7f) {
            out += c;
        } else {
            char hex[8];
            std::snprintf(hex, sizeof hex, "\\x%02x", byte);
            out += hex;
        }
    }
    return out;
}

std::string string_attribute(const ExrAttributes& attributes, const std::string& where,
                             const std::string& name) {
    const std::string* value = std::get_if<std::string>(&attribute(attributes, where, name));
    if (!value) fail(where, "header attribute '" + name + "' is not a string");
    if (has_control_character(*value))
        fail(where, "header attribute '" + name + "' holds a control character: '" +
                        escaped(*value) + "'");
    return *value;
}

const std::vector<float>& floats_attribute(const ExrAttributes& attributes,
                                           const std::string& where, const std::string& name,
                                           std::size_t expected_size) {
    const auto* value = std::get_if<std::vector<float>>(&attribute(attributes, where, name));
    if (!value) fail(where, "header attribute '" + name + "' is not a float vector");
    if (value->size() != expected_size)
        fail(where, "header attribute '" + name + "' has " + std::to_string(value->size()) +
                        " values, expected " + std::to_string(expected_size));
    for (float v : *value)
        if (!std::isfinite(v))
            fail(where, "header attribute '" + name + "' has a non-finite value");
    return *value;
}

void check_format_version(int version, const std::string& where) {
    if (version < kOldestPackFormatVersion || version > kPackFormatVersion)
        fail(where, "pack format_version " + std::to_string(version) +
                        ", this build reads versions " + std::to_string(kOldestPackFormatVersion) +
                        " to " + std::to_string(kPackFormatVersion));
}

// A part's image as the pack means it: decoded in place where the header has
// its integer coding (format version 2), else left as stored.
void decode_part(ExrPart& part, const ExrAttributes& attributes, int format_version,
                 const std::string& where) {
    const std::string name = integer_coding_attribute(part.name);
    const auto it = attributes.find(name);
    if (it == attributes.end()) return;
    if (format_version < kFirstIntegerCodedPackFormatVersion)
        fail(where, "header attribute '" + name + "' in a version " +
                        std::to_string(format_version) + " pack, which codes no part");
    const auto* coding = std::get_if<std::vector<float>>(&it->second);
    if (!coding) fail(where, "header attribute '" + name + "' is not a float vector");
    part.image = integer_decoded(part.image, *coding, where + ": part '" + part.name + "'");
}

int whole_minute(float value, const std::string& where, const std::string& name) {
    if (value != std::floor(value) || value < 0 || value > 1440)
        fail(where, name + " value " + format_number(value) +
                        " is not a whole minute of the day (0..1440)");
    return int(value);
}

void check_image(const Image& image, const Pack& pack, const std::string& where,
                 const std::string& name) {
    if (image.width != pack.width || image.height != pack.height)
        fail(where, name + " is " + size_text(image) + ", the header says " + size_text(pack));
    if (image.channels != 3)
        fail(where, name + " has " + std::to_string(image.channels) + " channels, expected RGB");
    if (image.pixels.size() != image.pixel_count() * 3)
        fail(where, name + " pixel buffer is short");
    for (float v : image.pixels)
        if (!std::isfinite(v)) fail(where, name + " has non-finite pixels");
}

// Far beyond any scene we bake (metres), far below a corrupt header's values.
constexpr float kMaxProbeCoordinate_m = 1e6f;

void validate_probes(const PackProbes& probes, std::size_t T, const std::string& where) {
    long total = 1;
    for (int a = 0; a < 3; ++a) {
        if (probes.counts[a] < 1 || probes.counts[a] > kMaxProbes)
            fail(where, "probe counts " + std::to_string(probes.counts[0]) + " x " +
                            std::to_string(probes.counts[1]) + " x " +
                            std::to_string(probes.counts[2]) + " are impossible (each in 1.." +
                            std::to_string(kMaxProbes) + ")");
        total *= probes.counts[a];
        if (!std::isfinite(probes.origin[a]) || std::abs(probes.origin[a]) > kMaxProbeCoordinate_m)
            fail(where, "probe origin is non-finite or absurd (beyond 1e6 m)");
        if (!std::isfinite(probes.spacing_m[a]) || !(probes.spacing_m[a] > 0) ||
            probes.spacing_m[a] > kMaxProbeCoordinate_m)
            fail(where, "probe spacing must be positive and finite (up to 1e6 m)");
    }
    if (total > kMaxProbes)
        fail(where, std::to_string(total) + " probes, more than " + std::to_string(kMaxProbes));
    if (probes.sh_order != kProbeShOrder)
        fail(where, "probe SH order " + std::to_string(probes.sh_order) + ", this build reads " +
                        std::to_string(kProbeShOrder));
    const std::size_t K = probes.basis.size();
    if (K > T)
        fail(where,
             std::to_string(K) + " probe components but only " + std::to_string(T) + " keyframes");
    if (probes.coefficients.size() != K * T)
        fail(where, "probe_coefficients has " + std::to_string(probes.coefficients.size()) +
                        " values, expected Kp x T = " + std::to_string(K) + " x " +
                        std::to_string(T));
    for (float c : probes.coefficients)
        if (!std::isfinite(c)) fail(where, "probe_coefficients has a non-finite value");
    Pack shape;  // check_image's size reference: every probe image is 9 x P
    shape.width = kProbeShCoefficients;
    shape.height = int(total);
    for (std::size_t k = 0; k < K; ++k)
        check_image(probes.basis[k], shape, where, probe_basis_part_name(int(k)));
    check_image(probes.sky, shape, where, kProbeSkyPartName);
}

}  // namespace

void validate_pack(const Pack& pack, const std::string& where) {
    check_format_version(pack.format_version, where);
    if (pack.mode != "screen" && pack.mode != "cubemap" && pack.mode != "atlas")
        fail(where, "mode '" + pack.mode + "' is not screen, cubemap or atlas");
    if (pack.width <= 0 || pack.height <= 0 ||
        std::size_t(pack.width) * std::size_t(pack.height) > kMaxPackPixels)
        fail(where, "image size " + size_text(pack) + " is absurd");
    if (pack.mode == "cubemap" && pack.height != kCubeFaces * pack.width)
        fail(where, "image size " + size_text(pack) +
                        " is not a cubemap strip of six square faces (N x 6N)");
    const std::size_t K = pack.basis.size();
    const std::size_t T = pack.keyframe_minutes.size();
    if (K > T)
        fail(where, std::to_string(K) + " components but only " + std::to_string(T) +
                        " keyframes (PCA of T frames has at most T components)");
    if (pack.coefficients.size() != K * T)
        fail(where, "coefficients has " + std::to_string(pack.coefficients.size()) +
                        " values, expected K x T = " + std::to_string(K) + " x " +
                        std::to_string(T));
    for (float c : pack.coefficients)
        if (!std::isfinite(c)) fail(where, "coefficients has a non-finite value");
    if (pack.variance.size() != T)
        fail(where, "variance has " + std::to_string(pack.variance.size()) +
                        " values, expected one per keyframe (" + std::to_string(T) + ")");
    for (std::size_t i = 0; i < pack.variance.size(); ++i) {
        if (!std::isfinite(pack.variance[i]) || pack.variance[i] < 0)
            fail(where, "variance[" + std::to_string(i) + "] is negative or non-finite");
        if (i > 0 && pack.variance[i] > pack.variance[i - 1])
            fail(where, "variance is not in descending order at " + std::to_string(i));
    }
    for (std::size_t t = 1; t < T; ++t)
        if (pack.keyframe_minutes[t] <= pack.keyframe_minutes[t - 1])
            fail(where, "keyframe_minutes are not strictly increasing at " + std::to_string(t));
    std::set<int> sun_minutes;
    for (std::size_t s = 0; s < pack.sun.size(); ++s) {
        const PackSunSample& sample = pack.sun[s];
        const std::string at = "sun table entry " + std::to_string(s);
        if (s > 0 && sample.minute <= pack.sun[s - 1].minute)
            fail(where, at + ": minutes are not strictly increasing");
        const float length = glm::length(sample.direction);
        if (!std::isfinite(length) || std::abs(length - 1.0f) > 1e-3f)
            fail(where, at + ": direction is not a unit vector");
        for (int c = 0; c < 3; ++c)
            if (!std::isfinite(sample.irradiance[c]) || sample.irradiance[c] < 0)
                fail(where, at + ": irradiance is negative or non-finite");
        if (!std::isfinite(sample.sky_scale) || sample.sky_scale < 0)
            fail(where, at + ": sky_scale is negative or non-finite");
        sun_minutes.insert(sample.minute);
    }
    for (int minute : pack.keyframe_minutes)
        if (!sun_minutes.count(minute))
            fail(where, "keyframe minute " + std::to_string(minute) +
                            " is not a source frame in the sun table");
    for (std::size_t k = 0; k < K; ++k)
        check_image(pack.basis[k], pack, where, basis_part_name(int(k)));
    if (pack.mean) check_image(*pack.mean, pack, where, "mean");
    check_image(pack.sky, pack, where, "sky");
    if (const auto& environment = pack.sky_environment) {
        Pack strip;  // check_image's size reference: N x 6N
        strip.width = environment->width;
        strip.height = kCubeFaces * environment->width;
        if (pack.mode != "atlas")
            fail(where, "part 'sky_environment' in a " + pack.mode + " pack (atlas packs only)");
        if (environment->width <= 0 || environment->height != strip.height)
            fail(where, "part 'sky_environment' is " + size_text(*environment) +
                            ", not a cubemap strip of six square faces (N x 6N)");
        check_image(*environment, strip, where, "sky_environment");
    }
    if (pack.probes) validate_probes(*pack.probes, T, where);
}

Pack read_pack(const fs::path& path) {
    const std::string where = path.string();
    // OpenEXR reports a truncated file as an unreadable part; the door turns that into Error.
    ExrPartsFile file = read_exr_parts(path, kMaxPackPixels);
    const ExrAttributes& a = file.attributes;

    Pack pack;
    pack.format_version = int_attribute(a, where, pack_attribute::kFormatVersion);
    check_format_version(pack.format_version, where);
    pack.mode = string_attribute(a, where, pack_attribute::kMode);
    pack.camera = string_attribute(a, where, pack_attribute::kCamera);
    pack.scene = string_attribute(a, where, pack_attribute::kScene);
    pack.scene_hash = string_attribute(a, where, pack_attribute::kSceneHash);
    pack.width = int_attribute(a, where, pack_attribute::kWidth);
    pack.height = int_attribute(a, where, pack_attribute::kHeight);
    const int K = int_attribute(a, where, pack_attribute::kComponents);
    const int T = int_attribute(a, where, pack_attribute::kKeyframeCount);
    const int has_mean = int_attribute(a, where, pack_attribute::kHasMean);
    if (has_mean != 0 && has_mean != 1)
        fail(where, "has_mean " + std::to_string(has_mean) + " must be 0 or 1");
    if (K < 0 || T < 0 || K > T || T > 1441)
        fail(where, "components " + std::to_string(K) + " and keyframe_count " + std::to_string(T) +
                        " are impossible (need 0 <= K <= T <= 1441)");
    for (float m : floats_attribute(a, where, pack_attribute::kKeyframeMinutes, std::size_t(T)))
        pack.keyframe_minutes.push_back(whole_minute(m, where, pack_attribute::kKeyframeMinutes));
    pack.coefficients =
        floats_attribute(a, where, pack_attribute::kCoefficients, std::size_t(K) * std::size_t(T));
    pack.variance = floats_attribute(a, where, pack_attribute::kVariance, std::size_t(T));

    const auto* sun_minutes =
        std::get_if<std::vector<float>>(&attribute(a, where, pack_attribute::kSunMinutes));
    if (!sun_minutes) fail(where, "header attribute 'sun_minutes' is not a float vector");
    const std::size_t N = sun_minutes->size();
    if (N > 1441)
        fail(where, "sun table has " + std::to_string(N) + " entries, more than a day's minutes");
    const auto& minutes = floats_attribute(a, where, pack_attribute::kSunMinutes, N);
    const auto& direction = floats_attribute(a, where, pack_attribute::kSunDirection, 3 * N);
    const auto& irradiance = floats_attribute(a, where, pack_attribute::kSunIrradiance, 3 * N);
    const auto& sky_scale = floats_attribute(a, where, pack_attribute::kSunSkyScale, N);
    for (std::size_t s = 0; s < N; ++s)
        pack.sun.push_back(
            {whole_minute(minutes[s], where, pack_attribute::kSunMinutes),
             glm::vec3(direction[3 * s], direction[3 * s + 1], direction[3 * s + 2]),
             glm::vec3(irradiance[3 * s], irradiance[3 * s + 1], irradiance[3 * s + 2]),
             sky_scale[s]});

    // Probes: present when the header has probe_components (docs/probes.md).
    const bool has_probes = a.count(pack_attribute::kProbeComponents) > 0;
    std::vector<bool> have_probe_basis;
    bool have_probe_sky = false;
    if (has_probes) {
        PackProbes probes;
        const int Kp = int_attribute(a, where, pack_attribute::kProbeComponents);
        if (Kp < 0 || Kp > T)
            fail(where, "probe_components " + std::to_string(Kp) +
                            " is impossible (need 0 <= Kp <= " + std::to_string(T) + " keyframes)");
        probes.sh_order = int_attribute(a, where, pack_attribute::kProbeShOrder);
        const auto& origin = floats_attribute(a, where, pack_attribute::kProbeOrigin, 3);
        const auto& spacing = floats_attribute(a, where, pack_attribute::kProbeSpacing, 3);
        const auto& counts = floats_attribute(a, where, pack_attribute::kProbeCounts, 3);
        for (int i = 0; i < 3; ++i) {
            probes.origin[i] = origin[std::size_t(i)];
            probes.spacing_m[i] = spacing[std::size_t(i)];
            const float c = counts[std::size_t(i)];
            if (c != std::floor(c) || c < 1 || c > float(kMaxProbes))
                fail(where, "probe_counts value " + format_number(c) + " is not a count in 1.." +
                                std::to_string(kMaxProbes));
            probes.counts[i] = int(c);
        }
        probes.coefficients = floats_attribute(a, where, pack_attribute::kProbeCoefficients,
                                               std::size_t(Kp) * std::size_t(T));
        probes.basis.resize(std::size_t(Kp));
        have_probe_basis.assign(std::size_t(Kp), false);
        pack.probes = std::move(probes);
    }

    // Parts by name; every expected part exactly once, nothing else.
    std::vector<bool> have_basis(std::size_t(K), false);
    pack.basis.resize(std::size_t(K));
    bool have_sky = false;
    for (ExrPart& part : file.parts) {
        decode_part(part, a, pack.format_version, where);
        const int k = basis_index_from_part_name(part.name);
        if (k >= 0 && k < K && !have_basis[k]) {
            have_basis[k] = true;
            pack.basis[k] = std::move(part.image);
        } else if (part.name == kMeanPartName && has_mean && !pack.mean) {
            pack.mean = std::move(part.image);
        } else if (part.name == kSkyPartName && !have_sky) {
            have_sky = true;
            pack.sky = std::move(part.image);
        } else if (part.name == kSkyEnvironmentPartName && !pack.sky_environment) {
            pack.sky_environment = std::move(part.image);
        } else if (const int kp = probe_basis_index_from_part_name(part.name);
                   has_probes && kp >= 0 && kp < int(have_probe_basis.size()) &&
                   !have_probe_basis[std::size_t(kp)]) {
            have_probe_basis[std::size_t(kp)] = true;
            pack.probes->basis[std::size_t(kp)] = std::move(part.image);
        } else if (has_probes && part.name == kProbeSkyPartName && !have_probe_sky) {
            have_probe_sky = true;
            pack.probes->sky = std::move(part.image);
        } else {
            fail(where, "unexpected or repeated part '" + escaped(part.name) + "' (header says " +
                            std::to_string(K) + " components" + (has_mean ? " and a mean" : "") +
                            ")");
        }
    }
    for (int k = 0; k < K; ++k)
        if (!have_basis[k]) fail(where, "missing part '" + basis_part_name(k) + "'");
    for (const auto& [name, value] : a)
        if (name.rfind(kIntegerCodingPrefix, 0) == 0 &&
            std::none_of(file.parts.begin(), file.parts.end(), [&](const ExrPart& part) {
                return integer_coding_attribute(part.name) == name;
            }))
            fail(where, "header attribute '" + name + "' codes a part the pack does not have");
    if (has_mean && !pack.mean) fail(where, "missing part 'mean' (header has_mean = 1)");
    if (!have_sky) fail(where, "missing part 'sky'");
    for (std::size_t k = 0; k < have_probe_basis.size(); ++k)
        if (!have_probe_basis[k])
            fail(where, "missing part '" + probe_basis_part_name(int(k)) + "'");
    if (has_probes && !have_probe_sky)
        fail(where, std::string("missing part '") + kProbeSkyPartName + "'");
    validate_pack(pack, where);
    return pack;
}

}  // namespace sunlapse
