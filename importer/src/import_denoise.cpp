#include "sunlapse/import_denoise.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "sunlapse/atlas_import.h"
#include "sunlapse/error.h"
#include "sunlapse/image.h"
#include "sunlapse/pdiff_parts.h"

namespace sunlapse {

namespace {

std::string options_text(const DenoiseOptions& o) {
    std::string text = "search radius " + std::to_string(o.search_radius) + ", patch radius " +
                       std::to_string(o.patch_radius) + ", k " + format_number(o.strength);
    if (o.tile_height > 0) text += ", per " + std::to_string(o.tile_height) + "-row face";
    return text;
}

}  // namespace

int band_window_radius(const DenoiseOptions& options) {
    return options.search_radius + options.patch_radius + 2;
}

double image_rms(const Image& image) {
    if (image.pixels.empty()) return 0;
    double sum = 0;
    for (float v : image.pixels) sum += double(v) * double(v);
    return std::sqrt(sum / double(image.pixels.size()));
}

Image band_equivalent_noise(const Image& noise, int window_radius) {
    const int w = noise.width, h = noise.height, channels = noise.channels;
    double gain = 0;
    for (float k : pdiff::kBlurKernel) gain += double(k) * double(k);
    const std::size_t n = noise.pixel_count();
    std::vector<float> plane(n), blurred(n), scratch(n);
    // Integral image of blur(noise)^2: any window's sum in four reads.
    std::vector<double> integral(std::size_t(w + 1) * std::size_t(h + 1));
    auto sat = [&](int x, int y) -> double& { return integral[std::size_t(y) * (w + 1) + x]; };
    Image out(w, h, channels, 0.0f);
    for (int c = 0; c < channels; ++c) {
        for (std::size_t i = 0; i < n; ++i) plane[i] = noise.pixels[i * channels + c];
        pdiff::blur(plane.data(), blurred.data(), scratch.data(), w, h);
        for (int y = 0; y < h; ++y) {
            double row = 0;
            for (int x = 0; x < w; ++x) {
                const double v = blurred[std::size_t(y) * w + x];
                row += v * v;
                sat(x + 1, y + 1) = sat(x + 1, y) + row;
            }
        }
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const int x0 = std::max(0, x - window_radius),
                          x1 = std::min(w, x + window_radius + 1);
                const int y0 = std::max(0, y - window_radius),
                          y1 = std::min(h, y + window_radius + 1);
                const double sum = sat(x1, y1) - sat(x0, y1) - sat(x1, y0) + sat(x0, y0);
                const double count = double(x1 - x0) * double(y1 - y0);
                out.at(x, y, c) = float(std::sqrt(std::max(0.0, sum) / count) / gain);
            }
    }
    return out;
}

DenoiseDecision decide_denoise(const Bake& bake, const std::vector<int>& usable_frames,
                               DenoiseMode mode, ReferenceMode reference,
                               const DenoiseOptions& options) {
    DenoiseDecision d;
    d.options = options;
    const Manifest& m = bake.manifest;
    // Cubemap strips stack six faces that are not neighbours across their
    // borders (docs/cubemap.md): patches and neighbours stay inside a face.
    if (m.mode == "cubemap") d.options.tile_height = m.width;
    const auto missing = std::find_if(usable_frames.begin(), usable_frames.end(),
                                      [&](int t) { return bake.noise[t].pixels.empty(); });
    if (mode == DenoiseMode::Off) {
        d.reason = "off (--denoise off)";
        return d;
    }
    if (mode == DenoiseMode::On && missing != usable_frames.end()) {
        const ManifestFrame& f = m.frames[*missing];
        throw Error("--denoise on: " + frame_label(f) +
                    " has no noise image (manifest key 'noise'); denoising needs the two "
                    "half-sample renders' noise/NNNN.exr of every sunlit frame");
    }
    // Nothing to denoise, asked or not (with --denoise on this claimed "every
    // usable frame (0) denoised" and a denoised report).
    if (usable_frames.empty()) {
        d.reason = "off (no usable frames)";
        return d;
    }
    if (mode == DenoiseMode::Auto) {
        if (missing != usable_frames.end()) {
            d.reason =
                "off (frame " + std::to_string(m.frames[*missing].index) + " has no noise image)";
            return d;
        }
        if (reference == ReferenceMode::AsBaked) {
            d.reason = "off (--reference baked judges the frames as baked)";
            return d;
        }
    }
    d.apply = true;
    d.reason = "every usable frame (" + std::to_string(usable_frames.size()) +
               ") denoised, dual-buffer non-local means (" + options_text(d.options) + ")";
    // An atlas packs unrelated surface charts side by side: bake_denoise_guide()
    // keeps candidates and patches inside each chart (docs/atlas.md "Denoising").
    if (m.mode == "atlas") d.reason += ", within each atlas chart (TEXCOORD_1 islands)";
    if (m.mode == "screen" && !m.features_normal.empty())
        d.reason += ", guided by the bake's screen features (" + m.features_normal + " sigma " +
                    format_number(kFeatureNormalSigma) + ", " + m.features_albedo + " sigma " +
                    format_number(kFeatureAlbedoSigma) + ")";
    return d;
}

