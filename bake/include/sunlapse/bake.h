// `sunlapse bake`: renders every frame of a planned day with Blender Cycles or
// POV-Ray, N renderer processes at once, resumable, with progress.
//
// The bake folder DIR holds:
//   manifest.json      the plan (plan_day), completed as frames become valid:
//                      per frame `direct`, `gi` (paths relative to DIR) and
//                      `render_seconds`; at the top `renderer_version`, `sky`
//   direct/NNNN.exr    sun only, no bounces, sky off (NNNN = frame index, 4 digits)
//   gi/NNNN.exr        sun with all bounces up to `bounces`, sky off
//   noise/NNNN.exr     Blender only: the frame's Monte Carlo noise,
//                      (I_a - I_b) / 2 of two half-sample renders (manifest.h)
//   sky.exr            sky only at scale 1, all bounces (rendered once)
//   logs/*.log         each renderer process's stdout and stderr, appended
// A frame is done when all its EXRs are valid (direct, gi and, where the
// renderer makes one, noise): readable, the manifest's size, RGB, finite
// (check_exr). A rerun renders only frames that are not.
// The renderers read DIR/manifest.json; both scripts (bake_scripts/
// blender_render.py, povray_render.py) take the same arguments:
//   --manifest DIR/manifest.json --out DIR --frames 0,1,2 [--sky] [--threads N]
// and print `sunlapse: done frame N direct+gi SECONDS` per frame.
// docs/bake.md documents the command, resume, logs and --emit-jobs.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sunlapse/manifest.h"

