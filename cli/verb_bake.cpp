// sunlapse bake SPEC.json -o DIR [--renderer blender|povray] [--jobs N]
//     [--threads N] [--frames A:B] [--force] [--emit-jobs FILE]
// Plans the day (as `plan` does), then renders every frame's direct and GI
// images and the sky once, resumably; see sunlapse/bake.h and docs/bake.md.
#include <memory>
#include <string>

#include "sunlapse/adaptive_bake.h"
#include "sunlapse/bake.h"
#include "verbs.h"

namespace sunlapse::cli {
namespace {

struct BakeVerbOptions {
    std::string spec;
    std::string out_dir;
    std::string renderer;
    int jobs = 0;
    int threads = 0;
    std::string frames;
    bool force = false;
    std::string emit_jobs;
    bool adaptive = false;  // render only what the keyframe bisection asks (adaptive_bake.h)
};

void run(const BakeVerbOptions& o) {
    BakeOptions options;
    options.spec_path = o.spec;
    options.out_dir = o.out_dir;
    if (!o.renderer.empty()) options.renderer = parse_renderer(o.renderer);
    if (o.jobs != 0) options.jobs = o.jobs;
    options.threads = o.threads;
    options.frames = o.frames;
    options.force = o.force;
    options.emit_jobs = o.emit_jobs;
    options.terminal = stderr_is_terminal();
    if (o.adaptive) {
        run_adaptive_bake(options);
        return;
    }
    run_bake(options);
}

const Registration registration(20, [](CLI::App& app) {
    auto o = std::make_shared<BakeVerbOptions>();
    CLI::App* verb = app.add_subcommand(
        "bake",
        "Render the day: per frame direct/NNNN.exr and gi/NNNN.exr, and sky.exr (resumable)");
    verb->add_option("spec", o->spec, "Bake spec (JSON, see docs/spec.md)")->required();
    verb->add_option("-o,--out", o->out_dir, "Bake folder (manifest.json, images, logs/)")
        ->required();
    verb->add_option("--renderer", o->renderer, "blender or povray (default: the spec's)")
        ->check(CLI::IsMember({"blender", "povray"}));
    verb->add_option("--jobs", o->jobs,
                     "Renderer processes at once (default: the spec's jobs, else 1)")
        ->check(CLI::PositiveNumber);
    verb->add_option("--threads", o->threads, "Threads over all processes (default: every core)")
        ->check(CLI::NonNegativeNumber);
    verb->add_option("--frames", o->frames,
                     "Only frames A to B (inclusive indices; A: or :B open)");
    verb->add_flag("--force", o->force,
                   "Bake a changed spec into this folder, discarding its old frames");
    verb->add_option("--emit-jobs", o->emit_jobs,
                     "Write one shell command per frame to FILE instead of rendering");
    verb->add_flag("--adaptive", o->adaptive,
                   "Render only the frames the keyframe bisection asks for (see docs/import.md)");
    verb->callback([o] { run(*o); });
});

}  // namespace
}  // namespace sunlapse::cli
