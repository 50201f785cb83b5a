// sunlapse view PACK [--scene S.glb] [--minute M] [--exposure E] [--speed M_PER_S]
//               [--screenshot-after N --screenshot FILE] [--scripted-input STEPS]
// A window: the pack over its scene at any minute (docs/runtime.md, "Viewer").
// Built only with the GL runtime (SUNLAPSE_BUILD_GL).
#if SUNLAPSE_HAVE_GL
#include <memory>
#include <vector>

#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/render_options.h"
#include "sunlapse/viewer.h"
#include "verbs.h"

namespace sunlapse::cli {
namespace {

struct ViewArgs {
    std::string pack, scene, time, screenshot, script;
    float speed_m_per_s = ViewControls{}.speed_m_per_s;
    double minute = 0;
    float exposure = 0;
    int screenshot_after = 0;
};

const Registration registration(70, [](CLI::App& app) {
    auto a = std::make_shared<ViewArgs>();
    CLI::App* verb = app.add_subcommand("view", "Look at a pack over its scene in a window");
    verb->add_option("pack", a->pack, "The pack (.pack.exr)")->required();
    verb->add_option("--scene", a->scene, "Scene glTF (default: the one the pack was baked from)");
    verb->add_option("--minute", a->minute, "Start at this minute of the day (0 to 1439)")
        ->check(finite_number(0, kMinutesPerDay - 1));
    verb->add_option("--time", a->time, "Start at this time of day, HH:MM");
    verb->add_option("--exposure", a->exposure,
                     "Start exposure (default: automatic, for the day's brightest minute)")
        ->check(positive_number(1e30));
    verb->add_option("--screenshot-after", a->screenshot_after,
                     "Scripted: after N frames save --screenshot and close");
    verb->add_option("--screenshot", a->screenshot, "Screenshot file (.png)");
    verb->add_option("--speed", a->speed_m_per_s,
                     "Atlas packs: walking speed in m/s (default 2; shift: 4x)");
    verb->add_option("--scripted-input", a->script,
                     "Scripted camera input instead of keys and mouse, e.g. w+shift@10,look=40/0@5 "
                     "(steps of KEYS@FRAMES or look=DX/DY@FRAMES)");
    verb->callback([a, verb] {
        ViewerOptions o;
        o.pack = a->pack;
        o.scene = a->scene;
        if (verb->count("--minute") && verb->count("--time"))
            throw Error("give --minute or --time, not both");
        if (verb->count("--minute")) o.minute = check_minute(a->minute, "--minute");
        if (verb->count("--time")) o.minute = parse_clock_time(a->time);
        if (verb->count("--exposure")) o.exposure = a->exposure;
        if (a->screenshot_after < 0) throw Error("--screenshot-after must be 0 or more frames");
        if (a->screenshot_after > 0 && a->screenshot.empty())
            throw Error("--screenshot-after needs --screenshot FILE.png");
        o.screenshot_after_frames = a->screenshot_after;
        if (!a->screenshot.empty()) {
            std::vector<NamedInput> inputs{{a->pack, "the input pack"}};
            if (!a->scene.empty()) inputs.push_back({a->scene, "the scene"});
            check_output_path(a->screenshot, "--screenshot", ".png", inputs);
        }
        o.screenshot = a->screenshot;
        if (!(a->speed_m_per_s > 0)) throw Error("--speed must be positive (m/s)");
        o.controls.speed_m_per_s = a->speed_m_per_s;
        if (verb->count("--scripted-input")) o.script = parse_view_script(a->script);
        if (!o.script.empty() && o.screenshot_after_frames <= int(o.script.size()))
            throw Error("--scripted-input has " + std::to_string(o.script.size()) +
                        " frames: --screenshot-after must be more, or the script is cut short");
        run_viewer(o);
    });
});

}  // namespace
}  // namespace sunlapse::cli

#endif  // SUNLAPSE_HAVE_GL
