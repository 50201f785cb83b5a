// `sunlapse render` as a library call: a pack, its scene, one minute or a
// time-lapse, into EXR (linear) or PNG (tone-mapped) files, headless.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sunlapse/render_options.h"
#include "sunlapse/renderer.h"

namespace sunlapse {

// `sunlapse render`'s direct light (RendererSettings::supersampling and
// jitter_passes): 3 x 3 samples per pixel in 4 jittered passes, resolved with
// Cycles' pixel filter. The same 36 samples as the 6 x 6 grid it replaced,
// in about the same time and a quarter of the memory, but in a rotated
// pattern: against Cycles at 9:02 / 13:02 / 17:02 the demo hall's direct
// light went from 34.9 / 47.4 / 39.8 dB to 39.3 / 49.8 / 41.9 dB
// (docs/runtime.md, "Anti-aliasing"). Real-time users (the viewer, host
// engines) keep RendererSettings' defaults of 1 and 1.
inline constexpr int kRenderSupersampling = 3;
inline constexpr int kRenderJitterPasses = 4;

struct RenderJob {
    std::filesystem::path pack;
    std::filesystem::path scene;  // empty: the pack's own
    std::vector<double> minutes;  // one, or a time-lapse's
    bool timelapse = false;       // numbered outputs OUT_0000.ext ...
    PixelSize size;               // 0x0: default_output_size(pack) (lookup_modes.h)
    ViewRequest view;             // --eye/--target/--yaw/--pitch/--yfov; empty: the named camera
    int terms = kLayerAll;        // LayerBits
    std::vector<AddSpec> adds;
    std::optional<float> exposure;  // unset: auto_exposure() at brightest_minute() of `minutes` (PNG)
    std::filesystem::path output;   // .exr or .png
    RendererSettings settings = [] {
        RendererSettings s;
        s.supersampling = kRenderSupersampling;
        s.jitter_passes = kRenderJitterPasses;
        return s;
    }();
};

struct RenderResult {
    std::vector<std::filesystem::path> written;
    float exposure = 1;       // what PNGs were tone-mapped with (1 for EXR, which is linear)
    std::string gl_renderer;  // the driver that drew them
};

// Checks everything it can before starting GL (output type, minutes, pack,
// scene, camera, size, the view and the scene's lightmap UVs against the
// pack's mode), then renders. Every problem is one Error; warnings
// (a scene that is not the baked one) go to warn(). written(path), when
// given, is called as each output is written (a time-lapse's progress);
// still_pass(done, passes) after each direct-light pass of a still (a single
// minute: Renderer::render's on_pass), for a still that takes minutes.
RenderResult run_render_job(
    const RenderJob& job, const std::function<void(const std::string&)>& warn,
    const std::function<void(const std::filesystem::path&)>& written = nullptr,
    const std::function<void(int done, int passes)>& still_pass = nullptr);

}  // namespace sunlapse
