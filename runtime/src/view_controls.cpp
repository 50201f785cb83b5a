#include "sunlapse/view_controls.h"

#include <algorithm>
#include <glm/geometric.hpp>
#include <sstream>

#include "sunlapse/error.h"

namespace sunlapse {

CameraView moved_view(const CameraView& view, const std::string& mode, const ViewInput& input,
                      double seconds, const ViewControls& controls) {
    if (mode == "screen") return view;
    // No input, no change: the view stays what it is, a named camera's own
    // pitch (beyond the +-89 degrees below) included.
    const bool walks =
        mode == "atlas" && (input.forward != input.back || input.left != input.right);
    if (input.look_px == glm::vec2(0.0f) && !walks) return view;
    CameraView out = view;
    glm::vec2 yaw_pitch = yaw_pitch_of_direction(view.target_m - view.eye_m);
    // Mouse right turns right (yaw grows eastward from north), mouse down looks down.
    yaw_pitch.x += input.look_px.x * controls.degrees_per_pixel;
    yaw_pitch.y =
        std::clamp(yaw_pitch.y - input.look_px.y * controls.degrees_per_pixel, -89.0f, 89.0f);
    const glm::vec3 forward(yaw_pitch_direction(yaw_pitch.x, yaw_pitch.y));
    if (mode == "atlas") {
        const glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0, 1, 0)));
        glm::vec3 step(0.0f);
        step += forward * (float(input.forward) - float(input.back));
        step += right * (float(input.right) - float(input.left));
        if (glm::length(step) > 0.0f) {
            const float speed = controls.speed_m_per_s * (input.fast ? controls.fast_factor : 1.0f);
            out.eye_m += glm::normalize(step) * speed * float(seconds);
        }
    }
    out.target_m = out.eye_m + forward;
    return out;
}

std::vector<ViewInput> parse_view_script(const std::string& text) {
    std::vector<ViewInput> frames;
    std::istringstream steps(text);
    std::string step;
    const std::string expected =
        "; expected KEYS@FRAMES (KEYS: w, a, s, d, shift joined by '+') or look=DX/DY@FRAMES";
    while (std::getline(steps, step, ',')) {
        const auto at = step.rfind('@');
        int count = 0;
        std::size_t used = 0;
        try {
            if (at != std::string::npos) count = std::stoi(step.substr(at + 1), &used);
        } catch (...) {
            count = 0;
        }
        if (at == std::string::npos || count < 1 || count > 100000 || used != step.size() - at - 1)
            throw Error("--scripted-input step '" + step + "': no frame count after '@'" +
                        expected);
        const std::string what = step.substr(0, at);
        ViewInput input;
        if (what.rfind("look=", 0) == 0) {
            float dx = 0, dy = 0;
            char slash = 0, tail = 0;
            std::istringstream numbers(what.substr(5));
            if (!(numbers >> dx >> slash >> dy) || slash != '/' || (numbers >> tail))
                throw Error("--scripted-input step '" + step + "': look=DX/DY in pixels" +
                            expected);
            input.look_px = {dx, dy};
        } else {
            std::istringstream keys(what);
            std::string key;
            while (std::getline(keys, key, '+')) {
                if (key == "w")
                    input.forward = true;
                else if (key == "s")
                    input.back = true;
                else if (key == "a")
                    input.left = true;
                else if (key == "d")
                    input.right = true;
                else if (key == "shift")
                    input.fast = true;
                else
                    throw Error("--scripted-input step '" + step + "': '" + key + "' is not a key" +
                                expected);
            }
            if (what.empty())
                throw Error("--scripted-input step '" + step + "': no keys" + expected);
        }
        frames.insert(frames.end(), std::size_t(count), input);
    }
    return frames;
}

}  // namespace sunlapse
