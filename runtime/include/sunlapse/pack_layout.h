// Part and header-attribute names inside a pack file, shared by the reader
// (runtime/src/pack.cpp) and the writer (importer/src/pack_writer.cpp) so the
// two cannot drift apart. docs/pack.md lists them with their types and units.
#pragma once

#include <string>

namespace sunlapse {

// "basis_<k>", k counted from 0.
inline std::string basis_part_name(int k) {
    return "basis_" + std::to_string(k);
}

// k for "basis_<k>" (decimal digits, no sign or leading zeros), else -1.
inline int basis_index_from_part_name(const std::string& name) {
    const std::string prefix = "basis_";
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) return -1;
    const std::string digits = name.substr(prefix.size());
    if (digits.size() > 6 || (digits.size() > 1 && digits[0] == '0')) return -1;
    int k = 0;
    for (char c : digits) {
        if (c < '0' || c > '9') return -1;
        k = k * 10 + (c - '0');
    }
    return k;
}

// Irradiance probes (docs/probes.md): "probe_basis_<k>" and "probe_sky".
inline std::string probe_basis_part_name(int k) {
    return "probe_" + basis_part_name(k);
}
inline int probe_basis_index_from_part_name(const std::string& name) {
    const std::string prefix = "probe_";
    if (name.compare(0, prefix.size(), prefix) != 0) return -1;
    return basis_index_from_part_name(name.substr(prefix.size()));
}
inline constexpr const char* kProbeSkyPartName = "probe_sky";

// The parts beside the basis and the probes.
inline constexpr const char* kMeanPartName = "mean";
inline constexpr const char* kSkyPartName = "sky";
inline constexpr const char* kSkyEnvironmentPartName = "sky_environment";

// Header attributes (on the first part).
namespace pack_attribute {
inline constexpr const char* kFormatVersion = "format_version";
inline constexpr const char* kMode = "mode";
inline constexpr const char* kCamera = "camera";
inline constexpr const char* kScene = "scene";
inline constexpr const char* kSceneHash = "scene_hash";
inline constexpr const char* kWidth = "width";
inline constexpr const char* kHeight = "height";
inline constexpr const char* kComponents = "components";
inline constexpr const char* kKeyframeCount = "keyframe_count";
inline constexpr const char* kHasMean = "has_mean";
inline constexpr const char* kKeyframeMinutes = "keyframe_minutes";
inline constexpr const char* kCoefficients = "coefficients";
inline constexpr const char* kVariance = "variance";
inline constexpr const char* kSunMinutes = "sun_minutes";
inline constexpr const char* kSunDirection = "sun_direction";
inline constexpr const char* kSunIrradiance = "sun_irradiance";
inline constexpr const char* kSunSkyScale = "sun_sky_scale";
inline constexpr const char* kProbeComponents = "probe_components";
inline constexpr const char* kProbeShOrder = "probe_sh_order";
inline constexpr const char* kProbeOrigin = "probe_origin";
inline constexpr const char* kProbeSpacing = "probe_spacing";
inline constexpr const char* kProbeCounts = "probe_counts";
inline constexpr const char* kProbeCoefficients = "probe_coefficients";
}  // namespace pack_attribute

}  // namespace sunlapse
