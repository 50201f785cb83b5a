// PCA over time, sunlapse against numpy (OpenBLAS) on the same float32 matrix,
// in one command. 288 frames x 800x600 RGB, synthetic low-rank plus noise,
// written once to a scratch file that both sides read: numpy loads it whole
// (what a numpy importer would hold), sunlapse streams it tile by tile (what
// the importer does with frames on disk). Both then do exactly
//   G = X^T X,  eigendecomposition of G,  B = X V_K (K = 20).
// Prints wall time and peak memory ratios, and the Gram accumulation's
// achieved GFLOP/s against this machine's peak.
//
//     build/bin/bench_pca [--frames 288] [--width 800] [--height 600] [--components 20]
//
// The numpy peer runs as `env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE /usr/bin/python3
// bench/pca_numpy.py ...`: those variables (set on this machine for old
// OpenBLAS builds) are cleared for that command alone.
#include <fcntl.h>
#include <immintrin.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "bench_args.h"
#include "sunlapse/temporal_basis.h"

namespace fs = std::filesystem;
using namespace sunlapse;

namespace {

double now_seconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

// Cheap reproducible noise in [-1, 1): a 64-bit mix of the element's index.
float noise_at(std::uint64_t i) {
    i += 0x9E3779B97F4A7C15ull;
    i = (i ^ (i >> 30)) * 0xBF58476D1CE4E5B9ull;
    i = (i ^ (i >> 27)) * 0x94D049BB133111EBull;
    i ^= i >> 31;
    return float(i >> 40) / float(1 << 23) - 1.0f;
}

// X(r, t) = sum_j U_j(r) W_j(t) + 0.01 noise: five smooth components over the day.
void generate_tile(std::size_t begin, std::size_t rows, int T, float* tile) {
    for (int t = 0; t < T; ++t) {
        const float day = float(t) / float(T);
        const float w[5] = {1.0f, std::sin(3.14159f * day), std::cos(6.2832f * day),
                            0.3f * std::sin(9.42f * day), 0.1f * std::cos(12.56f * day)};
        for (std::size_t r = 0; r < rows; ++r) {
            const float u = float((begin + r) % 4801) / 4801.0f;
            float value = w[0] * (0.5f + u) + w[1] * u * u + w[2] * (1.0f - u) +
                          w[3] * std::sqrt(u) + w[4] * (u > 0.5f ? 1.0f : 0.0f);
            value += 0.01f * noise_at((begin + r) * std::uint64_t(T) + std::uint64_t(t));
            tile[std::size_t(t) * rows + r] = value;
        }
    }
}

std::size_t peak_rss_bytes() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return std::size_t(usage.ru_maxrss) * 1024;
}

// This machine's float peak, measured rather than read off /proc/cpuinfo
// (whose "cpu MHz" is the base clock here: 2.1 GHz x 32 flop/cycle x 2 cores
// said 134 GFLOP/s, and OpenBLAS's SSYRK reached 149): every core runs
// independent 8-wide fused multiply-adds from registers, 12 chains deep (more
// than the FMA latency times its two pipes), for about 0.3 s.
__attribute__((target("avx2,fma"))) double fma_loop_flops(long iterations) {
    __m256 acc[12];
    for (int i = 0; i < 12; ++i) acc[i] = _mm256_set1_ps(float(i) * 1e-3f);
    const __m256 a = _mm256_set1_ps(0.999999f), b = _mm256_set1_ps(1e-7f);
    for (long n = 0; n < iterations; ++n) {
#pragma GCC unroll 12
        for (int i = 0; i < 12; ++i) acc[i] = _mm256_fmadd_ps(acc[i], a, b);
    }
    __m256 sum = acc[0];
    for (int i = 1; i < 12; ++i) sum = _mm256_add_ps(sum, acc[i]);
    alignas(32) float lanes[8];
    _mm256_store_ps(lanes, sum);
    volatile float sink = lanes[0];  // keeps the loop
    (void)sink;
    return double(iterations) * 12 * 8 * 2;
}

double measured_peak_gflops(int cores) {
    if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) return 0;
    const long iterations = 30'000'000;
    std::vector<std::thread> pool;
    std::vector<double> flops(std::size_t(cores), 0.0);
    const double start = now_seconds();
    for (int c = 0; c < cores; ++c)
        pool.emplace_back([&, c] { flops[std::size_t(c)] = fma_loop_flops(iterations); });
    for (std::thread& t : pool) t.join();
    const double seconds = now_seconds() - start;
    double total = 0;
    for (double f : flops) total += f;
    return total / seconds / 1e9;
}

}  // namespace

// --help (bench_args.h): the usage lines of this file's head comment.
constexpr const char* kUsage =
    "usage: bench_pca [--frames 288] [--width 800] [--height 600] [--components 20]\n(what it "
    "measures: the head of bench/bench_pca.cpp; its figures: docs/)\n";

