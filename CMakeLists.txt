cmake_minimum_required(VERSION 3.22)
project(sunlapse VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SUNLAPSE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SUNLAPSE_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(SUNLAPSE_BUILD_GL "Build the OpenGL runtime, renderer and viewer" ON)

# Every dependency is a Debian package found through its own CMake config.
find_package(OpenEXR 3 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)
if(SUNLAPSE_BUILD_GL)
  find_package(glfw3 3.3 REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
  pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
endif()

# Warnings live on an INTERFACE target that our own targets link, not in global
# flags, so third-party sources (ImGui backends) compile with their own settings.
add_library(sunlapse_warnings INTERFACE)
target_compile_options(sunlapse_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
add_library(sunlapse::warnings ALIAS sunlapse_warnings)

# Where the binaries find the bake scripts, shaders and scenes at run time.
set(SUNLAPSE_SOURCE_ROOT "${CMAKE_CURRENT_SOURCE_DIR}")

add_subdirectory(core)
add_subdirectory(bake)
add_subdirectory(importer)
add_subdirectory(runtime)
add_subdirectory(cli)

if(SUNLAPSE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SUNLAPSE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
