// How the viewer's camera follows the keys and the mouse, per pack mode
// (pure: no GL, no GLFW; the viewer feeds it GLFW's input or a script):
//   atlas    a free camera: W/S forward and back along the view direction,
//            A/D left and right, shift faster; mouse looks around.
//   cubemap  the mouse turns the camera at the named camera's position; keys
//            do not move it (the faces were rendered from that one point).
//   screen   nothing moves: the pack's images are the named camera's.
#pragma once

#include <glm/vec2.hpp>
#include <string>
#include <vector>

#include "sunlapse/lookup_modes.h"

namespace sunlapse {

// One frame's input.
struct ViewInput {
    bool forward = false, back = false, left = false, right = false;
    bool fast = false;        // shift
    glm::vec2 look_px{0.0f};  // mouse motion while looking, pixels (x right, y down)
};

struct ViewControls {
    float speed_m_per_s = 2.0f;      // walking speed
    float fast_factor = 4.0f;        // with shift
    float degrees_per_pixel = 0.2f;  // mouse look
};

// The view after `seconds` of `input`. Yaw and pitch follow the contract's
// direction (yaw_pitch_direction(), cubemap.h); pitch stops at +-89 degrees so
// that up stays defined. Screen mode, and input that neither turns nor walks,
// return `view` unchanged.
CameraView moved_view(const CameraView& view, const std::string& mode, const ViewInput& input,
                      double seconds, const ViewControls& controls = {});

// A scripted run's input (tests, figures): comma-separated steps, each
// KEYS@FRAMES (KEYS: w, a, s, d, shift joined by '+') or look=DX/DY@FRAMES
// (mouse pixels per frame), e.g. "w+shift@10,look=40/0@5". Throws Error
// naming the step that is wrong. Returns one ViewInput per frame.
std::vector<ViewInput> parse_view_script(const std::string& text);

// A scripted frame lasts this long whatever the machine's frame rate, so a
// script moves the camera the same distance everywhere.
inline constexpr double kScriptedFrameSeconds = 1.0 / 30.0;

}  // namespace sunlapse
