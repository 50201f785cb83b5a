#include "sunlapse/noise_floor.h"

#include <algorithm>
#include <cmath>

namespace sunlapse {

NoiseFloor denoise_to_reference(const std::vector<Image*>& frames,
                                const StreamingOptions& streaming) {
    NoiseFloor floor;
    const int T = int(frames.size());
    floor.frames = T;
    floor.frame_noise_rms.assign(std::size_t(T), 0.0);
    if (T < kMinFramesForNoise) {
        floor.reason = std::to_string(T) + " usable frames, fewer than " +
                       std::to_string(kMinFramesForNoise) +
                       " needed to estimate the noise floor: judged against the frames as baked";
        floor.signal_components = T;
        return floor;
    }
    const std::size_t N = frames[0]->pixels.size();
    const TileSource source =
        image_columns(std::vector<const Image*>(frames.begin(), frames.end()));
    const TemporalSpectrum spectrum = temporal_spectrum(N, T, source, false, streaming);
    std::vector<double> tail(spectrum.eigenvalues.begin() + T / 2, spectrum.eigenvalues.end());
    std::nth_element(tail.begin(), tail.begin() + std::ptrdiff_t(tail.size() / 2), tail.end());
    floor.tail_median = tail[tail.size() / 2];
    const double edge = 1.0 + std::sqrt(double(T) / double(N));
    floor.threshold = kNoiseMargin * floor.tail_median * edge * edge;
    int K = 0;
    while (K < T && spectrum.eigenvalues[K] > floor.threshold) ++K;
    K = std::max(K, 1);
    floor.signal_components = K;
    if (K >= T / 2) {
        floor.reason = std::to_string(K) + " of " + std::to_string(T) +
                       " components stand above the estimated floor: no clear noise floor, "
                       "judged against the frames as baked";
        floor.signal_components = T;
        return floor;
    }
    const TemporalBasis basis = temporal_basis(spectrum, K, source, streaming);
    std::vector<float> projected(N);
    for (int t = 0; t < T; ++t) {
        std::fill(projected.begin(), projected.end(), 0.0f);
        for (int k = 0; k < K; ++k) {
            const float c = basis.coefficients[std::size_t(k) * T + t];
            const std::vector<float>& b = basis.basis[k];
            for (std::size_t r = 0; r < N; ++r) projected[r] += c * b[r];
        }
        std::vector<float>& x = frames[t]->pixels;
        double residual = 0;
        for (std::size_t r = 0; r < N; ++r) {
            const double d = double(x[r]) - double(projected[r]);
            residual += d * d;
        }
        x = projected;
        floor.frame_noise_rms[t] = std::sqrt(residual / double(N));
    }
    floor.applied = true;
    floor.reason = "reference = projection onto " + std::to_string(K) + " of " + std::to_string(T) +
                   " temporal components above the noise floor";
    return floor;
}

}  // namespace sunlapse
