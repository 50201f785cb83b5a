// Sequences X (N x T) for the PCA-over-time tests (PcaTest, WeightedPcaTest):
// held column-major and served in tiles as a bake's frames would be.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "sunlapse/temporal_basis.h"

namespace sunlapse::test {

struct Sequence {
    std::size_t rows = 0;
    int frames = 0;
    std::vector<float> x;  // [t * rows + r]
    TileSource source() const {
        return [this](std::size_t begin, std::size_t count, float* tile) {
            for (int t = 0; t < frames; ++t)
                std::copy(x.begin() + std::ptrdiff_t(t * rows + begin),
                          x.begin() + std::ptrdiff_t(t * rows + begin + count),
                          tile + std::size_t(t) * count);
        };
    }
    float at(std::size_t r, int t) const { return x[std::size_t(t) * rows + r]; }
};

// Three random images mixed on three smooth curves: rank 3 exactly.
inline Sequence rank3(std::size_t rows, int frames) {
    Sequence s{rows, frames, std::vector<float>(rows * std::size_t(frames))};
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<float> images(rows * 3);
    for (float& v : images) v = u(rng);
    for (int t = 0; t < frames; ++t) {
        const float a = std::sin(0.1f * t) + 1.5f, b = 0.02f * t, c = std::cos(0.3f * t);
        for (std::size_t r = 0; r < rows; ++r)
            s.x[t * rows + r] = a * images[r] + b * images[rows + r] + c * images[2 * rows + r];
    }
    return s;
}

}  // namespace sunlapse::test
