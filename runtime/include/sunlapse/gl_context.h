// The one door to EGL and GLFW: an OpenGL 4.5 core context, headless (EGL,
// for `render`, tests and benchmarks) or in a window (GLFW, for `view`).
// Nothing else in sunlapse includes EGL or GLFW headers; GL calls go through
// libepoxy, which resolves them for whichever context is current.
#pragma once

#include <memory>
#include <string>

namespace sunlapse::gl {

// What the context turned out to be, for messages and benchmark reports.
struct ContextInfo {
    std::string egl_platform;  // "surfaceless (Mesa)", "device", "default display", "GLFW window"
    std::string gl_vendor, gl_renderer, gl_version;
    int major = 0, minor = 0;
};

inline constexpr int kRequiredGlMajor = 4;
inline constexpr int kRequiredGlMinor = 5;

// A headless OpenGL 4.5 core context with no default framebuffer: draw into
// framebuffer objects. Tries Mesa's surfaceless platform first (CPU machines:
// llvmpipe), then the EGL device platform (the NVIDIA driver), then the
// default display. Throws Error saying what was found when there is no EGL or
// no OpenGL 4.5 core among them. The context is current on the creating thread.
class HeadlessContext {
  public:
    HeadlessContext();
    ~HeadlessContext();
    HeadlessContext(const HeadlessContext&) = delete;
    HeadlessContext& operator=(const HeadlessContext&) = delete;

    const ContextInfo& info() const;
    void make_current();

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// A GLFW window with an OpenGL 4.5 core context, current on the creating
// thread. Throws Error (naming what GLFW said) when no display or no GL 4.5.
class Window {
  public:
    Window(int width, int height, const std::string& title);
    ~Window();
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    const ContextInfo& info() const;
    bool should_close() const;
    void request_close();
    void swap_buffers();
    void poll_events();
    // Sleeps until an event arrives or `seconds` pass (a minimised window).
    void wait_events(double seconds);
    void framebuffer_size(int& width, int& height) const;
    double time_seconds() const;
    // The GLFWwindow*, for the ImGui backend inside the runtime's viewer.
    void* native_handle() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace sunlapse::gl
