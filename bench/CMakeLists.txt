# Benchmark programs: each runs sunlapse against a peer in the same command and
# prints the ratio. They are not tests; docs/ records their figures.
find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(source ${bench_sources})
  get_filename_component(name ${source} NAME_WE)
  # GL benchmarks need the GL runtime; without it (SUNLAPSE_BUILD_GL=OFF) they are left out.
  if(name MATCHES "_gl$" AND NOT TARGET sunlapse_gl)
    continue()
  endif()
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE sunlapse::importer sunlapse::bake sunlapse::runtime
    sunlapse::core benchmark::benchmark sunlapse::warnings)
  if(name MATCHES "_gl$")
    target_link_libraries(${name} PRIVATE sunlapse::gl)
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endforeach()
# BenchToolsTest (tests/) runs bench_adaptive.
if(TARGET BenchToolsTest)
  add_dependencies(BenchToolsTest bench_adaptive)
endif()
