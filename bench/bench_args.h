// Small helpers the benchmark programs share: their own `--name=value` flags
// (read before Google Benchmark sees the rest) and the median of repeated
// timings (the machine is shared; the median resists the odd preempted run).
#pragma once

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

namespace sunlapse::bench {

inline double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

// True when arg is `name=value`; value then holds what follows '='.
inline bool parse_flag(const char* arg, const char* name, std::string& value) {
    const std::size_t n = std::strlen(name);
    if (std::strncmp(arg, name, n) != 0 || arg[n] != '=') return false;
    value = arg + n + 1;
    return true;
}

}  // namespace sunlapse::bench
