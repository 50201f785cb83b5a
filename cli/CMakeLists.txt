# The sunlapse CLI: one binary, verbs that parse arguments and call the libraries.
# Each verb_*.cpp registers itself (see verbs.h), so adding a verb touches no list.
file(GLOB cli_sources CONFIGURE_DEPENDS *.cpp)
add_executable(sunlapse ${cli_sources})
target_link_libraries(sunlapse PRIVATE sunlapse::importer sunlapse::bake sunlapse::runtime
  sunlapse::core CLI11::CLI11 sunlapse::warnings)
if(TARGET sunlapse_gl)
  target_link_libraries(sunlapse PRIVATE sunlapse::gl)
  target_compile_definitions(sunlapse PRIVATE SUNLAPSE_HAVE_GL=1)
endif()
target_compile_definitions(sunlapse PRIVATE SUNLAPSE_VERSION="${PROJECT_VERSION}")
set_target_properties(sunlapse PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
