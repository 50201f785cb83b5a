// What differs between the pack's three modes at run time (pure: no GL):
// where each looks its light up, which cameras each allows, and the
// cubemap strip's face geometry. docs/runtime-modes.md has the contracts.
//
//   screen   the basis images are renders of the named camera: looked up at
//            the pixel; the view cannot change.
//   cubemap  six 90-degree faces around the named camera's position, stored
//            as a vertical strip N x 6N (face i in rows [iN, (i+1)N), row 0 at
//            the top): looked up by view direction; the camera turns but does
//            not move.
//   atlas    a lightmap over the scene's TEXCOORD_1, values per unit albedo:
//            looked up at the fragment's uv1 and multiplied by its albedo; any
//            camera.
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <string>

#include "sunlapse/cubemap.h"
#include "sunlapse/gltf.h"
#include "sunlapse/pack.h"
#include "sunlapse/uniforms.h"

namespace sunlapse {

// A camera by where it is and where it looks (glTF world axes, metres).
struct CameraView {
    glm::vec3 eye_m{0.0f};
    glm::vec3 target_m{0.0f, 0.0f, -1.0f};
    float yfov_deg = 45.0f;  // vertical field of view
};

// The named camera as a view: its position, a point 1 m along its -Z, its yfov.
CameraView view_of_camera(const GltfCamera& camera);
// Camera-to-world (the camera looks down its local -Z): up is +Y, except when
// looking (nearly) straight up or down, where it is the cube faces' up (+Z
// looking up, -Z looking down), so every direction has one well-defined view.
glm::mat4 camera_to_world(const CameraView& view);

// The inverse of yaw_pitch_direction() (sunlapse/cubemap.h), for the
// viewer's readout: yaw in [0, 360), pitch in [-90, 90].
glm::vec2 yaw_pitch_of_direction(const glm::vec3& direction);

// The lookup a pack's mode draws with. `requested` matters for screen packs
// only (ScreenPca or the paper's ScreenTwoFrame); throws Error when a mode
// and a requested lookup do not go together.
IndirectLookup lookup_for_pack(const Pack& pack, IndirectLookup requested);

// Throws Error (one line, saying why) when `view` is not allowed for a pack of
// this mode ("screen", "cubemap", "atlas") drawn over camera `named`: screen packs allow no other
// view than the named camera's, cubemap packs only turning at its position (and any yfov), atlas
// packs anything with a finite eye != target and 0 < yfov < 180.
void check_view_for_mode(const std::string& mode, const GltfCamera& named, const CameraView& view);

// Throws Error naming the first mesh without TEXCOORD_1 when the pack is an
// atlas pack (its lightmap is looked up by them); the message starts with `where`.
void check_scene_for_mode(const std::string& mode, const GltfScene& scene,
                          const std::string& where);

// The output size when none is asked for: the pack's for screen packs, one
// face (N x N) for cubemap packs, 640 x 480 for atlas packs (the atlas's size
// says nothing about a screen).
struct OutputSize {
    int width = 0, height = 0;
};
OutputSize default_output_size(const Pack& pack);
// Whether the output may have another aspect than the pack's images.
bool mode_allows_any_aspect(const std::string& mode);
// Why a frame of width x height cannot be drawn from a pack of this mode and
// image size, or "" when it can: it must be 1x1 to 16384x16384, and a screen
// pack's within 1 % of the pack's aspect (its images are renders of its
// camera at that shape). The text follows the size: "640x360 does not keep
// the pack's aspect (200x150)..." (render's --size and Renderer's
// set_output_size() both say it).
std::string output_size_problem(const std::string& mode, int pack_width, int pack_height, int width,
                                int height);

// The viewer's frame in a framebuffer of fb_width x fb_height (both > 0):
// where it is shown (a screen pack at its aspect, letterboxed; the other
// modes fill it) and the size it is rendered at, the display's, or the
// pack's own where a window a few dozen pixels small cannot hold the pack's
// aspect to output_size_problem()'s 1 % in whole pixels (the display then
// scales it). The viewer quit on such a window.
struct ViewerSizes {
    int display_width = 1, display_height = 1;
    int render_width = 1, render_height = 1;
};
ViewerSizes viewer_sizes(const std::string& mode, int pack_width, int pack_height, int fb_width,
                         int fb_height);

// ---- The cubemap strip: the faces are sunlapse/cubemap.h's (the contract in
// code, shared with the bake); this is the inverse the lookup needs ----

// The face whose forward axis is d's largest component, and the continuous
// position in that face in pixel units with pixel centres at +0.5 (x, y in
// [0, N], y from the face's top): (x+0.5, y+0.5) for the pixel
// cube_face_direction(face, x, y, N) of sunlapse/cubemap.h. Ties between
// faces go to the lower index.
struct CubeFacePosition {
    int face = 0;
    glm::vec2 position{0.0f};
};
CubeFacePosition cube_face_position(const glm::vec3& direction, int face_size);

}  // namespace sunlapse
