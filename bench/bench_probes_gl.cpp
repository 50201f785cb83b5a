// An added object's light with and without the pack's irradiance probes,
// against a Cycles render that includes it (docs/probes.md). Not a timing
// benchmark; scripts/measure_probes.sh runs it at the demo size.
//
//     bench_probes_gl LABEL PACK MINUTE OBJ.glb@X,Y,Z[,SCALE] REFERENCE.exr [OUT_DIR]
//
// Renders PACK at MINUTE with the object twice in one process: lit by the
// probes, and by the screen-space light behind it (the paper's way, the
// renderer's fallback without probes). The object's pixels are those where
// the two indirect-only renders differ (they are equal everywhere else:
// tests/ProbesGLTest.cpp). On those pixels, luminance of the full frame
// (direct + sky + indirect) against REFERENCE:
//     bias    = sum(runtime) / sum(reference)          (1 is right)
//     rel_rms = rms(runtime - reference) / mean(reference)
// and the same for the indirect + sky part alone, against REFERENCE minus the
// runtime's direct light (the direct term is the same in both renders).
// Prints one line: LABEL pixels N probes bias B rel_rms R ... screen bias B rel_rms R ...
// With OUT_DIR, writes the four renders there as EXR.
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "bench_args.h"
#include "sunlapse/error.h"
#include "sunlapse/gl_context.h"
#include "sunlapse/pack_scene.h"
#include "sunlapse/render_options.h"
#include "sunlapse/renderer.h"

namespace {

using namespace sunlapse;

Image render(const Pack& pack, const PackScene& scene, const DynamicObject& object, double minute,
             int terms) {
    Renderer renderer(pack, scene.scene, scene.camera);
    renderer.add_object(object);
    renderer.render(frame_inputs_at(pack, minute, terms));
    return renderer.read_linear();
}

double luminance(const Image& image, std::size_t p) {
    return 0.2126 * image.pixels[p * 3] + 0.7152 * image.pixels[p * 3 + 1] +
           0.0722 * image.pixels[p * 3 + 2];
}

struct Error2 {
    double bias = 0, rel_rms = 0;
};

Error2 masked_error(const Image& image, const Image& reference, const std::vector<bool>& mask) {
    double sum = 0, sum_ref = 0, sq = 0;
    long n = 0;
    for (std::size_t p = 0; p < mask.size(); ++p) {
        if (!mask[p]) continue;
        const double a = luminance(image, p), b = luminance(reference, p);
        sum += a;
        sum_ref += b;
        sq += (a - b) * (a - b);
        ++n;
    }
    Error2 e;
    if (n == 0 || sum_ref <= 0) return e;
    e.bias = sum / sum_ref;
    e.rel_rms = std::sqrt(sq / double(n)) / (sum_ref / double(n));
    return e;
}

Image minus(const Image& a, const Image& b) {
    Image out = a;
    for (std::size_t i = 0; i < out.pixels.size(); ++i) out.pixels[i] -= b.pixels[i];
    return out;
}

}  // namespace

// --help (bench_args.h): the usage lines of this file's head comment.
constexpr const char* kUsage =
    "usage: bench_probes_gl LABEL PACK MINUTE OBJ.glb@X,Y,Z[,SCALE] REFERENCE.exr [OUT_DIR]\n(what "
    "it measures: the head of bench/bench_probes_gl.cpp; its figures: docs/)\n";

int main(int argc, char** argv) {
    if (sunlapse::bench::asked_for_help(argc, argv, kUsage)) return 0;
    if (argc < 6 || argc > 7) {
        std::fprintf(stderr,
                     "usage: bench_probes_gl LABEL PACK MINUTE OBJ.glb@X,Y,Z[,SCALE] "
                     "REFERENCE.exr [OUT_DIR]\n");
        return 2;
    }
    try {
        const std::string label = argv[1];
        const std::filesystem::path pack_path = argv[2];
        const double minute = check_minute(std::stod(argv[3]), "MINUTE");
        const AddSpec add = parse_add(argv[4]);
        const Image reference = read_image(argv[5]);
        gl::HeadlessContext context;
        const Pack pack = read_pack(pack_path);
        if (!pack.probes) throw Error(pack_path.string() + ": the pack has no probes");
        Pack screen_pack = pack;
        screen_pack.probes.reset();
        const PackScene scene = load_pack_scene(pack, pack_path, {}, [](const std::string& w) {
            std::fprintf(stderr, "warning: %s\n", w.c_str());
        });
        DynamicObject object;
        object.scene = load_gltf(add.object);
        object.position_m = add.position_m;
        object.scale = add.scale;
        const int light = kLayerIndirect | kLayerSky;
        const Image probes_full = render(pack, scene, object, minute, kLayerAll);
        const Image screen_full = render(screen_pack, scene, object, minute, kLayerAll);
        const Image probes_light = render(pack, scene, object, minute, light);
        const Image screen_light = render(screen_pack, scene, object, minute, light);
        if (!reference.same_size(probes_full))
            throw Error(std::string(argv[5]) + ": is " + std::to_string(reference.width) + "x" +
                        std::to_string(reference.height) + ", the pack renders " +
                        std::to_string(probes_full.width) + "x" +
                        std::to_string(probes_full.height));
        std::vector<bool> mask(probes_full.pixel_count(), false);
        long pixels = 0;
        for (std::size_t p = 0; p < mask.size(); ++p)
            for (int c = 0; c < 3; ++c)
                if (probes_light.pixels[p * 3 + c] != screen_light.pixels[p * 3 + c]) {
                    mask[p] = true;
                    ++pixels;
                    break;
                }
        // The reference's sky + indirect on the object: itself minus the
        // runtime's direct light, which both renders share.
        const Image direct = minus(probes_full, probes_light);
        const Image reference_light = minus(reference, direct);
        const Error2 pf = masked_error(probes_full, reference, mask);
        const Error2 sf = masked_error(screen_full, reference, mask);
        const Error2 pl = masked_error(probes_light, reference_light, mask);
        const Error2 sl = masked_error(screen_light, reference_light, mask);
        std::printf(
            "%s pixels %ld probes: full bias %.3f rel_rms %.3f, light bias %.3f rel_rms %.3f | "
            "screen: full bias %.3f rel_rms %.3f, light bias %.3f rel_rms %.3f\n",
            label.c_str(), pixels, pf.bias, pf.rel_rms, pl.bias, pl.rel_rms, sf.bias, sf.rel_rms,
            sl.bias, sl.rel_rms);
        if (argc == 7) {
            const std::filesystem::path out = argv[6];
            std::filesystem::create_directories(out);
            write_exr(out / (label + "_probes.exr"), probes_full);
            write_exr(out / (label + "_screen.exr"), screen_full);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_probes_gl: %s\n", e.what());
        return 1;
    }
    return 0;
}
