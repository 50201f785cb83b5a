// The viewer (see viewer.h). Part of the GLFW door: keys come from GLFW here.
#include "sunlapse/viewer.h"

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "sunlapse/clock.h"
#include "sunlapse/error.h"
#include "sunlapse/frame_inputs.h"
#include "sunlapse/gl_context.h"
#include "sunlapse/lookup_modes.h"
#include "sunlapse/pack_scene.h"
#include "sunlapse/render_options.h"
#include "sunlapse/tonemap.h"

namespace sunlapse {
namespace {

// True on the frame a key goes down (GLFW reports levels, not edges).
struct KeyEdges {
    bool down[GLFW_KEY_LAST + 1] = {};
    bool pressed(GLFWwindow* w, int key) {
        const bool now = glfwGetKey(w, key) == GLFW_PRESS;
        const bool edge = now && !down[key];
        down[key] = now;
        return edge;
    }
};

struct ImGuiSession {
    explicit ImGuiSession(GLFWwindow* window) {
        IMGUI_CHECKVERSION();
        ImGui::CreateContext();
        ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini left in the user's folder
        ImGui::StyleColorsDark();
        ImGui_ImplGlfw_InitForOpenGL(window, true);
        ImGui_ImplOpenGL3_Init("#version 450");
    }
    ~ImGuiSession() {
        ImGui_ImplOpenGL3_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
    }
};

}  // namespace

void run_viewer(const ViewerOptions& o) {
    const Pack pack = read_pack(o.pack);
    if (!o.script.empty() && pack.mode == "screen")
        throw Error(
            "--scripted-input moves the camera, and a screen-mode pack's camera is fixed "
            "(its images are camera '" +
            pack.camera + "''s)");
    const PackScene scene = load_pack_scene(pack, o.pack, o.scene, [](const std::string& w) {
        std::cerr << "sunlapse: warning: " << w << "\n";
    });
    double minute = o.minute.value_or(
        pack.keyframe_minutes.empty()
            ? 720.0
            : 0.5 * (pack.keyframe_minutes.front() + pack.keyframe_minutes.back()));
    check_minute(minute, "--minute");

    // Screen packs are drawn at their images' aspect; cubemap and atlas fill the window.
    const bool free_aspect = mode_allows_any_aspect(pack.mode);
    const float aspect = free_aspect ? 4.0f / 3.0f : float(pack.width) / float(pack.height);
    const int window_w = 1024, window_h = int(std::lround(1024.0f / aspect));
    gl::Window window(window_w, window_h, "sunlapse view — " + o.pack.filename().string());
    GLFWwindow* handle = static_cast<GLFWwindow*>(window.native_handle());
    Renderer renderer(pack, scene.scene, scene.camera, o.settings);
    ImGuiSession imgui(handle);

    CameraView view = view_of_camera(scene.camera);
    ViewControls controls = o.controls;
    double last_x = 0, last_y = 0;
    glfwGetCursorPos(handle, &last_x, &last_y);
    bool direct = true, indirect = true, sky = true, playing = false;
    float speed_minutes_per_s = 30.0f;
    float exposure = 1.0f;
    if (o.exposure) {
        exposure = *o.exposure;
    } else {
        // The whole day's exposure, as `render --timelapse` and the importer's
        // judge expose it: scrubbing to noon does not clip, dusk reads as dusk.
        const std::vector<double> day = sun_table_minutes(pack);
        const double brightest = day.empty() ? minute : brightest_minute(pack, day);
        renderer.render(frame_inputs_at(pack, brightest));
        exposure = auto_exposure(renderer.read_linear());
        std::printf("exposure %g, for the day's brightest minute %s (--exposure sets another)\n",
                    double(exposure), clock_text(brightest).c_str());
    }
    float log_exposure = std::log10(exposure);
    KeyEdges keys;
    std::string status;
    double last_time = window.time_seconds();
    int frame = 0;
    while (!window.should_close()) {
        window.poll_events();
        const double now = window.time_seconds();
        const double dt = now - last_time;
        last_time = now;
        const bool typing = ImGui::GetIO().WantCaptureKeyboard;
        bool screenshot = false;
        if (!typing) {
            if (keys.pressed(handle, GLFW_KEY_SPACE)) playing = !playing;
            if (keys.pressed(handle, GLFW_KEY_LEFT)) minute -= 5;
            if (keys.pressed(handle, GLFW_KEY_RIGHT)) minute += 5;
            if (keys.pressed(handle, GLFW_KEY_1)) direct = !direct;
            if (keys.pressed(handle, GLFW_KEY_2)) indirect = !indirect;
            if (keys.pressed(handle, GLFW_KEY_3)) sky = !sky;
            // S walks back in atlas mode; P (and F12) save everywhere.
            if (pack.mode != "atlas" && keys.pressed(handle, GLFW_KEY_S)) screenshot = true;
            if (keys.pressed(handle, GLFW_KEY_P) || keys.pressed(handle, GLFW_KEY_F12))
                screenshot = true;
            if (keys.pressed(handle, GLFW_KEY_ESCAPE)) window.request_close();
        }
        if (playing) minute += dt * speed_minutes_per_s;
        minute = std::fmod(std::fmod(minute, double(kMinutesPerDay)) + kMinutesPerDay,
                           double(kMinutesPerDay));
        minute = std::min(minute, double(kMinutesPerDay - 1));

        double cursor_x = 0, cursor_y = 0;
        glfwGetCursorPos(handle, &cursor_x, &cursor_y);
        ViewInput input;
        double seconds = dt;
        if (frame < int(o.script.size())) {
            input = o.script[std::size_t(frame)];
            seconds = kScriptedFrameSeconds;
        } else if (o.script.empty()) {
            const auto held = [&](int key) { return glfwGetKey(handle, key) == GLFW_PRESS; };
            if (!typing) {
                input.forward = held(GLFW_KEY_W);
                input.back = held(GLFW_KEY_S);
                input.left = held(GLFW_KEY_A);
                input.right = held(GLFW_KEY_D);
                input.fast = held(GLFW_KEY_LEFT_SHIFT) || held(GLFW_KEY_RIGHT_SHIFT);
            }
            // Mouse look while the left button is held outside the UI.
            if (glfwGetMouseButton(handle, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS &&
                !ImGui::GetIO().WantCaptureMouse)
                input.look_px = glm::vec2(float(cursor_x - last_x), float(cursor_y - last_y));
        }
        last_x = cursor_x;
        last_y = cursor_y;
        if (pack.mode != "screen") {
            // Until the user turns or walks the renderer keeps the named
            // camera's own matrix, as `render` draws it: set_view() would
            // rebuild it with +Y up, its roll lost.
            const CameraView moved = moved_view(view, pack.mode, input, seconds, controls);
            if (moved.eye_m != view.eye_m || moved.target_m != view.target_m) {
                view = moved;
                renderer.set_view(view);
            }
        }

        int fb_w = 0, fb_h = 0;
        window.framebuffer_size(fb_w, fb_h);
        if (fb_w <= 0 || fb_h <= 0) {  // minimised: nothing to draw into
            window.wait_events(0.05);
            continue;
        }
        // The pack's aspect inside the window (the rest stays black); cubemap
        // and atlas packs fill it.
        const ViewerSizes size = viewer_sizes(pack.mode, pack.width, pack.height, fb_w, fb_h);
        if (size.render_width != renderer.width() || size.render_height != renderer.height())
            renderer.set_output_size(size.render_width, size.render_height);
        const int terms =
            (direct ? kLayerDirect : 0) | (indirect ? kLayerIndirect : 0) | (sky ? kLayerSky : 0);
        renderer.render(frame_inputs_at(pack, minute, terms));
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        glViewport(0, 0, fb_w, fb_h);
        glClearColor(0, 0, 0, 1);
        glClear(GL_COLOR_BUFFER_BIT);
        renderer.draw_display(0, size.display_width, size.display_height, exposure);

        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_Once);
        ImGui::Begin("sunlapse", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
        ImGui::Text("%s  (minute %.1f)", clock_text(minute).c_str(), minute);
        float m = float(minute);
        if (ImGui::SliderFloat("minute", &m, 0.0f, float(kMinutesPerDay - 1), "%.0f")) minute = m;
        ImGui::Checkbox("play [space]", &playing);
        ImGui::SameLine();
        ImGui::SliderFloat("min/s", &speed_minutes_per_s, 1.0f, 240.0f, "%.0f");
        ImGui::Checkbox("direct [1]", &direct);
        ImGui::SameLine();
        ImGui::Checkbox("indirect [2]", &indirect);
        ImGui::SameLine();
        ImGui::Checkbox("sky [3]", &sky);
        if (ImGui::SliderFloat("log10 exposure", &log_exposure, -5.0f, 2.0f, "%.2f"))
            exposure = std::pow(10.0f, log_exposure);
        if (ImGui::Button(pack.mode == "atlas" ? "screenshot [p]" : "screenshot [s]"))
            screenshot = true;
        const glm::vec2 yaw_pitch = yaw_pitch_of_direction(view.target_m - view.eye_m);
        ImGui::Text("mode %s  eye %.2f, %.2f, %.2f m", pack.mode.c_str(), double(view.eye_m.x),
                    double(view.eye_m.y), double(view.eye_m.z));
        ImGui::Text("yaw %.1f  pitch %.1f deg", double(yaw_pitch.x), double(yaw_pitch.y));
        if (pack.mode == "atlas") {
            ImGui::SliderFloat("m/s", &controls.speed_m_per_s, 0.1f, 20.0f, "%.1f",
                               ImGuiSliderFlags_Logarithmic);
            ImGui::TextUnformatted("WASD walk, shift faster, drag to look");
        } else if (pack.mode == "cubemap") {
            ImGui::TextUnformatted("drag to turn");
        }
        if (!status.empty()) ImGui::TextUnformatted(status.c_str());
        ImGui::Text("%.1f ms/frame, %s", 1000.0 * dt, window.info().gl_renderer.c_str());
        ImGui::End();
        ImGui::Render();
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());

        ++frame;
        const bool scripted = o.screenshot_after_frames > 0 && frame >= o.screenshot_after_frames;
        if (screenshot || scripted) {
            std::filesystem::path path = o.screenshot;
            if (path.empty()) {
                std::string hhmm = clock_text(minute);
                hhmm.erase(std::remove(hhmm.begin(), hhmm.end(), ':'), hhmm.end());
                path = "sunlapse_view_" + hhmm + ".png";
            }
            write_png(path, renderer.read_display(exposure));
            status = "saved " + path.string();
            std::printf("wrote %s\n", path.string().c_str());
            if (scripted) window.request_close();
        }
        window.swap_buffers();
    }
    const glm::vec2 yaw_pitch = yaw_pitch_of_direction(view.target_m - view.eye_m);
    std::printf("camera eye %.4f,%.4f,%.4f yaw %.3f pitch %.3f\n", double(view.eye_m.x),
                double(view.eye_m.y), double(view.eye_m.z), double(yaw_pitch.x),
                double(yaw_pitch.y));
}

}  // namespace sunlapse
