# sunlapse_core: images (the one door to OpenEXR and libpng), atomic files,
# errors, the sun, and the bake spec and manifest that every stage reads.
file(GLOB core_sources CONFIGURE_DEPENDS src/*.cpp)
add_library(sunlapse_core STATIC ${core_sources})
add_library(sunlapse::core ALIAS sunlapse_core)
target_include_directories(sunlapse_core PUBLIC include PRIVATE src)
target_link_libraries(sunlapse_core
  PUBLIC nlohmann_json::nlohmann_json glm::glm Threads::Threads
  PRIVATE OpenEXR::OpenEXR PNG::PNG TinyGLTF::TinyGLTF sunlapse::warnings)
target_compile_definitions(sunlapse_core PUBLIC SUNLAPSE_SOURCE_ROOT="${SUNLAPSE_SOURCE_ROOT}")
