# sunlapse_importer: indirect = GI - direct, the perceptual metric, keyframes,
# PCA over time and the pack writer.
file(GLOB importer_sources CONFIGURE_DEPENDS src/*.cpp)
add_library(sunlapse_importer STATIC ${importer_sources})
add_library(sunlapse::importer ALIAS sunlapse_importer)
target_include_directories(sunlapse_importer PUBLIC include PRIVATE src)
target_link_libraries(sunlapse_importer PUBLIC sunlapse::runtime sunlapse::core Eigen3::Eigen PRIVATE sunlapse::warnings)
