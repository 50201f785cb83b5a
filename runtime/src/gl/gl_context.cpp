// The one door to EGL and GLFW (see gl_context.h).
#include "sunlapse/gl_context.h"

#include <dlfcn.h>
#include <epoxy/egl.h>
#include <epoxy/gl.h>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cstdio>
#include <string>
#include <vector>

#include "sunlapse/error.h"

namespace sunlapse::gl {
namespace {

bool has_extension(const char* list, const std::string& name) {
    if (!list) return false;
    const std::string all = std::string(" ") + list + " ";
    return all.find(" " + name + " ") != std::string::npos;
}

std::string egl_error_name(EGLint code) {
    switch (code) {
        case EGL_SUCCESS:
            return "EGL_SUCCESS";
        case EGL_NOT_INITIALIZED:
            return "EGL_NOT_INITIALIZED";
        case EGL_BAD_ACCESS:
            return "EGL_BAD_ACCESS";
        case EGL_BAD_ALLOC:
            return "EGL_BAD_ALLOC";
        case EGL_BAD_ATTRIBUTE:
            return "EGL_BAD_ATTRIBUTE";
        case EGL_BAD_CONFIG:
            return "EGL_BAD_CONFIG";
        case EGL_BAD_CONTEXT:
            return "EGL_BAD_CONTEXT";
        case EGL_BAD_DISPLAY:
            return "EGL_BAD_DISPLAY";
        case EGL_BAD_MATCH:
            return "EGL_BAD_MATCH";
        case EGL_BAD_PARAMETER:
            return "EGL_BAD_PARAMETER";
        default: {
            char buffer[32];
            std::snprintf(buffer, sizeof buffer, "EGL error 0x%04x", unsigned(code));
            return buffer;
        }
    }
}

void fill_gl_info(ContextInfo& info) {
    auto str = [](GLenum name) {
        const auto* s = reinterpret_cast<const char*>(glGetString(name));
        return std::string(s ? s : "?");
    };
    info.gl_vendor = str(GL_VENDOR);
    info.gl_renderer = str(GL_RENDERER);
    info.gl_version = str(GL_VERSION);
    glGetIntegerv(GL_MAJOR_VERSION, &info.major);
    glGetIntegerv(GL_MINOR_VERSION, &info.minor);
}

bool version_ok(const ContextInfo& info) {
    return info.major > kRequiredGlMajor ||
           (info.major == kRequiredGlMajor && info.minor >= kRequiredGlMinor);
}

const std::string kRequired =
    "OpenGL " + std::to_string(kRequiredGlMajor) + "." + std::to_string(kRequiredGlMinor) + " core";

}  // namespace

struct HeadlessContext::Impl {
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
    EGLSurface surface = EGL_NO_SURFACE;
    ContextInfo info;

