# sunlapse_runtime: what a host engine links. The pure part (pack reader,
# weights, sun interpolation, CPU compositor) has no GL; sunlapse_gl adds the
# OpenGL renderer and the one door to EGL and GLFW.
file(GLOB runtime_sources CONFIGURE_DEPENDS src/*.cpp)
add_library(sunlapse_runtime STATIC ${runtime_sources})
add_library(sunlapse::runtime ALIAS sunlapse_runtime)
target_include_directories(sunlapse_runtime PUBLIC include PRIVATE src)
target_link_libraries(sunlapse_runtime PUBLIC sunlapse::core glm::glm PRIVATE sunlapse::warnings)

if(SUNLAPSE_BUILD_GL)
  file(GLOB runtime_gl_sources CONFIGURE_DEPENDS src/gl/*.cpp)
  if(runtime_gl_sources)
    add_library(sunlapse_gl STATIC ${runtime_gl_sources})
    add_library(sunlapse::gl ALIAS sunlapse_gl)
    target_include_directories(sunlapse_gl PUBLIC include PRIVATE src)
    target_link_libraries(sunlapse_gl PUBLIC sunlapse::runtime PkgConfig::EPOXY
      PRIVATE PkgConfig::EGL glfw TinyGLTF::TinyGLTF sunlapse::warnings)
    target_compile_definitions(sunlapse_gl PUBLIC SUNLAPSE_SHADER_DIR="${SUNLAPSE_SOURCE_ROOT}/shaders")
  endif()
endif()
