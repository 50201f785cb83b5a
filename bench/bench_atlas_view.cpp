// A free-camera (atlas mode) view against Cycles at the demo size
// (tests/support/atlas_view.h). Not a timing benchmark; scripts/measure_atlas.sh
// runs it and docs/atlas.md records its figures.
//
//     bench_atlas_view SCENE.glb EYE TARGET YFOV_DEG RUNTIME RUNTIME_X4|- CYCLES0 CYCLES1
//
// RUNTIME: `sunlapse render --eye EYE --target TARGET --yfov YFOV` at the
// references' size; RUNTIME_X4 the same 4x larger (then filtered like
// Cycles), or - for none; CYCLES0/1: blender_reference.py from the same eye
// with seeds 0 and 1. With ONE exposure (auto_exposure of CYCLES0), prints
// PSNR and Yee's failing pixels:
//   over the surfaces (the pixels whose ray hits the scene, less a rim):
//     runtime / runtime_antialiased vs CYCLES0, as before;
//     runtime vs the mean of CYCLES0 and CYCLES1 (runtime_vs_mean): a
//       reference with half the noise variance of either;
//     cycles_seed1 vs CYCLES0: the references' own noise, two renders'
//       worth; the mean's noise against the truth is a quarter of that
//       variance (+6.02 dB, printed as mean_reference_noise_psnr_db);
//   over the whole frame (sky pixels too, full_frame_*): the runtime vs the
//     mean, and CYCLES1 vs CYCLES0.
// mean_ratio: each one's mean luminance over the surfaces / CYCLES0's.
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "../tests/support/atlas_view.h"
#include "bench_args.h"

namespace {

glm::vec3 parse_point(const std::string& text) {
    glm::vec3 p;
    if (std::sscanf(text.c_str(), "%f,%f,%f", &p.x, &p.y, &p.z) != 3)
        throw sunlapse::Error("expected X,Y,Z, got '" + text + "'");
    return p;
}

}  // namespace

// --help (bench_args.h): the usage lines of this file's head comment.
constexpr const char* kUsage =
    "usage: bench_atlas_view SCENE.glb EYE TARGET YFOV_DEG RUNTIME RUNTIME_X4|- CYCLES0 "
    "CYCLES1\n(what it measures: the head of bench/bench_atlas_view.cpp; its figures: docs/)\n";

int main(int argc, char** argv) {
    if (sunlapse::bench::asked_for_help(argc, argv, kUsage)) return 0;
    using namespace sunlapse;
    if (argc != 9) {
        std::fprintf(stderr,
                     "usage: bench_atlas_view SCENE.glb EYE TARGET YFOV_DEG RUNTIME RUNTIME_X4|- "
                     "CYCLES0 CYCLES1\n");
        return 2;
    }
    try {
        const Image cycles0 = quality::read_rgb(argv[7]);
        const Image cycles1 = quality::read_rgb(argv[8]);
        if (!cycles0.same_size(cycles1)) throw Error("the two Cycles references differ in size");
        Image mean_reference = cycles0;
        for (std::size_t i = 0; i < mean_reference.pixels.size(); ++i)
            mean_reference.pixels[i] = 0.5f * (cycles0.pixels[i] + cycles1.pixels[i]);
        const Image mask =
            test::geometry_mask(load_gltf(argv[1]), parse_point(argv[2]), parse_point(argv[3]),
                                std::stof(argv[4]), cycles0.width, cycles0.height);
        const Image whole(cycles0.width, cycles0.height, 3, 1.0f);
        const float exposure = auto_exposure(cycles0);
        // surfaces_only: the other pixels take the reference's before the
        // metric runs (it looks at neighbourhoods, atlas_view.h).
        const auto report = [&](const char* label, const Image& image, const Image& reference,
                                bool surfaces_only) {
            const Image shown = surfaces_only ? test::outside_mask_from(image, reference, mask)
                                              : quality::rgb_of(image);
            const quality::Figures f =
                test::compare_surfaces(shown, reference, exposure, surfaces_only ? mask : whole);
            // The mean over the surfaces against Cycles': a bias of the whole view.
            const double mean_ratio =
                test::mean_luminance(image, mask) / test::mean_luminance(cycles0, mask);
            std::printf(
                "%s psnr_db %.2f failing_percent %.2f failing %ld/%ld exposure %g mean_ratio "
                "%.4f\n",
                label, f.psnr_db, f.failing_percent(), f.pixels_failed, f.pixels,
                double(f.exposure), mean_ratio);
            return f;
        };
        const Image runtime = quality::read_rgb(argv[5]);
        report("runtime", runtime, cycles0, true);
        if (std::string(argv[6]) != "-")
            report("runtime_antialiased",
                   quality::cycles_pixel_filter(quality::read_rgb(argv[6]), 4), cycles0, true);
        report("runtime_vs_mean", runtime, mean_reference, true);
        const quality::Figures noise = report("cycles_seed1", cycles1, cycles0, true);
        std::printf("mean_reference_noise_psnr_db %.2f\n", noise.psnr_db + 10 * std::log10(4.0));
        report("full_frame_runtime_vs_mean", runtime, mean_reference, false);
        report("full_frame_cycles_seed1", cycles1, cycles0, false);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_atlas_view: %s\n", e.what());
        return 1;
    }
    return 0;
}
