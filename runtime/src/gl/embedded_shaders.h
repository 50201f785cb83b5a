// The shader sources compiled into the library (see runtime/embed_shaders.cmake).
#pragma once

#include <string_view>
#include <vector>

namespace sunlapse::gl {

struct EmbeddedShader {
    std::string_view name;    // file name in shaders/
    std::string_view source;  // its text
};

const std::vector<EmbeddedShader>& embedded_shaders();

}  // namespace sunlapse::gl