int main(int argc, char** argv) {
    if (sunlapse::bench::asked_for_help(argc, argv, kUsage)) return 0;
    int T = 288, width = 800, height = 600, K = 20;
    if (!sunlapse::bench::parse_count_flags(
            argc, argv,
            {{"--frames", &T}, {"--width", &width}, {"--height", &height}, {"--components", &K}},
            kUsage))
        return 2;
    const std::size_t N = std::size_t(width) * height * 3;
    const int cores = int(std::thread::hardware_concurrency());
    StreamingOptions streaming;
    streaming.threads = cores;
    streaming.tile_rows = 4096;
    const fs::path dir =
        fs::temp_directory_path() / ("sunlapse-bench-pca-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const fs::path file = dir / "X.bin";

    // The matrix, tile-major (each tile column-major), written once.
    {
        std::ofstream out(file, std::ios::binary);
        std::vector<float> tile(streaming.tile_rows * std::size_t(T));
        for (std::size_t begin = 0; begin < N; begin += streaming.tile_rows) {
            const std::size_t rows = std::min(streaming.tile_rows, N - begin);
            generate_tile(begin, rows, T, tile.data());
            out.write(reinterpret_cast<const char*>(tile.data()),
                      std::streamsize(rows * T * sizeof(float)));
        }
    }
    std::printf("matrix: %zu x %d float32 (%.2f GB), K = %d, %d threads\n", N, T,
                double(N) * T * 4 / 1e9, K, cores);

    // sunlapse: stream the file in tiles (pread, so threads read independently).
    const int fd = ::open(file.c_str(), O_RDONLY);
    const TileSource source = [&](std::size_t begin, std::size_t rows, float* tile) {
        const std::size_t bytes = rows * std::size_t(T) * sizeof(float);
        const off_t offset =
            off_t(begin * std::size_t(T) * sizeof(float));  // tiles are uniform but the last
        std::size_t done = 0;
        while (done < bytes) {
            const ssize_t n = ::pread(fd, reinterpret_cast<char*>(tile) + done, bytes - done,
                                      offset + off_t(done));
            if (n <= 0) std::abort();
            done += std::size_t(n);
        }
    };
    // Warm the page cache for both sides alike (numpy reads the same file before timing).
    {
        std::vector<float> tile(streaming.tile_rows * std::size_t(T));
        for (std::size_t b = 0; b < N; b += streaming.tile_rows)
            source(b, std::min(streaming.tile_rows, N - b), tile.data());
    }

    const double t0 = now_seconds();
    const std::vector<double> gram = gram_matrix(N, T, source, streaming);
    const double gram_s = now_seconds() - t0;
    const double t1 = now_seconds();
    const TemporalSpectrum spectrum = temporal_spectrum(N, T, source, false, streaming);
    const TemporalBasis basis = temporal_basis(spectrum, K, source, streaming);
    const double ours_s = now_seconds() - t1;
    const std::size_t ours_peak = peak_rss_bytes();
    ::close(fd);

    // Debian's python3 (python3-numpy on OpenBLAS), not whatever python3 is first on PATH.
    const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    const std::string command = "env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE " + python + " '" +
                                std::string(SUNLAPSE_SOURCE_ROOT) + "/bench/pca_numpy.py' '" +
                                file.string() + "' " + std::to_string(N) + " " + std::to_string(T) +
                                " " + std::to_string(K) + " " + std::to_string(streaming.tile_rows);
    std::string output;
    if (FILE* pipe = ::popen(command.c_str(), "r")) {
        char buffer[4096];
        while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) output.append(buffer, n);
        ::pclose(pipe);
    }
    fs::remove_all(dir);
    nlohmann::json numpy;
    try {
        numpy = nlohmann::json::parse(output);
    } catch (const std::exception&) {
        std::fprintf(stderr, "numpy peer failed: %s\n", output.c_str());
        return 1;
    }
    const double numpy_s = numpy["seconds"].get<double>();
    const double numpy_peak = numpy["peak_rss_bytes"].get<double>();
    // SYRK: each of the T(T+1)/2 distinct entries costs N multiply-adds.
    const double gram_flops = double(N) * T * (T + 1);
    std::printf("sunlapse: %.3f s (Gram pass alone %.3f s), peak RSS %.0f MB\n", ours_s, gram_s,
                ours_peak / 1e6);
    std::printf("numpy %s: %.3f s (X.T@X %.3f s, eigh %.3f s), peak RSS %.0f MB\n",
                numpy["numpy"].get<std::string>().c_str(), numpy_s,
                numpy["gram_seconds"].get<double>(), numpy["eigh_seconds"].get<double>(),
                numpy_peak / 1e6);
    std::printf("wall-time ratio sunlapse/numpy: %.2f (goal <= 1.0)\n", ours_s / numpy_s);
    std::printf("peak-memory ratio sunlapse/numpy: %.3f (goal <= 0.25)\n",
                double(ours_peak) / numpy_peak);
    const double peak = measured_peak_gflops(cores);
    if (peak > 0)
        std::printf(
            "Gram accumulation: %.1f GFLOP/s achieved, machine peak %.0f GFLOP/s (measured: "
            "8-wide FMAs from registers on %d cores) = %.0f %%\n",
            gram_flops / gram_s / 1e9, peak, cores, 100.0 * gram_flops / gram_s / 1e9 / peak);
    else
        std::printf("Gram accumulation: %.1f GFLOP/s achieved (no AVX2 FMA to measure a peak)\n",
                    gram_flops / gram_s / 1e9);
    std::printf("check: top eigenvalue sunlapse %.6g, numpy %.6g (relative difference %.2g)\n",
                spectrum.eigenvalues[0], numpy["top_eigenvalue"].get<double>(),
                std::abs(spectrum.eigenvalues[0] - numpy["top_eigenvalue"].get<double>()) /
                    spectrum.eigenvalues[0]);
    (void)basis;
    (void)gram;
    return 0;
}
