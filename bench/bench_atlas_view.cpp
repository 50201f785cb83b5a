// A free-camera (atlas mode) view against Cycles at the demo size, over the
// scene's surfaces (tests/support/atlas_view.h). Not a timing benchmark;
// scripts/measure_atlas.sh runs it and docs/atlas.md records its figures.
//
//     bench_atlas_view SCENE.glb EYE TARGET YFOV_DEG RUNTIME RUNTIME_X4 CYCLES0 CYCLES1
//
// RUNTIME: `sunlapse render --eye EYE --target TARGET --yfov YFOV` at the
// references' size; RUNTIME_X4 the same 4x larger (then filtered like Cycles);
// CYCLES0/1: blender_reference.py from the same eye with seeds 0 and 1.
// Prints PSNR and Yee's failing pixels of each against CYCLES0, with ONE
// exposure (auto_exposure of CYCLES0), and of CYCLES1 (the reference's own noise),
// and each one's mean luminance over the surfaces / CYCLES0's (mean_ratio).
#include <cstdio>
#include <exception>
#include <string>

#include "../tests/support/atlas_view.h"

namespace {

glm::vec3 parse_point(const std::string& text) {
    glm::vec3 p;
    if (std::sscanf(text.c_str(), "%f,%f,%f", &p.x, &p.y, &p.z) != 3)
        throw sunlapse::Error("expected X,Y,Z, got '" + text + "'");
    return p;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace sunlapse;
    if (argc != 9) {
        std::fprintf(stderr,
                     "usage: bench_atlas_view SCENE.glb EYE TARGET YFOV_DEG RUNTIME RUNTIME_X4 "
                     "CYCLES0 CYCLES1\n");
        return 2;
    }
    try {
        const Image cycles0 = quality::read_rgb(argv[7]);
        const Image cycles1 = quality::read_rgb(argv[8]);
        const Image mask =
            test::geometry_mask(load_gltf(argv[1]), parse_point(argv[2]), parse_point(argv[3]),
                                std::stof(argv[4]), cycles0.width, cycles0.height);
        const float exposure = auto_exposure(cycles0);
        const auto report = [&](const char* label, const Image& image) {
            const quality::Figures f = test::compare_surfaces(
                test::outside_mask_from(image, cycles0, mask), cycles0, exposure, mask);
            // The mean over the surfaces against Cycles': a bias of the whole view.
            const double mean_ratio =
                test::mean_luminance(image, mask) / test::mean_luminance(cycles0, mask);
            std::printf(
                "%s psnr_db %.2f failing_percent %.2f failing %ld/%ld exposure %g mean_ratio "
                "%.4f\n",
                label, f.psnr_db, f.failing_percent(), f.pixels_failed, f.pixels,
                double(f.exposure), mean_ratio);
        };
        report("runtime", quality::read_rgb(argv[5]));
        report("runtime_antialiased", quality::cycles_pixel_filter(quality::read_rgb(argv[6]), 4));
        report("cycles_seed1", cycles1);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_atlas_view: %s\n", e.what());
        return 1;
    }
    return 0;
}
