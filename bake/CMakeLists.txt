# sunlapse_bake: planning the day (spec -> manifest) and running the renderer
# processes (the one door to launching Blender and POV-Ray).
file(GLOB bake_sources CONFIGURE_DEPENDS src/*.cpp)
add_library(sunlapse_bake STATIC ${bake_sources})
add_library(sunlapse::bake ALIAS sunlapse_bake)
target_include_directories(sunlapse_bake PUBLIC include PRIVATE src)
target_link_libraries(sunlapse_bake PUBLIC sunlapse::core PRIVATE sunlapse::warnings)
