// `sunlapse view`: the pack over its scene in a window (GLFW + Dear ImGui).
// Scrub the minute, play/pause at a chosen speed, toggle direct / indirect /
// sky, adjust exposure, save screenshots; the time of day is shown. Atlas
// packs get a free camera (WASD + mouse, shift faster), cubemap packs one the
// mouse turns (view_controls.h); screen packs keep the named camera.
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include "sunlapse/renderer.h"
#include "sunlapse/view_controls.h"

namespace sunlapse {

struct ViewerOptions {
    std::filesystem::path pack;
    std::filesystem::path scene;    // empty: the pack's own
    std::optional<double> minute;   // start here (default: the middle of the keyframes)
    std::optional<float> exposure;  // default: auto_exposure() at the day's brightest_minute()
    // Scripted run (tests, figures): after this many frames save `screenshot`
    // (the tone-mapped frame, no UI) and close. 0: interactive.
    int screenshot_after_frames = 0;
    std::filesystem::path screenshot;
    // Scripted camera input, one entry per frame from the first (each lasting
    // kScriptedFrameSeconds), used instead of the keyboard and mouse; the
    // final camera is printed on close ("camera eye X,Y,Z yaw Y pitch P").
    std::vector<ViewInput> script;
    ViewControls controls;
    RendererSettings settings;
};

// Runs until the window closes. Throws Error when there is no display or no
// GL 4.5, or the pack/scene are bad (same checks as `render`).
void run_viewer(const ViewerOptions& options);

}  // namespace sunlapse
