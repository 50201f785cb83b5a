#include "sunlapse/probes.h"

#include <cassert>
#include <cmath>
#include <cstdio>

#include "sunlapse/error.h"

namespace sunlapse {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string frame_file(const char* folder, int frame_index) {
    char name[48];
    std::snprintf(name, sizeof name, "probes/%s/%04d.exr", folder, frame_index);
    return name;
}

}  // namespace

glm::dvec3 ProbeGrid::position(int probe) const {
    const int i = probe % counts[0];
    const int j = (probe / counts[0]) % counts[1];
    const int k = probe / (counts[0] * counts[1]);
    return origin + glm::dvec3(i, j, k) * spacing_m;
}

ProbeGrid probe_grid_in_bounds(const glm::dvec3& bounds_min, const glm::dvec3& bounds_max,
                               double spacing_m) {
    assert(spacing_m > 0 && "probe_grid_in_bounds: spacing must be positive");
    ProbeGrid grid;
    long total = 1;
    for (int a = 0; a < 3; ++a) {
        const double extent = std::max(0.0, bounds_max[a] - bounds_min[a]);
        const long cells = std::max(1L, std::lround(extent / spacing_m));
        total *= cells;
        if (total > kMaxProbes) break;
        grid.counts[a] = int(cells);
        grid.spacing_m[a] = extent > 0 ? extent / double(cells) : spacing_m;
        grid.origin[a] = bounds_min[a] + 0.5 * (extent > 0 ? grid.spacing_m[a] : 0.0);
    }
    if (total > kMaxProbes) {
        char what[200];
        std::snprintf(what, sizeof what,
                      "a spacing of %g m makes more than %d probes in the scene's bounds "
                      "(%.3g x %.3g x %.3g m); use a larger spacing",
                      spacing_m, kMaxProbes, bounds_max.x - bounds_min.x,
                      bounds_max.y - bounds_min.y, bounds_max.z - bounds_min.z);
        throw Error(what);
    }
    return grid;
}

std::string probe_indirect_path(int frame_index) {
    return frame_file("indirect", frame_index);
}

std::array<float, kProbeShCoefficients> sh_basis(const glm::vec3& d) {
    // Polar axis +Y (up): the usual z of the formulas is our y, and the
    // azimuthal pair (x, y) is our (x, z).
    const float x = d.x, y = d.z, z = d.y;
    return {0.282095f,
            0.488603f * y,
            0.488603f * z,
            0.488603f * x,
            1.092548f * x * y,
            1.092548f * y * z,
            0.315392f * (3.0f * z * z - 1.0f),
            1.092548f * x * z,
            0.546274f * (x * x - y * y)};
}

glm::vec3 sh_evaluate(const ShCoefficients& c, const glm::vec3& d) {
    const auto y = sh_basis(d);
    glm::vec3 sum(0.0f);
    for (int i = 0; i < kProbeShCoefficients; ++i) sum += c[std::size_t(i)] * y[std::size_t(i)];
    return sum;
}

glm::vec3 probe_tile_direction(int x, int y, int width, int height) {
    const double theta = kPi * (double(y) + 0.5) / double(height);
    const double phi = 2.0 * kPi * (double(x) + 0.5) / double(width);
    return glm::vec3(float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)),
                     float(std::sin(theta) * std::sin(phi)));
}

double probe_tile_solid_angle(int y, int width, int height) {
    const double theta0 = kPi * double(y) / double(height);
    const double theta1 = kPi * double(y + 1) / double(height);
    return (std::cos(theta0) - std::cos(theta1)) * 2.0 * kPi / double(width);
}

ShCoefficients fit_probe_tile(const Image& strip, int probe, int width, int height) {
    assert(strip.channels >= 3 && strip.height == height && (probe + 1) * width <= strip.width &&
           "fit_probe_tile: the strip does not hold this probe's tile");
    constexpr int n = kProbeShCoefficients;
    // Normal equations M c = b of the weighted least squares, in double.
    double m[n][n] = {};
    double b[n][3] = {};
    for (int y = 0; y < height; ++y) {
        const double w = probe_tile_solid_angle(y, width, height);
        for (int x = 0; x < width; ++x) {
            const auto basis = sh_basis(probe_tile_direction(x, y, width, height));
            for (int i = 0; i < n; ++i) {
                for (int j = 0; j < n; ++j) m[i][j] += w * basis[i] * basis[j];
                for (int c = 0; c < 3; ++c)
                    b[i][c] += w * basis[i] * strip.at(probe * width + x, y, c);
            }
        }
    }
    // Gauss-Jordan with partial pivoting; M is symmetric positive definite
    // for any tile of at least 3 rows and 5 columns.
    for (int col = 0; col < n; ++col) {
        int pivot = col;
        for (int r = col + 1; r < n; ++r)
            if (std::abs(m[r][col]) > std::abs(m[pivot][col])) pivot = r;
        for (int j = 0; j < n; ++j) std::swap(m[col][j], m[pivot][j]);
        for (int c = 0; c < 3; ++c) std::swap(b[col][c], b[pivot][c]);
        const double inv = 1.0 / m[col][col];
        for (int r = 0; r < n; ++r) {
            if (r == col) continue;
            const double f = m[r][col] * inv;
            if (f == 0) continue;
            for (int j = 0; j < n; ++j) m[r][j] -= f * m[col][j];
            for (int c = 0; c < 3; ++c) b[r][c] -= f * b[col][c];
        }
    }
    ShCoefficients out;
    for (int i = 0; i < n; ++i)
        out[std::size_t(i)] =
            glm::vec3(float(b[i][0] / m[i][i]), float(b[i][1] / m[i][i]), float(b[i][2] / m[i][i]));
    return out;
}

}  // namespace sunlapse