namespace sunlapse {

class Progress;

enum class Renderer { blender, povray };

// "blender" | "povray"; anything else is an Error naming the value.
Renderer parse_renderer(const std::string& name);
const char* renderer_name(Renderer renderer);

// bake_scripts/ in the source tree (SUNLAPSE_SOURCE_ROOT), or
// $SUNLAPSE_BAKE_SCRIPTS when set.
std::filesystem::path default_scripts_dir();

// Everything needed to render frames of one bake.
struct ValidImages;  // bake.cpp

struct BakeJob {
    std::filesystem::path bake_dir;  // absolute
    Manifest manifest;               // as in bake_dir/manifest.json
    Renderer renderer = Renderer::blender;
    std::filesystem::path scripts_dir = default_scripts_dir();
    // How commands name the renderer programs: plain names ("blender",
    // "python3") for --emit-jobs, so each farm node finds its own; absolute
    // paths for the local runner (resolved once, with a clear error).
    std::string blender_program = "blender";
    std::string python_program = "python3";
    int jobs = 1;     // renderer processes at once
    int threads = 0;  // threads over all processes; 0: every core here
    // Blender takes seconds to start, so each process renders several frames;
    // more than this many and a killed process would lose too much.
    int max_frames_per_process = 8;
    // Held while this job may write into bake_dir: an flock on DIR/.lock, so
    // two bakes cannot render into one folder at once (freed even on SIGKILL).
    std::shared_ptr<const void> folder_lock;
    // The images this run has found valid (bake.cpp, check_bake_image()),
    // so that a run decodes each image once and not at each of its checks.
    std::shared_ptr<ValidImages> valid_images;
};

// The frames (and possibly the sky) that one renderer process renders.
struct RenderBatch {
    std::vector<int> frames;  // manifest frame indices, ascending
    bool sky = false;
    // "frame 4", "frames 0-3", "frames 0-3 and the sky", "the sky".
    std::string label() const;
    // "frames-0000-0003.log", "frame-0004.log", "sky.log", "frames-0000-0003-sky.log".
    std::string log_name() const;
};

// One renderer process: what to run, where, and where its output goes.
struct RenderCommand {
    std::vector<std::string> argv;
    std::filesystem::path working_dir;
    std::filesystem::path log_path;  // DIR/logs/<batch log name>
    // A self-contained sh command: cd to the working folder, run, append
    // stdout and stderr to the log. What --emit-jobs writes, one per line.
    std::string shell_line() const;
};

// The ONE place that turns a batch into a renderer command line; the local
// runner, --emit-jobs and the farm all use it.
RenderCommand render_command(const BakeJob& job, const RenderBatch& batch, int threads_per_process);

// Threads for each of `jobs` processes sharing `total_threads` (0: every core).
int threads_per_process(int total_threads, int jobs);

// Splits frames into contiguous batches so `jobs` processes share them
// evenly, each at most max_frames_per_process long; the sky rides in the
// first batch (or alone when no frame is left).
std::vector<RenderBatch> plan_batches(const std::vector<int>& frames, bool sky, int jobs,
                                      int max_frames_per_process);

// "A:B" (inclusive frame indices; "A:" to the last frame, ":B" from the
// first, "A" a single frame) into the indices it names, for a day of
// frame_count frames. Throws Error naming --frames on bad text or a range
// outside [0, frame_count).
std::vector<int> parse_frame_range(const std::string& text, int frame_count);

// Paths relative to the bake folder.
std::string direct_image_path(int frame_index);  // "direct/0007.exr"
std::string gi_image_path(int frame_index);      // "gi/0007.exr"
std::string noise_image_path(int frame_index);   // "noise/0007.exr"

// Whether the job's renderer writes a noise image per frame (Blender's
// blender_render.py does; POV-Ray does not). The one place that decides it:
// a mode whose renderer path writes none changes it here.
bool renderer_writes_noise(const BakeJob& job);
inline constexpr const char* kSkyImagePath = "sky.exr";
// Screen bakes by Blender: the denoiser's screen features, rendered with the
// sky (blender_render.py --features; manifest "features", docs/manifest.md).
bool renderer_writes_features(const BakeJob& job);
inline constexpr const char* kFeaturesNormalPath = "features_normal.exr";
inline constexpr const char* kFeaturesAlbedoPath = "features_albedo.exr";

// Why frame `index` is not done ("gi/0003.exr: missing"), or "" when all
// its images are valid.
std::string frame_problem(const BakeJob& job, int frame_index);
std::string sky_problem(const BakeJob& job);

// Atlas bakes (Blender): the sky-only background a free camera sees where no
// surface is, a cubemap strip of six N x N faces (N x 6N;
// bake_scripts/blender_sky_environment.py; the importer reads it as the
// pack's optional `sky_environment`, atlas_import.h). The process that
// renders the sky writes it; a bake whose sky was rendered before it existed
// (or whose sky process stopped before it) gets it from one process of its
// own on the next `sunlapse bake` (sky_work()).
inline constexpr const char* kSkyEnvironmentPath = "sky_environment.exr";
bool renderer_writes_sky_environment(const BakeJob& job);
// Why DIR/sky_environment.exr is not there as the bake needs it ("missing",
// "unreadable (...)", "64x100, not a cubemap strip of six square faces"), or
// "" when it is valid or the bake has none (renderer_writes_sky_environment).
std::string sky_environment_problem(const BakeJob& job);

// What a bake renders besides its frames, from what is missing on disk.
struct SkyWork {
    bool sky = false;  // sky.exr (and with it an atlas bake's environment)
    // The environment alone, in a process of its own: the sky is valid but
    // the environment is not.
    bool environment_alone = false;
};
SkyWork sky_work(const BakeJob& job);

// `blender -b --factory-startup -noaudio -P blender_sky_environment.py --
// --manifest M --out DIR [--threads N]`, logged to DIR/logs/sky-environment.log.
RenderCommand sky_environment_command(const BakeJob& job, int threads);
// Runs that command (job.blender_program) and waits; an Error with the
// script's one-line reason (or the log's tail) when it fails or leaves no
// valid environment.
void render_sky_environment(const BakeJob& job);

// Renders the given frames (all of them, valid or not) and, when `sky`, the
// sky image: job.jobs processes at once, batches from plan_batches. Each
// frame that becomes valid is written into job.manifest and DIR/manifest.json
// at once, so an interrupted bake keeps what it finished. When a process
// fails (crash, non-zero exit, missing or invalid output), no new process
// starts, the running ones finish, and an Error names the first failed
// frame with the tail of its log. An interrupt (SIGINT/SIGTERM, see
// install_interrupt_handlers) kills the running processes and throws.
// `progress`, when given, advances by one per finished frame.
void render_frames(BakeJob& job, const std::vector<int>& frame_indices, bool sky,
                   Progress* progress = nullptr);

// Parses "sunlapse: done frame N direct+gi SECONDS" anywhere in a log line.
struct DoneFrame {
    int frame_index = -1;
    double seconds = 0;
};
std::optional<DoneFrame> parse_done_line(const std::string& line);

struct BakeOptions {
    std::filesystem::path spec_path;
    std::filesystem::path out_dir;
    std::optional<Renderer> renderer;  // unset: the spec's
    std::optional<int> jobs;           // unset: the spec's `jobs`, else 1
    int threads = 0;                   // total; 0: every core
    std::string frames;                // "A:B"; empty: all
    bool force = false;                // allow a changed spec (discarding old outputs)
    std::filesystem::path emit_jobs;   // write commands here instead of rendering
    std::optional<bool> terminal;      // progress bar; unset: whether stderr is a terminal
};

struct BakeSummary {
    std::filesystem::path bake_dir;
    int frame_count = 0;      // frames in the manifest
    int frames_selected = 0;  // in --frames
    int frames_rendered = 0;  // rendered by this run
    int frames_skipped = 0;   // selected and already valid
    bool sky_rendered = false;
    int commands_emitted = 0;  // with --emit-jobs
    bool complete = false;     // every frame and the sky valid
};

// `bake --adaptive`'s record of what it decided, beside the manifest
// (adaptive_bake.h write_adaptive_record(), written when the adaptive bake
// ends).
inline constexpr const char* kAdaptiveRecordName = "adaptive.json";
inline constexpr const char* kAdaptivePlotName = "adaptive.svg";

// Plans the day, locks DIR, checks DIR/manifest.json against the spec
// (refusing a changed spec or renderer unless options.force, which discards
// the old outputs), carries over what the old manifest knew, removes an
// earlier run's adaptive record (it tells of that run; this one may render
// other frames, and an adaptive run writes its own when it ends), completes
// the manifest from the images on disk and writes it. with_programs: resolve
// the renderer's programs to absolute paths (an Error naming the Debian
// package when missing) and ask the renderer its version.
BakeJob prepare_bake(const BakeOptions& options, bool with_programs);

// What `sunlapse plan SPEC -o DIR` may do with a folder that already holds a
// manifest, decided under the folder's bake lock (an Error while a bake
// renders into it):
// - Keep it, when it was planned from the same spec: its rendered frames
//   stay named, and bake resumes from them.
// - Refuse (Error), when it names rendered files of another spec, or when it
//   is another spec's or does not read and the folder holds images all the
//   same (an --emit-jobs farm's, not yet verified): a new plan would orphan
//   them, and a bake would then take them for the new spec's. That is what
//   `bake --force` is for.
// - Otherwise (no manifest, or one of another spec or unreadable over a
//   folder without images) plan writes its own.
struct ExistingPlan {
    bool keep = false;
    std::size_t rendered_files = 0;    // that the kept manifest names
    std::shared_ptr<const void> lock;  // held until plan has written
};
ExistingPlan check_existing_plan(const std::filesystem::path& dir, const Manifest& planned,
                                 const std::filesystem::path& spec_path);

// The whole verb: plan, check the folder against the spec, render what is
// missing (or emit the commands), complete the manifest, and once the bake is
// complete remove the temporaries that killed renders left. Messages go to
// stderr.
BakeSummary run_bake(const BakeOptions& options);

// Removes every temporary in DIR and below: the bake scripts' `.tmp-...`
// files (bake_scripts/temporaries.py), temporary_sibling()'s, and the work
// folders `povray/work-...` and `.cubemap-faces-...`. A script removes only
// the temporaries of its own machine's dead processes; on a shared farm
// folder the rest stay until this runs, which the bakes do once every frame
// they asked for is there and no renderer of theirs is left (the folder's
// lock is held, no Slurm job of it is live). Symbolic links are not
// followed. Returns how many were removed; says so in one line when any were.
std::size_t remove_leftover_temporaries(const std::filesystem::path& dir);

// The bake's frames still to render, after completing job.manifest from
// what is on disk (valid images, render seconds from DIR/logs): the ones
// among `selected` (every frame when empty) that are not done.
std::vector<int> frames_to_render(BakeJob& job, const std::vector<int>& selected);

}  // namespace sunlapse