    // Tries one display; on success keeps it, else returns what went wrong.
    std::string try_display(EGLDisplay candidate, const std::string& platform) {
        if (candidate == EGL_NO_DISPLAY) return platform + ": no display";
        EGLint major = 0, minor = 0;
        if (!eglInitialize(candidate, &major, &minor))
            return platform + ": eglInitialize failed (" + egl_error_name(eglGetError()) + ")";
        const char* vendor = eglQueryString(candidate, EGL_VENDOR);
        const std::string where = platform + " (EGL " + std::to_string(major) + "." +
                                  std::to_string(minor) + ", " + (vendor ? vendor : "?") + ")";
        if (!eglBindAPI(EGL_OPENGL_API)) {
            eglTerminate(candidate);
            return where + ": no desktop OpenGL API";
        }
        const char* extensions = eglQueryString(candidate, EGL_EXTENSIONS);
        EGLConfig config = EGL_NO_CONFIG_KHR;
        if (!has_extension(extensions, "EGL_KHR_no_config_context")) {
            const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE,
                                             EGL_PBUFFER_BIT, EGL_NONE};
            EGLint count = 0;
            if (!eglChooseConfig(candidate, config_attribs, &config, 1, &count) || count < 1) {
                eglTerminate(candidate);
                return where + ": no OpenGL config";
            }
        }
        const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                          kRequiredGlMajor,
                                          EGL_CONTEXT_MINOR_VERSION,
                                          kRequiredGlMinor,
                                          EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                          EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                          EGL_NONE};
        EGLContext ctx = eglCreateContext(candidate, config, EGL_NO_CONTEXT, context_attribs);
        if (ctx == EGL_NO_CONTEXT) {
            const std::string reason = egl_error_name(eglGetError());
            // Say what the driver does offer: a context of its default version.
            std::string found = "none";
            EGLContext any = eglCreateContext(candidate, config, EGL_NO_CONTEXT, nullptr);
            if (any != EGL_NO_CONTEXT &&
                eglMakeCurrent(candidate, EGL_NO_SURFACE, EGL_NO_SURFACE, any)) {
                ContextInfo probe;
                fill_gl_info(probe);
                found = "OpenGL " + probe.gl_version + " (" + probe.gl_renderer + ")";
                eglMakeCurrent(candidate, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
            }
            if (any != EGL_NO_CONTEXT) eglDestroyContext(candidate, any);
            eglTerminate(candidate);
            return where + ": no " + kRequired + " context (" + reason + "); found " + found;
        }
        EGLSurface surf = EGL_NO_SURFACE;
        if (!has_extension(extensions, "EGL_KHR_surfaceless_context")) {
            const EGLint pbuffer_attribs[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
            surf = eglCreatePbufferSurface(candidate, config, pbuffer_attribs);
        }
        if (!eglMakeCurrent(candidate, surf, surf, ctx)) {
            const std::string reason = egl_error_name(eglGetError());
            if (surf != EGL_NO_SURFACE) eglDestroySurface(candidate, surf);
            eglDestroyContext(candidate, ctx);
            eglTerminate(candidate);
            return where + ": eglMakeCurrent failed (" + reason + ")";
        }
        ContextInfo probe;
        probe.egl_platform = platform;
        fill_gl_info(probe);
        if (!version_ok(probe)) {
            eglMakeCurrent(candidate, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
            if (surf != EGL_NO_SURFACE) eglDestroySurface(candidate, surf);
            eglDestroyContext(candidate, ctx);
            eglTerminate(candidate);
            return where + ": asked for " + kRequired + ", got OpenGL " + probe.gl_version;
        }
        display = candidate;
        context = ctx;
        surface = surf;
        info = probe;
        return {};
    }
};

HeadlessContext::HeadlessContext() : impl_(std::make_unique<Impl>()) {
    // libepoxy aborts the process when libEGL is missing; look first, so the
    // user gets a sentence instead.
    void* libegl = ::dlopen("libEGL.so.1", RTLD_LAZY | RTLD_GLOBAL);
    if (!libegl)
        throw Error(std::string("no EGL: cannot load libEGL.so.1 (") + ::dlerror() +
                    "); install libegl1 and a driver (Mesa: libegl-mesa0)");

    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    std::vector<std::string> failures;
    const bool platform_base = has_extension(client, "EGL_EXT_platform_base");
    if (platform_base && has_extension(client, "EGL_MESA_platform_surfaceless")) {
        EGLDisplay d =
            eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
        std::string why = impl_->try_display(d, "surfaceless (Mesa)");
        if (why.empty()) return;
        failures.push_back(why);
    }
    if (platform_base && has_extension(client, "EGL_EXT_platform_device") &&
        has_extension(client, "EGL_EXT_device_enumeration")) {
        EGLDeviceEXT devices[8];
        EGLint count = 0;
        if (eglQueryDevicesEXT(8, devices, &count)) {
            for (EGLint i = 0; i < count; ++i) {
                EGLDisplay d =
                    eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
                std::string why = impl_->try_display(d, "device " + std::to_string(i));
                if (why.empty()) return;
                failures.push_back(why);
            }
        }
    }
    {
        std::string why = impl_->try_display(eglGetDisplay(EGL_DEFAULT_DISPLAY), "default display");
        if (why.empty()) return;
        failures.push_back(why);
    }
    if (!client)
        throw Error("no EGL: libEGL.so.1 loads but no EGL driver answers (" + failures.back() +
                    "); install one (Mesa: libegl-mesa0; NVIDIA: the driver's EGL)");
    std::string message = "no EGL display offers " + kRequired + ":";
    for (std::size_t i = 0; i < failures.size(); ++i) message += (i ? "; " : " ") + failures[i];
    throw Error(message);
}

HeadlessContext::~HeadlessContext() {
    if (impl_->display == EGL_NO_DISPLAY) return;
    eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (impl_->surface != EGL_NO_SURFACE) eglDestroySurface(impl_->display, impl_->surface);
    eglDestroyContext(impl_->display, impl_->context);
    eglTerminate(impl_->display);
}

const ContextInfo& HeadlessContext::info() const {
    return impl_->info;
}

void HeadlessContext::make_current() {
    eglMakeCurrent(impl_->display, impl_->surface, impl_->surface, impl_->context);
}

// ---------------------------------------------------------------------------

namespace {
std::string g_glfw_error;
void on_glfw_error(int code, const char* description) {
    g_glfw_error =
        std::string(description ? description : "?") + " (GLFW error " + std::to_string(code) + ")";
}
}  // namespace

struct Window::Impl {
    GLFWwindow* window = nullptr;
    ContextInfo info;
};

Window::Window(int width, int height, const std::string& title) : impl_(std::make_unique<Impl>()) {
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit()) throw Error("cannot open a window: " + g_glfw_error);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, kRequiredGlMajor);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, kRequiredGlMinor);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    impl_->window = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (!impl_->window) {
        const std::string why = g_glfw_error;
        glfwTerminate();
        throw Error("cannot open a window with " + kRequired + ": " + why);
    }
    glfwMakeContextCurrent(impl_->window);
    glfwSwapInterval(1);
    impl_->info.egl_platform = "GLFW window";
    fill_gl_info(impl_->info);
}

Window::~Window() {
    if (impl_->window) glfwDestroyWindow(impl_->window);
    glfwTerminate();
}

const ContextInfo& Window::info() const {
    return impl_->info;
}
bool Window::should_close() const {
    return glfwWindowShouldClose(impl_->window);
}
void Window::request_close() {
    glfwSetWindowShouldClose(impl_->window, GLFW_TRUE);
}
void Window::swap_buffers() {
    glfwSwapBuffers(impl_->window);
}
void Window::poll_events() {
    glfwPollEvents();
}
void Window::wait_events(double seconds) {
    glfwWaitEventsTimeout(seconds);
}
void Window::framebuffer_size(int& width, int& height) const {
    glfwGetFramebufferSize(impl_->window, &width, &height);
}
double Window::time_seconds() const {
    return glfwGetTime();
}
void* Window::native_handle() const {
    return impl_->window;
}

}  // namespace sunlapse::gl
