#include "sunlapse/lookup_modes.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <sstream>

#include "sunlapse/error.h"

namespace sunlapse {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string point_text(const glm::vec3& p) {
    std::ostringstream s;
    s << p.x << "," << p.y << "," << p.z;
    return s.str();
}

bool finite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

CameraView view_of_camera(const GltfCamera& camera) {
    CameraView v;
    v.eye_m = camera.position();
    const glm::vec3 forward = -glm::normalize(glm::vec3(camera.world[2]));
    v.target_m = v.eye_m + forward;
    v.yfov_deg = float(double(camera.yfov_radians) * 180.0 / kPi);
    return v;
}

glm::mat4 camera_to_world(const CameraView& view) {
    const glm::vec3 forward = glm::normalize(view.target_m - view.eye_m);
    // Within ~0.8 degrees of the vertical, +Y as up is ill-conditioned.
    glm::vec3 up(0, 1, 0);
    if (forward.y > 0.9999f) up = glm::vec3(0, 0, 1);
    if (forward.y < -0.9999f) up = glm::vec3(0, 0, -1);
    // glm::lookAt is world-to-camera; its inverse places the camera.
    return glm::inverse(glm::lookAt(view.eye_m, view.eye_m + forward, up));
}

glm::vec2 yaw_pitch_of_direction(const glm::vec3& direction) {
    const glm::vec3 d = glm::normalize(direction);
    double yaw = std::atan2(double(d.x), double(-d.z)) * 180.0 / kPi;
    if (yaw < 0) yaw += 360.0;
    const double pitch = std::asin(std::clamp(double(d.y), -1.0, 1.0)) * 180.0 / kPi;
    return glm::vec2(float(yaw), float(pitch));
}

IndirectLookup lookup_for_pack(const Pack& pack, IndirectLookup requested) {
    if (pack.mode == "screen") {
        if (requested != IndirectLookup::ScreenPca && requested != IndirectLookup::ScreenTwoFrame)
            throw Error("a screen-mode pack is looked up by screen position; lookup " +
                        std::to_string(int(requested)) + " is for another mode");
        return requested;
    }
    if (requested == IndirectLookup::ScreenTwoFrame)
        throw Error(
            "the paper's two-frame path (--paper-path) needs a screen-mode pack; this "
            "pack's mode is '" +
            pack.mode + "'");
    if (pack.mode == "cubemap") return IndirectLookup::Cubemap;
    if (pack.mode == "atlas") return IndirectLookup::Atlas;
    throw Error("the pack's mode is '" + pack.mode +
                "'; the runtime draws screen, cubemap and atlas");
}

void check_view_for_mode(const std::string& mode, const GltfCamera& named, const CameraView& view) {
    const CameraView baked = view_of_camera(named);
    if (!finite(view.eye_m) || !finite(view.target_m) || !std::isfinite(view.yfov_deg))
        throw Error("the view has a non-finite eye, target or field of view");
    if (!(view.yfov_deg > 0.0f && view.yfov_deg < 180.0f))
        throw Error("field of view " + std::to_string(view.yfov_deg) +
                    " degrees: expected more than 0 and less than 180");
    if (glm::length(view.target_m - view.eye_m) < 1e-6f)
        throw Error("the view's target " + point_text(view.target_m) +
                    " is its eye: there is no direction to look in");
    const float moved_m = glm::length(view.eye_m - baked.eye_m);
    const glm::vec3 a = glm::normalize(view.target_m - view.eye_m);
    const glm::vec3 b = glm::normalize(baked.target_m - baked.eye_m);
    if (mode == "screen") {
        // The images are the named camera's renders: any other view would
        // paste them where they do not belong.
        const bool same = moved_m < 1e-4f && glm::dot(a, b) > 1.0f - 1e-6f &&
                          std::abs(view.yfov_deg - baked.yfov_deg) < 1e-3f;
        if (!same)
            throw Error("a screen-mode pack holds renders of camera '" + named.name +
                        "' and draws only that view; --eye, --target, --yfov, --yaw and --pitch "
                        "need a cubemap or atlas pack");
        return;
    }
    if (mode == "cubemap") {
        // The faces were rendered from one point; light seen from elsewhere
        // would come from the wrong places (parallax).
        const float tolerance_m = 1e-4f * std::max(1.0f, glm::length(baked.eye_m));
        if (moved_m > tolerance_m)
            throw Error("a cubemap pack was baked at camera '" + named.name + "''s position " +
                        point_text(baked.eye_m) + " and may turn there but not move; the eye " +
                        point_text(view.eye_m) + " is " + std::to_string(moved_m) +
                        " m away (use --yaw/--pitch, or an atlas pack for a free camera)");
    }
}

void check_scene_for_mode(const std::string& mode, const GltfScene& scene,
                          const std::string& where) {
    if (mode != "atlas") return;
    for (const GltfMesh& mesh : scene.meshes)
        if (!mesh.positions.empty() && mesh.uv1.size() != mesh.positions.size())
            throw Error(where + ": mesh '" + mesh.name +
                        "' has no TEXCOORD_1; an atlas pack is looked up by those lightmap UVs "
                        "(use the scene the atlas bake wrote, scene_atlas.glb)");
}

OutputSize default_output_size(const Pack& pack) {
    if (pack.mode == "cubemap") return {pack.width, pack.width};
    if (pack.mode == "atlas") return {640, 480};
    return {pack.width, pack.height};
}

bool mode_allows_any_aspect(const std::string& mode) {
    return mode == "cubemap" || mode == "atlas";
}

std::string output_size_problem(const std::string& mode, int pack_width, int pack_height, int width,
                                int height) {
    constexpr int kLargest = 16384;
    if (width <= 0 || height <= 0 || width > kLargest || height > kLargest)
        return size_text(width, height) + " is not between 1x1 and " +
               size_text(kLargest, kLargest);
    const double aspect = double(width) / height, pack_aspect = double(pack_width) / pack_height;
    if (!mode_allows_any_aspect(mode) && std::abs(aspect / pack_aspect - 1.0) > 0.01)
        return size_text(width, height) + " does not keep the pack's aspect (" +
               size_text(pack_width, pack_height) +
               "): screen-mode images are renders of its camera at that shape";
    return "";
}

ViewerSizes viewer_sizes(const std::string& mode, int pack_width, int pack_height, int fb_width,
                         int fb_height) {
    ViewerSizes s;
    s.display_width = std::max(fb_width, 1);
    s.display_height = std::max(fb_height, 1);
    if (!mode_allows_any_aspect(mode)) {
        const double aspect = double(pack_width) / double(pack_height);
        s.display_height = std::max(int(std::lround(s.display_width / aspect)), 1);
        if (s.display_height > fb_height) {
            s.display_height = std::max(fb_height, 1);
            s.display_width = std::max(int(std::lround(s.display_height * aspect)), 1);
        }
    }
    s.render_width = s.display_width;
    s.render_height = s.display_height;
    if (!output_size_problem(mode, pack_width, pack_height, s.render_width, s.render_height)
             .empty())
        s.render_width = pack_width, s.render_height = pack_height;
    return s;
}

CubeFacePosition cube_face_position(const glm::vec3& d, int face_size) {
    const glm::vec3 a = glm::abs(d);
    CubeFacePosition out;
    if (a.x >= a.y && a.x >= a.z)
        out.face = d.x >= 0 ? 0 : 1;
    else if (a.y >= a.z)
        out.face = d.y >= 0 ? 2 : 3;
    else
        out.face = d.z >= 0 ? 4 : 5;
    // d = s (F + u R + v U) for some s > 0: divide by d's component along F.
    const CubeFace& f = kCubeFaceAxes[std::size_t(out.face)];
    const glm::vec3 forward(f.forward), up(f.up), right(f.right());
    const float along = glm::dot(d, forward);
    const float u = glm::dot(d, right) / along;
    const float v = glm::dot(d, up) / along;
    const float n = float(face_size);
    out.position = glm::vec2(0.5f * (u + 1.0f) * n, 0.5f * (1.0f - v) * n);
    return out;
}

}  // namespace sunlapse
