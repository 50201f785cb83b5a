// Part names inside a pack file, shared by the reader (runtime) and the
// writer (importer) so the two cannot drift apart. docs/pack.md lists them.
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

}  // namespace sunlapse
