#include "gl/gl_program.h"

#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>
#include <vector>

#include "gl/embedded_shaders.h"
#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/renderer.h"

namespace sunlapse::gl {
namespace {

std::string raw_source(const std::string& name) {
    if (const char* dir = std::getenv("SUNLAPSE_SHADER_DIR"); dir && *dir)
        return read_text_file(std::filesystem::path(dir) / name);
    for (const EmbeddedShader& s : embedded_shaders())
        if (s.name == name) return std::string(s.source);
    throw Error("shader '" + name + "' is not among the embedded shaders");
}

void expand(const std::string& name, std::set<std::string>& seen, std::string& out) {
    if (!seen.insert(name).second) return;
    std::istringstream in(raw_source(name));
    std::string line;
    while (std::getline(in, line)) {
        const auto first = line.find_first_not_of(" \t");
        if (first != std::string::npos && line.compare(first, 8, "#include") == 0) {
            const auto open = line.find('"', first);
            const auto close = line.find('"', open + 1);
            if (open == std::string::npos || close == std::string::npos)
                throw Error("shader '" + name + "': malformed line: " + line);
            expand(line.substr(open + 1, close - open - 1), seen, out);
            continue;
        }
        out += line;
        out += '\n';
    }
}

GLuint compile(GLenum stage, const std::string& name) {
    const std::string text = shader_source(name);
    GLuint shader = glCreateShader(stage);
    const char* ptr = text.c_str();
    glShaderSource(shader, 1, &ptr, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        GLint length = 0;
        glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
        std::string log(std::size_t(std::max(length, 1)), '\0');
        glGetShaderInfoLog(shader, length, nullptr, log.data());
        glDeleteShader(shader);
        throw Error("shader '" + name + "' does not compile: " + log);
    }
    return shader;
}

}  // namespace

std::string shader_source(const std::string& name) {
    std::set<std::string> seen;
    std::string out;
    expand(name, seen, out);
    return out;
}

std::string shader_text(const std::string& name) {
    return shader_source(name);
}

GLuint build_program(const std::string& vertex_name, const std::string& fragment_name) {
    GLuint vs = compile(GL_VERTEX_SHADER, vertex_name);
    GLuint fs = 0;
    try {
        fs = compile(GL_FRAGMENT_SHADER, fragment_name);
    } catch (...) {
        glDeleteShader(vs);
        throw;
    }
    GLuint program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint length = 0;
        glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
        std::string log(std::size_t(std::max(length, 1)), '\0');
        glGetProgramInfoLog(program, length, nullptr, log.data());
        glDeleteProgram(program);
        throw Error("shaders '" + vertex_name + "' + '" + fragment_name + "' do not link: " + log);
    }
    return program;
}

GlName make_texture(GLenum target) {
    GLuint n = 0;
    glCreateTextures(target, 1, &n);
    return GlName(n, [](GLuint x) { glDeleteTextures(1, &x); });
}
GlName make_buffer() {
    GLuint n = 0;
    glCreateBuffers(1, &n);
    return GlName(n, [](GLuint x) { glDeleteBuffers(1, &x); });
}
GlName make_framebuffer() {
    GLuint n = 0;
    glCreateFramebuffers(1, &n);
    return GlName(n, [](GLuint x) { glDeleteFramebuffers(1, &x); });
}
GlName make_vertex_array() {
    GLuint n = 0;
    glCreateVertexArrays(1, &n);
    return GlName(n, [](GLuint x) { glDeleteVertexArrays(1, &x); });
}
GlName make_sampler() {
    GLuint n = 0;
    glCreateSamplers(1, &n);
    return GlName(n, [](GLuint x) { glDeleteSamplers(1, &x); });
}
GlName make_program(GLuint program) {
    return GlName(program, [](GLuint x) { glDeleteProgram(x); });
}
GlName make_query() {
    GLuint n = 0;
    glGenQueries(1, &n);
    return GlName(n, [](GLuint x) { glDeleteQueries(1, &x); });
}

}  // namespace sunlapse::gl
