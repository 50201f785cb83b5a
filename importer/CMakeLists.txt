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
# PCA's tile products are Eigen GEMMs: without SIMD flags Eigen falls back to
# SSE2 and runs ~4x below this machine's FMA peak (docs/import.md). Only this
# file uses Eigen, so no differently-compiled copy of its templates can meet it.
# AVX-512 is left off: Zen 4 runs it at AVX2's width anyway, and GCC 12 warns
# (-Wmaybe-uninitialized) inside Eigen's AVX-512 kernels.
option(SUNLAPSE_NATIVE_PCA "Compile the PCA with -march=native" ON)
if(SUNLAPSE_NATIVE_PCA)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native SUNLAPSE_HAVE_MARCH_NATIVE)
  if(SUNLAPSE_HAVE_MARCH_NATIVE)
    set_source_files_properties(src/temporal_basis.cpp PROPERTIES COMPILE_OPTIONS "-march=native;-mno-avx512f")
  endif()
endif()
# ...and those products go to OpenBLAS through Eigen's BLAS backend
# (EIGEN_USE_BLAS): its single-threaded SSYRK builds the Gram matrix ~1.4x
# faster than Eigen's own kernel on this machine (docs/import.md,
# "Performance"), the same kernel numpy's X.T @ X runs. Without it (no
# libopenblas-dev) the PCA keeps Eigen's kernels, with the same results to
# float rounding.
option(SUNLAPSE_PCA_OPENBLAS "Run the PCA's matrix products on OpenBLAS" ON)
if(SUNLAPSE_PCA_OPENBLAS)
  set(BLA_VENDOR OpenBLAS)
  find_package(BLAS)
  if(BLAS_FOUND)
    set_property(SOURCE src/temporal_basis.cpp APPEND PROPERTY
                 COMPILE_DEFINITIONS EIGEN_USE_BLAS SUNLAPSE_PCA_OPENBLAS)
    target_link_libraries(sunlapse_importer PRIVATE BLAS::BLAS)
  else()
    message(STATUS "OpenBLAS not found (apt-get install libopenblas-dev): the PCA runs on Eigen's own kernels")
  endif()
endif()
