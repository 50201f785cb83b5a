# One GoogleTest executable per *Test.cpp file. The file name says the tier
# (Magnum's convention): FooTest.cpp is pure (no GL, no renderer),
# FooGLTest.cpp needs a GL context (headless EGL), FooBakeTest.cpp runs Blender
# or POV-Ray. CTest labels follow, so `ctest -L pure` runs the quick tier.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*Test.cpp)
file(GLOB test_support CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(sunlapse_test_support STATIC ${test_support})
target_include_directories(sunlapse_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(sunlapse_test_support PUBLIC sunlapse::importer sunlapse::bake
  sunlapse::runtime sunlapse::core GTest::gtest sunlapse::warnings)
target_compile_definitions(sunlapse_test_support PUBLIC
  SUNLAPSE_CLI="$<TARGET_FILE:sunlapse>"
  SUNLAPSE_CONFORMANCE_DIR="${SUNLAPSE_SOURCE_ROOT}/../shared/conformance")
add_dependencies(sunlapse_test_support sunlapse)

foreach(source ${test_sources})
  get_filename_component(name ${source} NAME_WE)
  if(name MATCHES "GLTest$")
    set(tier gl)
    if(NOT TARGET sunlapse_gl)
      continue()
    endif()
  elseif(name MATCHES "BakeTest$")
    set(tier bake)
  else()
    set(tier pure)
  endif()
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE sunlapse_test_support GTest::gtest_main sunlapse::warnings)
  if(tier STREQUAL "gl")
    target_link_libraries(${name} PRIVATE sunlapse::gl)
  endif()
  # Bake tests render for real; give them room, the rest fail fast. The cases
  # of one bake test file run one at a time: some share a bake folder made by
  # the first of them (SetUpTestSuite), and CTest runs each case in its own
  # process, so in parallel they would race for the folder's lock.
  set(serial "")
  if(tier STREQUAL "bake")
    set(timeout 600)
    set(serial RESOURCE_LOCK ${name})
  else()
    set(timeout 120)
  endif()
  # Farm tests carry a lowercase "slurm." prefix so `ctest -R slurm` finds them.
  set(prefix "")
  if(name MATCHES "^Slurm")
    set(prefix "slurm.")
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST TEST_PREFIX "${prefix}"
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    PROPERTIES LABELS ${tier} TIMEOUT ${timeout} ${serial})
endforeach()

# BenchToolsTest runs bench_adaptive and bench/adaptive_rules.py; without the
# benchmark programs (SUNLAPSE_BUILD_BENCHMARKS=OFF) it skips, saying so.
target_compile_definitions(BenchToolsTest PRIVATE
  SUNLAPSE_BENCH_ADAPTIVE="$<$<TARGET_EXISTS:bench_adaptive>:$<TARGET_FILE:bench_adaptive>>"
  SUNLAPSE_BENCH_PCA="$<$<TARGET_EXISTS:bench_pca>:$<TARGET_FILE:bench_pca>>"
  SUNLAPSE_BENCH_IMPORT="$<$<TARGET_EXISTS:bench_import>:$<TARGET_FILE:bench_import>>")
