// The cubemap mode's frames (spec "mode": "cubemap"; docs/cubemap.md): the
// camera turns but does not move, so every stored image is the six 90-degree
// faces seen from the named camera's position, as one vertical strip of
// width N and height 6N. Face i fills rows [i N, (i+1) N), row 0 at the top.
//
// Face i has forward F_i and up U_i in glTF world axes (+X east, +Y up,
// -Z north); right R_i = cross(F_i, U_i). Pixel (x, y) of face i (y = 0 at
// the face's top row) sees the direction
//     d = normalize(F_i + u R_i + v U_i),  u = 2 (x + 0.5) / N - 1,
//                                          v = 1 - 2 (y + 0.5) / N.
// The bake (bake_scripts/blender_cubemap.py) renders exactly these faces;
// this header is the contract in code, for the runtime and the tests.
#pragma once

#include <array>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <numbers>

namespace sunlapse {

inline constexpr int kCubeFaces = 6;

struct CubeFace {
    glm::dvec3 forward, up;
    glm::dvec3 right() const { return glm::cross(forward, up); }
};

// The faces in strip order (+X, -X, +Y, -Y, +Z, -Z). Looking straight up
// (+Y) the image's up is +Z, straight down (-Y) it is -Z.
inline constexpr std::array<CubeFace, kCubeFaces> kCubeFaceAxes{{
    {{1, 0, 0}, {0, 1, 0}},
    {{-1, 0, 0}, {0, 1, 0}},
    {{0, 1, 0}, {0, 0, 1}},
    {{0, -1, 0}, {0, 0, -1}},
    {{0, 0, 1}, {0, 1, 0}},
    {{0, 0, -1}, {0, 1, 0}},
}};

// The unit direction pixel (x, y) of face `face` sees, for faces of N pixels.
inline glm::dvec3 cube_face_direction(int face, double x, double y, int face_size) {
    const CubeFace& f = kCubeFaceAxes[std::size_t(face)];
    const double u = 2.0 * (x + 0.5) / face_size - 1.0;
    const double v = 1.0 - 2.0 * (y + 0.5) / face_size;
    return glm::normalize(f.forward + u * f.right() + v * f.up);
}

// The runtime's view direction from yaw and pitch in degrees: yaw 0 looks
// north (-Z), 90 east (+X); pitch up positive.
inline glm::dvec3 yaw_pitch_direction(double yaw_degrees, double pitch_degrees) {
    const double yaw = yaw_degrees * std::numbers::pi / 180.0,
                 pitch = pitch_degrees * std::numbers::pi / 180.0;
    return {std::sin(yaw) * std::cos(pitch), std::sin(pitch), -std::cos(yaw) * std::cos(pitch)};
}

}  // namespace sunlapse
