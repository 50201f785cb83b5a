// Small helpers the benchmark programs share: their own `--name=value` flags
// (read before Google Benchmark sees the rest) and the median of repeated
// timings (the machine is shared; the median resists the odd preempted run).
#pragma once

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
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

// `--help` or `-h` among the arguments: prints `usage` (the program's usage
// lines) to stdout and returns true, and main returns 0 before any work
// (bench_pca would otherwise start a 1.7 GB benchmark).
inline bool asked_for_help(int argc, char** argv, const char* usage) {
    for (int i = 1; i < argc; ++i)
        if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
            std::fputs(usage, stdout);
            return true;
        }
    return false;
}

// `--name N` pairs of positive whole numbers, each into the int `flags`
// names. Anything else: one line naming the argument, the usage, false.
inline bool parse_count_flags(int argc, char** argv,
                              const std::vector<std::pair<const char*, int*>>& flags,
                              const char* usage) {
    for (int i = 1; i < argc; i += 2) {
        int* target = nullptr;
        for (const auto& [name, value] : flags)
            if (std::strcmp(argv[i], name) == 0) target = value;
        const int value = i + 1 < argc ? std::atoi(argv[i + 1]) : 0;
        if (!target || value <= 0) {
            std::fprintf(stderr,
                         "%s: %s: not one of the options below with a positive whole number\n%s",
                         argv[0], argv[i], usage);
            return false;
        }
        *target = value;
    }
    return true;
}

}  // namespace sunlapse::bench
