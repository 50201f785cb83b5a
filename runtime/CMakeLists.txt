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
    # Shaders are compiled into the library, so an installed binary works
    # anywhere; SUNLAPSE_SHADER_DIR in the environment overrides them at run
    # time for shader work without rebuilding.
    file(GLOB shader_files CONFIGURE_DEPENDS ${SUNLAPSE_SOURCE_ROOT}/shaders/*.glsl
      ${SUNLAPSE_SOURCE_ROOT}/shaders/*.vert ${SUNLAPSE_SOURCE_ROOT}/shaders/*.frag)
    set(embedded_shaders_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
    add_custom_command(OUTPUT ${embedded_shaders_cpp}
      COMMAND ${CMAKE_COMMAND} -DSHADER_DIR=${SUNLAPSE_SOURCE_ROOT}/shaders
        -DOUTPUT=${embedded_shaders_cpp} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
      DEPENDS ${shader_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
      COMMENT "Embedding shaders/ into sunlapse_gl")
    target_sources(sunlapse_gl PRIVATE ${embedded_shaders_cpp})

    # Dear ImGui for the viewer: the library from libimgui-dev, and its GLFW and
    # OpenGL 3 backends, which Debian ships only as example sources.
    pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
    set(imgui_backends /usr/share/doc/libimgui-dev/examples/backends)
    set(imgui_backend_sources ${imgui_backends}/imgui_impl_glfw.cpp
      ${imgui_backends}/imgui_impl_opengl3.cpp)
    target_sources(sunlapse_gl PRIVATE ${imgui_backend_sources})
    set_source_files_properties(${imgui_backend_sources} PROPERTIES COMPILE_OPTIONS "-w")
    target_include_directories(sunlapse_gl PRIVATE /usr/include/imgui/backends)
    target_link_libraries(sunlapse_gl PRIVATE PkgConfig::IMGUI)
  endif()
endif()
