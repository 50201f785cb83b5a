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
//
//     bench_quality --edge-mask FEATURE.exr RADIUS OUT.exr
//
// writes a mask of the pixels near the feature's edges (edge_mask below).
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "../tests/support/runtime_quality.h"
#include "bench_args.h"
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

// --edge-mask FEATURE.exr RADIUS OUT.exr: 1 within RADIUS pixels of a place
// where the feature changes by more than 0.5 between neighbours (a normal
// turning by 30 degrees or more), 0 elsewhere; OUT_not.exr the complement.
// With --mask= it splits the failing pixels into geometric edges and the rest.
int edge_mask(char** argv) {
    const sunlapse::Image f = sunlapse::read_image(argv[2]);
    const int r = std::stoi(argv[3]);
    sunlapse::Image edge(f.width, f.height, 3, 0.0f), rest(f.width, f.height, 3, 1.0f);
    const auto differs = [&](int x, int y, int u, int v) {
        double d2 = 0;
        for (int c = 0; c < f.channels; ++c) {
            const double d = double(f.at(x, y, c)) - double(f.at(u, v, c));
            d2 += d * d;
        }
        return d2 > 0.25;
    };
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x) {
            if (!((x + 1 < f.width && differs(x, y, x + 1, y)) ||
                  (y + 1 < f.height && differs(x, y, x, y + 1))))
                continue;
            for (int v = std::max(0, y - r); v <= std::min(f.height - 1, y + 1 + r); ++v)
                for (int u = std::max(0, x - r); u <= std::min(f.width - 1, x + 1 + r); ++u)
                    for (int c = 0; c < 3; ++c) {
                        edge.at(u, v, c) = 1.0f;
                        rest.at(u, v, c) = 0.0f;
                    }
        }
    const std::string out = argv[4];
    sunlapse::write_exr(out, edge);
    sunlapse::write_exr(out.substr(0, out.size() - 4) + "_not.exr", rest);
    return 0;
}

}  // namespace

// --help (bench_args.h): the usage lines of this file's head comment.
constexpr const char* kUsage =
    "usage: bench_quality [--mask=MASK.exr] LABEL IMAGE REFERENCE [F [EXPOSURE_FROM]]\n       "
    "bench_quality --denoise BAKE FRAME OUT.exr [FEATURE.exr=SIGMA]...\n       bench_quality "
    "--edge-mask FEATURE.exr RADIUS OUT.exr\n(what it measures: the head of "
    "bench/bench_quality.cpp; its figures: docs/)\n";

int main(int argc, char** argv) {
    if (sunlapse::bench::asked_for_help(argc, argv, kUsage)) return 0;
    if (argc == 5 && std::string(argv[1]) == "--edge-mask") return edge_mask(argv);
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
