// sunlapse render PACK [--scene S.glb] (--minute M | --time HH:MM | --timelapse FROM:TO:STEP)
//                [--size WxH] [--only LIST] [--add OBJ.glb@X,Y,Z[,SCALE]]... [--exposure E]
//                [--eye X,Y,Z] [--target X,Y,Z] [--yaw DEG] [--pitch DEG] [--yfov DEG]
//                -o OUT.exr|OUT.png
// The camera words move (atlas packs) or turn (cubemap packs) the named
// camera (docs/runtime-modes.md); screen packs refuse them.
// Headless (EGL): the pack's indirect light under real-time direct light.
// EXR output is linear radiance; PNG is tone-mapped (docs/runtime.md).
// Built only with the GL runtime (SUNLAPSE_BUILD_GL).
#if SUNLAPSE_HAVE_GL
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/process.h"
#include "sunlapse/progress.h"
#include "sunlapse/render_job.h"
#include "verbs.h"

namespace sunlapse::cli {
namespace {

namespace fs = std::filesystem;

struct RenderOptions {
    std::string pack, scene, time, size, only = "direct,indirect,sky", timelapse, output;
    std::vector<std::string> adds;
    std::string eye, target;
    double yaw_deg = 0, pitch_deg = 0, yfov_deg = 0;
    double minute = -1;
    float exposure = 0;
    int shadow_map_size = 2048;
    std::string shadow_filter = "pcss";
    int supersampling = kRenderSupersampling;
    int jitter_passes = kRenderJitterPasses;
    bool paper_path = false;
};

ShadowFilter parse_filter(const std::string& name) {
    if (name == "hardware") return ShadowFilter::Hardware;
    if (name == "pcf") return ShadowFilter::Pcf;
    if (name == "pcss") return ShadowFilter::Pcss;
    throw Error("--shadow-filter '" + name + "': expected hardware, pcf or pcss");
}

void run_render(const RenderOptions& o, CLI::App* verb) {
    std::vector<NamedInput> inputs{{o.pack, "the input pack"}};
    if (!o.scene.empty()) inputs.push_back({o.scene, "the scene"});
    check_output_path(o.output, "-o", {}, inputs);
    const bool png = lower_extension(o.output) == ".png";
    // A time-lapse to PNG ends in OUT.mp4: a place it cannot go is known now.
    if (verb->count("--timelapse") && png)
        check_output_path(fs::path(o.output).replace_extension(".mp4"), "-o (its video)", ".mp4",
                          inputs);
    RenderJob job;
    job.pack = o.pack;
    job.scene = o.scene;
    job.output = o.output;
    const bool has_minute = verb->count("--minute") > 0;
    const bool has_time = verb->count("--time") > 0;
    const bool has_lapse = verb->count("--timelapse") > 0;
    if (int(has_minute) + int(has_time) + int(has_lapse) != 1)
        throw Error("give exactly one of --minute M, --time HH:MM, --timelapse FROM:TO:STEP");
    if (has_minute) job.minutes = {check_minute(o.minute, "--minute")};
    if (has_time) job.minutes = {double(parse_clock_time(o.time))};
    if (has_lapse) {
        job.minutes = parse_timelapse(o.timelapse).minutes();
        job.timelapse = true;
        // The frames are written where -o's name says, numbered: none may
        // be an input (a pack named like a frame of its own time-lapse).
        for (std::size_t i = 0; i < job.minutes.size(); ++i)
            check_output_path(timelapse_frame_path(o.output, int(i)),
                              "-o (its frame " + std::to_string(i) + ")", {}, inputs);
    }
    if (!o.size.empty()) job.size = parse_size(o.size);
    job.terms = parse_terms(o.only);
    for (const std::string& a : o.adds) job.adds.push_back(parse_add(a));
    if (verb->count("--eye")) job.view.eye_m = parse_point(o.eye, "--eye");
    if (verb->count("--target")) job.view.target_m = parse_point(o.target, "--target");
    if (verb->count("--yaw")) job.view.yaw_deg = o.yaw_deg;
    if (verb->count("--pitch")) job.view.pitch_deg = o.pitch_deg;
    if (verb->count("--yfov")) job.view.yfov_deg = o.yfov_deg;
    if (verb->count("--exposure")) job.exposure = o.exposure;
    job.settings.shadow_map_size = o.shadow_map_size;
    job.settings.shadow_filter = parse_filter(o.shadow_filter);
    job.settings.supersampling = o.supersampling;
    job.settings.jitter_passes = o.jitter_passes;
    if (o.paper_path) job.settings.lookup = IndirectLookup::ScreenTwoFrame;

    // A time-lapse shows a bar as its frames are written, then names its
    // first and last; a single image is named.
    // On a terminal a still shows one too, over its direct-light passes: a
    // large, heavily supersampled frame takes minutes on a software GL
    // (1600x1200 at --supersampling 8 --jitter-passes 8: 4m50s on llvmpipe).
    std::optional<Progress> frames, passes_bar;
    if (job.timelapse) frames.emplace("render", int(job.minutes.size()));
    const bool still_bar = !job.timelapse && ::isatty(STDERR_FILENO) != 0;
    const RenderResult r = run_render_job(
        job, [](const std::string& w) { std::cerr << "sunlapse: warning: " << w << "\n"; },
        [&](const fs::path&) {
            if (frames) frames->advance();
        },
        [&](int, int passes) {
            if (!still_bar || passes < 2) return;
            if (!passes_bar) passes_bar.emplace("render (direct-light passes)", passes, true);
            passes_bar->advance();
        });
    if (frames) frames->finish();
    if (passes_bar) passes_bar->finish();
    if (r.written.size() == 1)
        std::printf("wrote %s\n", r.written[0].string().c_str());
    else if (!r.written.empty())
        std::printf("wrote %zu frames: %s ... %s\n", r.written.size(),
                    r.written.front().string().c_str(), r.written.back().string().c_str());
    if (png) std::printf("exposure %g, on %s\n", double(r.exposure), r.gl_renderer.c_str());

    if (job.timelapse && png) {
        const fs::path video = fs::path(o.output).replace_extension(".mp4");
        std::string ffmpeg;
        try {
            ffmpeg = find_program("ffmpeg").string();
        } catch (const Error&) {
            std::cerr << "sunlapse: warning: ffmpeg is not installed; wrote the frames only\n";
            return;
        }
        write_atomically(video, [&](const fs::path& temp) {
            std::vector<std::string> argv =
                timelapse_video_command(o.output, temp, int(r.written.size()));
            argv[0] = ffmpeg;
            const CapturedRun run = run_and_capture(argv);
            if (run.exit_code != 0)
                throw Error("ffmpeg could not encode " + video.string() + ": " +
                            output_in_one_line(run.output));
        });
        std::printf("wrote %s\n", video.string().c_str());
    }
}

const Registration registration(60, [](CLI::App& app) {
    auto o = std::make_shared<RenderOptions>();
    CLI::App* verb = app.add_subcommand(
        "render", "Render a pack headless at a minute (or a time-lapse) to EXR (linear) or PNG");
    verb->add_option("pack", o->pack, "The pack (.pack.exr) from `sunlapse import`")->required();
    verb->add_option("--scene", o->scene, "Scene glTF (default: the one the pack was baked from)");
    verb->add_option("--minute", o->minute, "Minute of the day, 0 to 1439 (fractions allowed)")
        ->check(finite_number(0, kMinutesPerDay - 1));
    verb->add_option("--time", o->time, "Time of day, HH:MM");
    verb->add_option("--timelapse", o->timelapse,
                     "FROM:TO:STEP minutes: numbered frames OUT_0000.ext..., and OUT.mp4 "
                     "for PNG when ffmpeg is installed");
    verb->add_option("--size", o->size,
                     "Output WxH (screen packs: the pack's aspect, default its size; cubemap: "
                     "any, default one face; atlas: any, default 640x480)");
    verb->add_option("--only", o->only, "Comma list of direct, indirect, sky (default: all)");
    verb->add_option("--add", o->adds, "Dynamic object OBJ.glb@X,Y,Z[,SCALE] (repeatable)");
    verb->add_option("--exposure", o->exposure,
                     "Exposure for PNG (default: automatic, from the frame with the most sunlight)")
        ->check(positive_number(1e30));
    verb->add_option("--shadow-map", o->shadow_map_size,
                     "Shadow map size in texels, 16 to 16384 (default 2048)")
        ->check(whole_number(16, 16384));
    verb->add_option("--shadow-filter", o->shadow_filter, "hardware, pcf or pcss (default pcss)");
    verb->add_option("--supersampling", o->supersampling,
                     "Direct light samples per pixel and axis, resolved with Cycles' pixel "
                     "filter (default " +
                         std::to_string(kRenderSupersampling) + "; 1 with one pass: none)")
        ->check(whole_number(1, 8));
    verb->add_option("--jitter-passes", o->jitter_passes,
                     "Direct passes, each grid shifted by a rotated sub-sample pattern, averaged: "
                     "1, 2, 4 or 8 (default " +
                         std::to_string(kRenderJitterPasses) + ")")
        ->check(CLI::IsMember({1, 2, 4, 8}));
    verb->add_flag("--paper-path", o->paper_path,
                   "Indirect light from two full keyframe images (the paper's method)");
    verb->add_option("--eye", o->eye,
                     "Camera position X,Y,Z in metres, glTF axes (atlas packs; a cubemap pack's "
                     "camera cannot move)");
    verb->add_option("--target", o->target, "Point X,Y,Z the camera looks at (atlas, cubemap)");
    verb->add_option("--yaw", o->yaw_deg,
                     "View direction's yaw in degrees: 0 north (-Z), 90 east (+X) (cubemap, atlas)")
        ->check(decimal_number());
    verb->add_option("--pitch", o->pitch_deg,
                     "View direction's pitch in degrees, -90..90, up "
                     "positive (cubemap, atlas)")
        ->check(decimal_number());
    verb->add_option("--yfov", o->yfov_deg,
                     "Vertical field of view in degrees (cubemap, atlas; default: the camera's)")
        ->check(decimal_number());
    verb->add_option("-o,--output", o->output, "OUT.exr or OUT.png")->required();
    verb->callback([o, verb] { run_render(*o, verb); });
});

}  // namespace
}  // namespace sunlapse::cli

#endif  // SUNLAPSE_HAVE_GL
