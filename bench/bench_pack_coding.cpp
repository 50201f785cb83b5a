// The pack's bytes with the integer coding of format version 2 against
// version 1's layout (the same half values, OpenEXR's ZIP in blocks of 16
// rows) and against xz -9e of that file, a general-purpose compressor at its
// strongest: the same pack, written three ways in one command, with the ratio
// and the time read_pack() takes for each. Every way must read back to the
// same values, bit for bit; the program fails otherwise. docs/pack.md records
// its figures.
//
//     bench_pack_coding PACK.exr... [--reads=N] [--raw-bytes=B]
//
// Prints per pack: bytes (and % of B, the raw float frames' bytes, where
// given) and read_pack()'s median time over N reads, for version 1's layout,
// tiles alone, tiles + integer coding (version 2), and xz; then the ratios.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_args.h"
#include "sunlapse/pack.h"
#include "sunlapse/pack_writer.h"

namespace {

namespace fs = std::filesystem;
using namespace sunlapse;

// Bit for bit (a -0 read back as +0 would differ).
bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

bool same_images(const std::vector<Image>& a, const std::vector<Image>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t k = 0; k < a.size(); ++k)
        if (!same_bits(a[k].pixels, b[k].pixels)) return false;
    return true;
}

// Every image and coefficient a pack holds: the basis, the sky, the mean and
// the probes (atlas packs), where the pack has them.
bool same_values(const Pack& a, const Pack& b) {
    if (!same_images(a.basis, b.basis) || !same_bits(a.sky.pixels, b.sky.pixels) ||
        !same_bits(a.coefficients, b.coefficients) || a.mean.has_value() != b.mean.has_value() ||
        a.probes.has_value() != b.probes.has_value())
        return false;
    if (a.mean && !same_bits(a.mean->pixels, b.mean->pixels)) return false;
    return !a.probes ||
           (same_images(a.probes->basis, b.probes->basis) &&
            same_bits(a.probes->sky.pixels, b.probes->sky.pixels) &&
            same_bits(a.probes->coefficients, b.probes->coefficients));
}

// Median wall time of read_pack(path), milliseconds.
double read_ms(const fs::path& path, int reads) {
    std::vector<double> ms;
    for (int i = 0; i < reads; ++i) {
        const auto start = std::chrono::steady_clock::now();
        const Pack pack = read_pack(path);
        ms.push_back(std::chrono::duration<double, std::milli>(
                         std::chrono::steady_clock::now() - start)
                         .count());
    }
    return bench::median(ms);
}

// xz -9e of the file, bytes; 0 where xz is not installed.
std::uintmax_t xz_bytes(const fs::path& path) {
    const fs::path out = path.string() + ".xz";
    const std::string command = "xz -9e -k -f -T1 '" + path.string() + "' 2>/dev/null";
    if (std::system(command.c_str()) != 0 || !fs::exists(out)) return 0;
    const std::uintmax_t bytes = fs::file_size(out);
    fs::remove(out);
    return bytes;
}

}  // namespace

// --help (bench_args.h): the usage lines of this file's head comment.
constexpr const char* kUsage =
    "usage: bench_pack_coding PACK.exr... [--reads=N] [--raw-bytes=B]\n(what it measures: the head "
    "of bench/bench_pack_coding.cpp; its figures: docs/)\n";

int main(int argc, char** argv) {
    if (sunlapse::bench::asked_for_help(argc, argv, kUsage)) return 0;
    int reads = 5;
    double raw_bytes = 0;
    std::vector<fs::path> packs;
    for (int i = 1; i < argc; ++i) {
        std::string value;
        if (bench::parse_flag(argv[i], "--reads", value))
            reads = std::max(1, std::atoi(value.c_str()));
        else if (bench::parse_flag(argv[i], "--raw-bytes", value))
            raw_bytes = std::atof(value.c_str());
        else
            packs.emplace_back(argv[i]);
    }
    if (packs.empty()) {
        std::fprintf(stderr, "usage: bench_pack_coding PACK.exr... [--reads=N] [--raw-bytes=B]\n");
        return 2;
    }
    try {
        const fs::path dir = fs::temp_directory_path() / ("bench_pack_coding_" +
                                                          std::to_string(::getpid()));
        fs::create_directories(dir);
        for (const fs::path& path : packs) {
            const Pack pack = read_pack(path);
            // What every way must read back, bit for bit (a version 1 file may
            // hold -0, which the writer stores as +0).
            const Pack expected = as_stored(pack);
            struct Way {
                const char* label;
                PackLayoutOptions options;
                fs::path file;
            };
            std::vector<Way> ways = {{"version 1 layout (half, ZIP per 16 rows)", {false, false}, {}},
                                     {"tiles alone", {false, true}, {}},
                                     {"version 2 (tiles + integer coding)", {true, true}, {}}};
            std::printf("%s: K %d, %d keyframes, %dx%d\n", path.c_str(), pack.components(),
                        pack.keyframes(), pack.width, pack.height);
            std::vector<std::uintmax_t> bytes;
            for (std::size_t w = 0; w < ways.size(); ++w) {
                ways[w].file = dir / ("way" + std::to_string(w) + ".pack.exr");
                write_pack(ways[w].file, pack, ways[w].options);
                if (!same_values(read_pack(ways[w].file), expected)) {
                    std::fprintf(stderr, "%s: %s does not read back to the same values\n",
                                 path.c_str(), ways[w].label);
                    return 1;
                }
                bytes.push_back(fs::file_size(ways[w].file));
                std::printf("  %-44s %10ju bytes", ways[w].label, bytes.back());
                if (raw_bytes > 0) std::printf("  %6.3f %% of raw", 100.0 * double(bytes.back()) / raw_bytes);
                std::printf("  read_pack %.1f ms\n", read_ms(ways[w].file, reads));
            }
            const std::uintmax_t xz = xz_bytes(ways[0].file);
            if (xz > 0) {
                std::printf("  %-44s %10ju bytes", "xz -9e of the version 1 file", xz);
                if (raw_bytes > 0) std::printf("  %6.3f %% of raw", 100.0 * double(xz) / raw_bytes);
                std::printf("\n");
            }
            std::printf("  ratio version 2 / version 1 layout: %.3f", double(bytes[2]) / double(bytes[0]));
            if (xz > 0) std::printf("; version 2 / xz -9e: %.3f", double(bytes[2]) / double(xz));
            std::printf("\n");
            for (const Way& way : ways) fs::remove(way.file);
        }
        fs::remove_all(dir);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    return 0;
}
