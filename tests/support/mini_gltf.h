// A glTF small enough to write by hand: one named camera node and nothing
// else, so spec and plan tests do not depend on the demo scene.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace sunlapse::test {

inline void write_camera_only_gltf(const std::filesystem::path& path,
                                   const std::string& camera_name) {
    std::ofstream out(path);
    out << R"({"asset": {"version": "2.0"},
 "scenes": [{"nodes": [0]}], "scene": 0,
 "nodes": [{"name": ")"
        << camera_name << R"(", "camera": 0, "translation": [0, 1.5, 4]}],
 "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "aspectRatio": 1.333}}]}
)";
}

}  // namespace sunlapse::test
