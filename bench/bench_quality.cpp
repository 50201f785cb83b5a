// The runtime against Cycles, as a viewer sees them: PSNR and Yee's failing
// pixels (definitions in tests/support/runtime_quality.h). Not a timing
// benchmark; scripts/measure_quality.sh runs it on the demo-size bake and
// docs/runtime.md ("Quality against Cycles") records its figures.
//
//     bench_quality [--mask=MASK.exr] LABEL IMAGE REFERENCE [F [EXPOSURE_FROM]]
//
// --mask: the figures over the pixels where MASK > 0.5 only (an added
// object's pixels: scripts/measure_add.sh).
// With F > 1, IMAGE's first term was rendered F times larger and goes through
// Cycles' pixel filter first (runtime_quality.h: cycles_pixel_filter). EXPOSURE_FROM (an
// image sum like the others, default REFERENCE) is the image whose
// auto_exposure() both are shown with.
// IMAGE and REFERENCE are linear EXRs, each optionally a sum of scaled images:
// `gi.exr+0.73*sky.exr` is the Cycles render of sun + sky at s(t) = 0.73.
// Prints one line: LABEL psnr_db P failing_percent F failing N/M exposure E.
//
//     bench_quality --denoise BAKE FRAME OUT.exr [FEATURE.exr=SIGMA]...
//
// writes manifest frame FRAME's indirect light (GI - direct) as the importer
// denoises it (denoise_frame, default options), guided by the features
// given: what the pack's indirect light would be without PCA and keyframes,
// to split the composite's error by cause (docs/runtime.md).
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "../tests/support/runtime_quality.h"
#include "sunlapse/bake_reader.h"
#include "sunlapse/denoise.h"
#include "sunlapse/image.h"

namespace {

// "a.exr+0.5*b.exr+c.exr" -> a + 0.5 b + c; the first image is filtered down
// by `factor` when it is > 1.
sunlapse::Image read_sum(const std::string& expression, int factor = 1) {
    sunlapse::Image sum;
    std::size_t start = 0;
    while (start <= expression.size()) {
        std::size_t end = expression.find('+', start);
        if (end == std::string::npos) end = expression.size();
        const std::string term = expression.substr(start, end - start);
        double scale = 1;
        std::string path = term;
        if (const std::size_t star = term.find('*'); star != std::string::npos) {
            scale = std::stod(term.substr(0, star));
            path = term.substr(star + 1);
        }
        sunlapse::Image image = sunlapse::quality::read_rgb(path);
        if (start == 0 && factor > 1) image = sunlapse::quality::cycles_pixel_filter(image, factor);
        if (sum.pixels.empty())
            sum = sunlapse::quality::sun_and_sky(sunlapse::Image(image.width, image.height, 3),
                                                 image, scale);
        else
            sum = sunlapse::quality::sun_and_sky(sum, image, scale);
        start = end + 1;
    }
    return sum;
}

int denoise_one(int argc, char** argv) {
    if (argc < 5) {
        std::fprintf(stderr,
                     "usage: bench_quality --denoise BAKE FRAME OUT.exr [FEATURE.exr=SIGMA]...\n");
        return 2;
    }
    const sunlapse::Bake bake = sunlapse::read_bake(argv[2]);
    const int frame = std::stoi(argv[3]);
    if (frame < 0 || frame >= int(bake.indirect.size()) || bake.noise[frame].pixels.empty())
        throw sunlapse::Error(std::string(argv[2]) + ": frame " + argv[3] +
                              " is not a rendered frame with a noise image");
    sunlapse::DenoiseGuide guide;
    for (int i = 5; i < argc; ++i) {
        const std::string arg = argv[i];
        const std::size_t eq = arg.rfind('=');
        if (eq == std::string::npos)
            throw sunlapse::Error("feature '" + arg + "' is not FILE=SIGMA");
        guide.features.push_back(
            {sunlapse::read_image(arg.substr(0, eq)), std::stod(arg.substr(eq + 1))});
    }
    const sunlapse::DenoisedFrame d =
        sunlapse::denoise_frame(bake.indirect[frame], bake.noise[frame], {}, guide);
    sunlapse::write_exr(argv[4], d.indirect);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc > 1 && std::string(argv[1]) == "--denoise") {
        try {
            return denoise_one(argc, argv);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "bench_quality: error: %s\n", e.what());
            return 2;
        }
    }
    std::string mask;
    if (argc > 1 && std::string(argv[1]).rfind("--mask=", 0) == 0) {
        mask = std::string(argv[1]).substr(7);
        ++argv;
        --argc;
    }
    if (argc < 4 || argc > 6) {
        std::fprintf(
            stderr,
            "usage: bench_quality [--mask=MASK.exr] LABEL IMAGE[+S*IMAGE] REFERENCE[+S*IMAGE] [F "
            "[EXPOSURE_FROM]]\n");
        return 2;
    }
    try {
        const sunlapse::Image image = read_sum(argv[2], argc >= 5 ? std::stoi(argv[4]) : 1);
        const sunlapse::Image reference = read_sum(argv[3]);
        const float exposure = sunlapse::auto_exposure(argc == 6 ? read_sum(argv[5]) : reference);
        const sunlapse::quality::Figures f =
            mask.empty() ? sunlapse::quality::compare(image, reference, exposure)
                         : sunlapse::quality::compare_in_mask(image, reference, exposure,
                                                              sunlapse::quality::read_rgb(mask));
        std::printf("%s psnr_db %.2f failing_percent %.2f failing %ld/%ld exposure %.4g\n", argv[1],
                    f.psnr_db, f.failing_percent(), f.pixels_failed, f.pixels, f.exposure);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_quality: error: %s\n", e.what());
        return 2;
    }
    return 0;
}
