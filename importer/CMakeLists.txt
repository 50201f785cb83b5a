# sunlapse_importer: indirect = GI - direct, the perceptual metric, keyframes,
# PCA over time and the pack writer.
file(GLOB importer_sources CONFIGURE_DEPENDS src/*.cpp)
add_library(sunlapse_importer STATIC ${importer_sources})
add_library(sunlapse::importer ALIAS sunlapse_importer)
target_include_directories(sunlapse_importer PUBLIC include PRIVATE src)
target_link_libraries(sunlapse_importer PUBLIC sunlapse::runtime sunlapse::core Eigen3::Eigen PRIVATE sunlapse::warnings)
# The perceptual metric's per-pixel loops are written for the vectorizer
# (docs/metric.md, "Performance"): -fopenmp-simd honours their `omp simd`
# pragmas without the OpenMP runtime (threads are std::thread), and with
# neither FP traps nor errno to keep, selects and sqrt need no branches.
# Neither flag changes a computed value.
set_source_files_properties(src/pdiff.cpp PROPERTIES COMPILE_OPTIONS
  "-fopenmp-simd;-fno-trapping-math;-fno-math-errno")
# The import report draws its plots with the bake module's SvgPlot.
target_link_libraries(sunlapse_importer PUBLIC sunlapse::bake)
