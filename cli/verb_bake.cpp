// sunlapse bake SPEC.json -o DIR [--renderer blender|povray] [--jobs N]
//     [--threads N] [--frames A:B] [--force] [--emit-jobs FILE]
//     [--farm slurm [--partition P] [--max-parallel N] [--sbatch-arg=ARG]...
//      [--no-wait] [--status]]   (sunlapse/farm.h, docs/farm.md)
//     [--adaptive [--max-failing N|P%] [--middle-margin N] [--denoise auto|on|off]
//      [--quiet-halves on|off]]
//       (sunlapse/adaptive_bake.h, docs/adaptive.md)
// Plans the day (as `plan` does), then renders every frame's direct and GI
// images and the sky once, resumably; see sunlapse/bake.h and docs/bake.md.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sunlapse/adaptive_bake.h"
#include "sunlapse/bake.h"
#include "sunlapse/error.h"
#include "sunlapse/farm.h"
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
    std::string quiet_halves = "on";
    std::string emit_jobs;
    // --farm slurm
    std::string farm;
    std::string partition;
    int max_parallel = 0;
    std::vector<std::string> sbatch_args;
    bool no_wait = false;
    bool status = false;
    bool adaptive = false;         // render only what the keyframe bisection asks (adaptive_bake.h)
    std::string max_failing;       // --adaptive: the import's allowance; empty: its default
    std::string middle_margin;     // --adaptive: the middle frame's room; empty: the default
    std::string denoise = "auto";  // --adaptive's judge, as import --denoise
};

// The same plan and resume, the frames rendered by Slurm; --threads is then
// the CPUs of each task.
void run_on_farm(const BakeVerbOptions& o, const BakeOptions& options) {
    if (o.jobs != 0)
        throw Error(
            "--jobs: the local runner's; with --farm, --max-parallel limits the tasks at once");
    if (!o.emit_jobs.empty())
        throw Error("--emit-jobs: not with --farm, which runs those commands itself");
    if (o.adaptive)
        throw Error("--adaptive: not with --farm yet; bake the frames it asks for locally");
    farm::FarmBakeOptions farm_options;
    farm_options.bake = options;
    farm_options.slurm.partition = o.partition;
    farm_options.slurm.max_parallel = o.max_parallel;
    farm_options.slurm.sbatch_args = o.sbatch_args;
    farm_options.slurm.cpus_per_task = o.threads > 0 ? o.threads : 1;
    farm_options.wait = !o.no_wait;
    if (o.status) {
        if (!farm::slurm_bake_status(farm_options).complete()) set_exit_code(1);
        return;
    }
    farm::bake_on_slurm(farm_options);
}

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
    if (!o.farm.empty()) return run_on_farm(o, options);
    if (o.adaptive) {
        // Both were accepted and ignored: --emit-jobs then started a local
        // bake of its own where the user asked only for a job list.
        if (!o.emit_jobs.empty())
            throw Error(
                "--emit-jobs: not with --adaptive, which decides each level's frames "
                "from the frames rendered before; emit the jobs of a plain bake");
        if (!o.frames.empty())
            throw Error("--frames: not with --adaptive, which chooses its frames itself");
        run_adaptive_bake(
            options, o.max_failing.empty() ? MaxFailing{} : MaxFailing::parse(o.max_failing),
            parse_denoise_mode(o.denoise),
            o.middle_margin.empty() ? std::nullopt
                                    : std::optional<long>(parse_middle_margin(o.middle_margin)),
            o.quiet_halves == "on");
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
        ->check(whole_number(1));
    verb->add_option("--threads", o->threads, "Threads over all processes (default: every core)")
        ->check(whole_number(0));
    verb->add_option("--frames", o->frames,
                     "Only frames A to B (inclusive indices; A: or :B open)");
    verb->add_flag("--force", o->force,
                   "Bake a changed spec into this folder, discarding its old frames");
    verb->add_option("--emit-jobs", o->emit_jobs,
                     "Write one shell command per frame to FILE instead of rendering");
    CLI::Option* farm =
        verb->add_option("--farm", o->farm, "Render on a scheduler instead of here: slurm")
            ->check(CLI::IsMember({"slurm"}));
    verb->add_option("--partition", o->partition, "Slurm partition for the farm's tasks")
        ->needs(farm);
    verb->add_option("--max-parallel", o->max_parallel,
                     "At most N farm tasks at once (the job array's %N)")
        ->check(whole_number(1))
        ->needs(farm);
    verb->add_option("--sbatch-arg", o->sbatch_args,
                     "One argument for sbatch, e.g. --sbatch-arg=--account=X (repeatable)")
        ->allow_extra_args(false)
        ->needs(farm);
    verb->add_flag("--no-wait", o->no_wait, "Print the Slurm job id and return once submitted")
        ->needs(farm);
    verb->add_flag("--status", o->status,
                   "Show the submitted farm bake's progress (exit 1 until complete)")
        ->needs(farm);
    CLI::Option* adaptive = verb->add_flag(
        "--adaptive", o->adaptive,
        "Render only the frames the keyframe bisection asks for (see docs/adaptive.md)");
    verb->add_option("--max-failing", o->max_failing,
                     "--adaptive: the failing pixels the import will allow, N or P% (default: "
                     "import's); middle frames are judged with --middle-margin fewer")
        ->needs(adaptive);
    verb->add_option("--middle-margin", o->middle_margin,
                     "--adaptive: pixels fewer than --max-failing that a middle frame may fail, "
                     "as it stands for the frames not rendered (default: a sixth, rounded up)")
        ->needs(adaptive);
    verb->add_option("--denoise", o->denoise,
                     "--adaptive's judge judges denoised frames: auto|on|off, as import's")
        ->check(CLI::IsMember({"auto", "on", "off"}))
        ->needs(adaptive);
    verb->add_option("--quiet-halves", o->quiet_halves,
                     "--adaptive: accept a half of a failed interval without rendering its middle "
                     "when its two ends agree where the interval's middle failed: on|off "
                     "(default: on)")
        ->check(CLI::IsMember({"on", "off"}))
        ->needs(adaptive);
    verb->callback([o] { run(*o); });
});

}  // namespace
}  // namespace sunlapse::cli
