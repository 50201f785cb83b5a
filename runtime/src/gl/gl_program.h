// Shader sources and GL object helpers, private to sunlapse_gl.
#pragma once

#include <epoxy/gl.h>

#include <string>

namespace sunlapse::gl {

// The text of shaders/<name> with every `#include "file"` line replaced by
// that file (once per file, recursively). Embedded copies are used unless the
// environment variable SUNLAPSE_SHADER_DIR names a folder to read instead.
// Throws Error for an unknown name.
std::string shader_source(const std::string& name);

// Compiles and links a program; throws Error with the driver's log, naming the files.
GLuint build_program(const std::string& vertex_name, const std::string& fragment_name);

// RAII for the GL names the renderer owns.
class GlName {
  public:
    using Deleter = void (*)(GLuint);
    GlName() = default;
    GlName(GLuint name, Deleter deleter) : name_(name), deleter_(deleter) {}
    ~GlName() { reset(); }
    GlName(GlName&& o) noexcept : name_(o.name_), deleter_(o.deleter_) { o.name_ = 0; }
    GlName& operator=(GlName&& o) noexcept {
        if (this != &o) {
            reset();
            name_ = o.name_;
            deleter_ = o.deleter_;
            o.name_ = 0;
        }
        return *this;
    }
    GlName(const GlName&) = delete;
    GlName& operator=(const GlName&) = delete;
    GLuint get() const { return name_; }
    void reset() {
        if (name_ && deleter_) deleter_(name_);
        name_ = 0;
    }

  private:
    GLuint name_ = 0;
    Deleter deleter_ = nullptr;
};

GlName make_texture(GLenum target);
GlName make_buffer();
GlName make_framebuffer();
GlName make_vertex_array();
GlName make_sampler();
GlName make_program(GLuint program);
GlName make_query();

}  // namespace sunlapse::gl