DenoiseGuide bake_denoise_guide(const Bake& bake) {
    return bake_denoise_guide(bake.dir, bake.manifest);
}

DenoiseGuide bake_denoise_guide(const std::filesystem::path& dir, const Manifest& m) {
    // An atlas is denoised within each chart (docs/atlas.md "Denoising").
    if (m.mode == "atlas") return atlas_denoise_guide(atlas_pack_scene(dir, m).scene, m);
    DenoiseGuide guide;
    if (m.mode != "screen" || m.features_normal.empty()) return guide;
    for (const auto& [file, sigma, key] :
         {std::tuple{m.features_normal, kFeatureNormalSigma, "features.normal"},
          std::tuple{m.features_albedo, kFeatureAlbedoSigma, "features.albedo"}}) {
        const std::filesystem::path path = dir / file;
        std::error_code ec;
        if (!std::filesystem::exists(path, ec))
            throw Error(path.string() + ": missing, though the manifest names it (" + key +
                        "); rerun sunlapse bake, or import with --denoise off");
        const std::string remedy =
            std::string(" (") + key + "; rerun sunlapse bake, or import with --denoise off)";
        // The bake writes RGB EXRs; a grey one (read_image() would spread its
        // Y over R, G and B) or one without R, G, B guides nothing it should.
        if (check_exr(path, m.width, m.height, /*read_pixels=*/false) == "missing R, G, B channels")
            throw Error(path.string() + ": missing R, G, B channels" + remedy);
        Image image;
        try {
            image = read_image(path);
        } catch (const Error& e) {
            throw Error(e.what() + remedy);  // read_image() names the file
        }
        if (image.width != m.width || image.height != m.height)
            throw Error(path.string() + ": the feature image is " + size_text(image) +
                        ", the bake's frames " + size_text(m));
        // A NaN here spreads through the denoiser into every later stage,
        // and was first named as the pack's non-finite coefficients.
        long bad = 0;
        std::size_t first = 0;
        for (std::size_t i = 0; i < image.pixels.size(); ++i)
            if (!std::isfinite(image.pixels[i]) && bad++ == 0) first = i;
        if (bad > 0) {
            const std::size_t pixel = first / std::size_t(image.channels);
            throw Error(path.string() + ": " + std::to_string(bad) + " non-finite value" +
                        (bad == 1 ? "" : "s") + " in the feature image, first at x " +
                        std::to_string(pixel % std::size_t(image.width)) + ", y " +
                        std::to_string(pixel / std::size_t(image.width)) +
                        " (rerun sunlapse bake, or import with --denoise off)");
        }
        guide.features.push_back({std::move(image), sigma});
    }
    return guide;
}

DenoisedFrame denoise_for_judging(const Image& indirect, const Image& noise,
                                  const DenoiseOptions& options, double* noise_rms,
                                  const DenoiseGuide& guide) {
    DenoisedFrame d = denoise_frame(indirect, noise, options, guide);
    if (noise_rms) *noise_rms = image_rms(d.noise);
    d.noise = band_equivalent_noise(d.noise, band_window_radius(options));
    return d;
}

void denoise_bake_frames(Bake& bake, const std::vector<int>& frames, const DenoiseOptions& options,
                         const std::function<void(int t, double noise_rms)>& on_frame) {
    denoise_bake_frames(bake, frames, options, bake_denoise_guide(bake), on_frame);
}

void denoise_bake_frames(Bake& bake, const std::vector<int>& frames, const DenoiseOptions& options,
                         const DenoiseGuide& guide,
                         const std::function<void(int t, double noise_rms)>& on_frame) {
    for (int t : frames) {
        double noise_rms = 0;
        DenoisedFrame d =
            denoise_for_judging(bake.indirect[t], bake.noise[t], options, &noise_rms, guide);
        bake.indirect[t] = std::move(d.indirect);
        bake.noise[t] = std::move(d.noise);
        if (on_frame) on_frame(t, noise_rms);
    }
}

}  // namespace sunlapse
