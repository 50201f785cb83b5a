#include "sunlapse/adaptive_bake.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <optional>

#include "sunlapse/keyframes.h"
#include "sunlapse/progress.h"
#include "sunlapse/tonemap.h"

namespace sunlapse {

namespace fs = std::filesystem;

namespace {

struct RenderedFrame {
    Image direct;
    Image indirect;
};

}  // namespace

AdaptiveBakeSummary run_adaptive_bake(const BakeOptions& options, const MaxFailing& max_failing) {
    BakeJob job = prepare_bake(options, /*with_programs=*/true);
    const Manifest& plan = job.manifest;
    const int n = int(plan.frames.size());
    std::vector<bool> sun_up(std::size_t(n), false);
    for (int i = 0; i < n; ++i) sun_up[i] = plan.frames[i].sun_up();

    bool sky_done = false;
    Image sky;
    std::map<int, RenderedFrame> frames;
    const auto load = [&](int i) -> const RenderedFrame& {
        auto it = frames.find(i);
        if (it != frames.end()) return it->second;
        RenderedFrame f;
        f.direct = read_image(job.bake_dir / direct_image_path(i));
        const Image gi = read_image(job.bake_dir / gi_image_path(i));
        f.indirect = subtract_direct(gi, f.direct, "frame " + std::to_string(i)).image;
        return frames.emplace(i, std::move(f)).first->second;
    };
    const auto render = [&](const std::vector<int>& wanted) {
        // Frames already valid from an earlier (interrupted) run are not rendered again.
        const std::vector<int> todo = frames_to_render(job, wanted);
        const bool need_sky = !sky_done && !sky_problem(job).empty();
        if (!todo.empty() || need_sky) {
            Progress progress("bake --adaptive", int(todo.size()), options.terminal);
            render_frames(job, todo, need_sky, &progress);
        }
        if (!sky_done) {
            sky = read_image(job.bake_dir / kSkyImagePath);
            sky_done = true;
        }
    };

    std::optional<float> exposure;
    PdiffOptions metric;
    metric.fov_degrees = default_fov_degrees(plan.width);
    const long allowed = max_failing.pixels_for(long(plan.width) * long(plan.height));
    const auto composite = [&](int i, const Image& indirect) {
        Image out = load(i).direct;
        const float s = float(plan.frames[i].sky_scale);
        for (std::size_t p = 0; p < out.pixels.size(); ++p)
            out.pixels[p] += s * sky.pixels[p] + std::max(0.0f, indirect.pixels[p]);
        return out;
    };
    const auto middle_ok = [&](int a, int mid, int b) {
        if (!exposure) {
            float lowest = std::numeric_limits<float>::infinity();
            for (int i = 0; i < n; ++i)
                if (sun_up[i] && frame_problem(job, i).empty())
                    lowest = std::min(lowest, auto_exposure(composite(i, load(i).indirect)));
            exposure = std::isfinite(lowest) ? lowest : 1.0f;
        }
        const RenderedFrame& fa = load(a);
        const RenderedFrame& fb = load(b);
        const double alpha = double(plan.frames[mid].minute - plan.frames[a].minute) /
                             double(plan.frames[b].minute - plan.frames[a].minute);
        Image interpolated = fa.indirect;
        for (std::size_t p = 0; p < interpolated.pixels.size(); ++p)
            interpolated.pixels[p] =
                float((1 - alpha) * fa.indirect.pixels[p] + alpha * fb.indirect.pixels[p]);
        metric.threshold_pixels = allowed + 1;
        const PdiffResult r =
            perceptual_diff(display_from_linear(composite(mid, load(mid).indirect), *exposure),
                            display_from_linear(composite(mid, interpolated), *exposure), metric);
        return r.pixels_failed <= allowed;
    };

    AdaptiveBakeSummary summary;
    summary.frame_count = n;
    summary.rendered = adaptive_bake(sun_up, render, middle_ok);
    if (summary.rendered.empty()) render({});  // a night-only day still gets its sky
    std::cerr << "sunlapse bake --adaptive: rendered " << summary.rendered.size() << " of " << n
              << " frames (" << std::count(sun_up.begin(), sun_up.end(), true)
              << " with the sun up)\n";
    return summary;
}

}  // namespace sunlapse
