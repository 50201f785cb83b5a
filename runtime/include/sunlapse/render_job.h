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

// `sunlapse render`'s direct-light supersampling (RendererSettings::
// supersampling): 6 x 6 samples per pixel, resolved with Cycles' pixel
// filter, is the least that brings the demo hall's direct light within the
// 32 dB goal of Cycles at 9:02, 13:02 and 17:02 (4 x 4: 31.3 dB at 9:02;
// docs/runtime.md, "Anti-aliasing"). Real-time users (the viewer, host
// engines) keep RendererSettings' default of 1.
inline constexpr int kRenderSupersampling = 6;

struct RenderJob {
    std::filesystem::path pack;
    std::filesystem::path scene;  // empty: the pack's own
    std::vector<double> minutes;  // one, or a time-lapse's
    bool timelapse = false;       // numbered outputs OUT_0000.ext ...
    PixelSize size;               // 0x0: default_output_size(pack) (lookup_modes.h)
    ViewRequest view;             // --eye/--target/--yaw/--pitch/--yfov; empty: the named camera
    int terms = kLayerAll;        // LayerBits
    std::vector<AddSpec> adds;
    std::optional<float> exposure;  // unset: auto_exposure() of the middle frame
    std::filesystem::path output;   // .exr or .png
    RendererSettings settings = [] {
        RendererSettings s;
        s.supersampling = kRenderSupersampling;
        return s;
    }();
};

struct RenderResult {
    std::vector<std::filesystem::path> written;
    float exposure = 1;       // what PNGs were tone-mapped with
    std::string gl_renderer;  // the driver that drew them
};

// Checks everything it can before starting GL (output type, minutes, pack,
// scene, camera, size, the view and the scene's lightmap UVs against the
// pack's mode), then renders. Every problem is one Error; warnings
// (a scene that is not the baked one) go to warn().
RenderResult run_render_job(const RenderJob& job,
                            const std::function<void(const std::string&)>& warn);

}  // namespace sunlapse
