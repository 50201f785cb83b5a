#include "sunlapse/bake.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/image.h"
#include "sunlapse/plan.h"
#include "sunlapse/process.h"
#include "sunlapse/progress.h"
#include "sunlapse/spec.h"

namespace sunlapse {

namespace fs = std::filesystem;

Renderer parse_renderer(const std::string& name) {
    if (name == "blender") return Renderer::blender;
    if (name == "povray") return Renderer::povray;
    throw Error("renderer: must be blender or povray, got \"" + name + "\"");
}

const char* renderer_name(Renderer renderer) {
    return renderer == Renderer::blender ? "blender" : "povray";
}

fs::path default_scripts_dir() {
    if (const char* dir = std::getenv("SUNLAPSE_BAKE_SCRIPTS"); dir && *dir) return dir;
    return fs::path(SUNLAPSE_SOURCE_ROOT) / "bake_scripts";
}

namespace {

std::string four_digits(int index) {
    char text[16];
    std::snprintf(text, sizeof text, "%04d", index);
    return text;
}

std::string join_indices(const std::vector<int>& indices, const char* separator) {
    std::string text;
    for (int i : indices) {
        if (!text.empty()) text += separator;
        text += std::to_string(i);
    }
    return text;
}

}  // namespace

std::string RenderBatch::label() const {
    std::string text;
    if (frames.size() == 1)
        text = "frame " + std::to_string(frames.front());
    else if (!frames.empty())
        text = "frames " + std::to_string(frames.front()) + "-" + std::to_string(frames.back());
    if (sky) text += text.empty() ? "the sky" : " and the sky";
    return text;
}

std::string RenderBatch::log_name() const {
    std::string name;
    if (frames.size() == 1)
        name = "frame-" + four_digits(frames.front());
    else if (!frames.empty())
        name = "frames-" + four_digits(frames.front()) + "-" + four_digits(frames.back());
    if (sky) name += name.empty() ? "sky" : "-sky";
    return name + ".log";
}

std::string RenderCommand::shell_line() const {
    return "cd " + shell_quote(working_dir.string()) + " && " + shell_command(argv) + " >> " +
           shell_quote(log_path.string()) + " 2>&1";
}

// Blender in the background running one of our scripts; its own arguments
// follow the "--".
static std::vector<std::string> blender_running(const BakeJob& job, const char* script) {
    return {job.blender_program,
            "-b",
            "--factory-startup",
            "-noaudio",
            "-P",
            (job.scripts_dir / script).string(),
            "--"};
}

RenderCommand render_command(const BakeJob& job, const RenderBatch& batch,
                             int threads_per_process) {
    RenderCommand command;
    if (job.renderer == Renderer::blender) {
        command.argv = blender_running(job, "blender_render.py");
    } else {
        command.argv = {job.python_program, (job.scripts_dir / "povray_render.py").string()};
    }
    const std::vector<std::string> common = {
        "--manifest", (job.bake_dir / "manifest.json").string(), "--out", job.bake_dir.string()};
    command.argv.insert(command.argv.end(), common.begin(), common.end());
    if (!batch.frames.empty()) {
        command.argv.push_back("--frames");
        command.argv.push_back(join_indices(batch.frames, ","));
    }
    if (batch.sky) command.argv.push_back("--sky");
    // The denoiser's screen features (docs/manifest.md "features") come with
    // the sky: one render per bake, the camera being static.
    if (batch.sky && renderer_writes_features(job)) command.argv.push_back("--features");
    if (threads_per_process > 0) {
        command.argv.push_back("--threads");
        command.argv.push_back(std::to_string(threads_per_process));
    }
    command.working_dir = job.bake_dir;
    command.log_path = job.bake_dir / "logs" / batch.log_name();
    return command;
}

int threads_per_process(int total_threads, int jobs) {
    if (total_threads <= 0) total_threads = int(std::max(1u, std::thread::hardware_concurrency()));
    return std::max(1, total_threads / std::max(1, jobs));
}

std::vector<RenderBatch> plan_batches(const std::vector<int>& frames, bool sky, int jobs,
                                      int max_frames_per_process) {
    std::vector<int> sorted = frames;
    std::sort(sorted.begin(), sorted.end());
    sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
    const std::size_t processes = std::size_t(std::max(1, jobs));
    const std::size_t most = std::size_t(std::max(1, max_frames_per_process));
    const std::size_t size =
        std::clamp((sorted.size() + processes - 1) / processes, std::size_t(1), most);
    std::vector<RenderBatch> batches;
    for (std::size_t i = 0; i < sorted.size(); i += size) {
        RenderBatch batch;
        batch.frames.assign(sorted.begin() + std::ptrdiff_t(i),
                            sorted.begin() + std::ptrdiff_t(std::min(sorted.size(), i + size)));
        batches.push_back(std::move(batch));
    }
    if (sky) {
        if (batches.empty()) batches.emplace_back();
        batches.front().sky = true;
    }
    return batches;
}

std::vector<int> parse_frame_range(const std::string& text, int frame_count) {
    const std::string usage =
        "expected A:B with frame indices A and B (both optional, inclusive), e.g. 0:11";
    const auto bad = [&](const std::string& why) {
        return Error("--frames \"" + text + "\": " + why);
    };
    // An empty part takes `fallback`; anything but digits is an error.
    const auto parse_index = [&](const std::string& part, int fallback) {
        if (part.empty()) return fallback;
        if (part.size() > 9 || part.find_first_not_of("0123456789") != std::string::npos)
            throw bad(usage);
        return std::stoi(part);
    };
    if (frame_count <= 0) throw bad("the plan has no frames");
    const std::size_t colon = text.find(':');
    if (text.empty() ||
        (colon != std::string::npos && text.find(':', colon + 1) != std::string::npos))
        throw bad(usage);
    int first = 0, last = 0;
    if (colon == std::string::npos) {
        first = last = parse_index(text, 0);
    } else {
        first = parse_index(text.substr(0, colon), 0);
        last = parse_index(text.substr(colon + 1), frame_count - 1);
    }
    if (first > last)
        throw bad("first frame " + std::to_string(first) + " is after the last " +
                  std::to_string(last));
    if (last >= frame_count)
        throw bad("frame " + std::to_string(last) + " is past the plan's last frame (" +
                  std::to_string(frame_count - 1) + ")");
    std::vector<int> indices;
    for (int i = first; i <= last; ++i) indices.push_back(i);
    return indices;
}

std::string direct_image_path(int frame_index) {
    return "direct/" + four_digits(frame_index) + ".exr";
}
std::string gi_image_path(int frame_index) {
    return "gi/" + four_digits(frame_index) + ".exr";
}
std::string noise_image_path(int frame_index) {
    return "noise/" + four_digits(frame_index) + ".exr";
}

bool renderer_writes_noise(const BakeJob& job) {
    return job.renderer == Renderer::blender;
}

// A run checks every image before it renders (what is missing), again for
// its selection and once more after (what is done), and decoding dominates
// those checks: about 90 ms an 800 x 600 image here, 77 s to verify a
// complete day of 288 frames three times over (docs/bake.md, "Resume").
// So an image found valid is remembered with its size and modification time
// and taken as valid while both are the same: whatever writes a new image
// renames it into place, which gives it another modification time.
struct ValidImages {
    struct Stamp {
        std::uintmax_t size = 0;
        fs::file_time_type modified;
        int width = 0, height = 0;
    };
    std::mutex mutex;
    std::map<fs::path, Stamp> stamps;
};

namespace {

std::optional<ValidImages::Stamp> stamp_of(const fs::path& path, int width, int height) {
    std::error_code ec;
    ValidImages::Stamp stamp;
    stamp.size = fs::file_size(path, ec);
    if (ec) return std::nullopt;
    stamp.modified = fs::last_write_time(path, ec);
    if (ec) return std::nullopt;
    stamp.width = width;
    stamp.height = height;
    return stamp;
}

bool same_stamp(const ValidImages::Stamp& a, const ValidImages::Stamp& b) {
    return a.size == b.size && a.modified == b.modified && a.width == b.width &&
           a.height == b.height;
}

// check_exr() of one of the bake's images, remembered for the run.
std::string check_bake_image(const BakeJob& job, const fs::path& relative, int width, int height) {
    const fs::path path = job.bake_dir / relative;
    const std::optional<ValidImages::Stamp> stamp = stamp_of(path, width, height);
    ValidImages* const valid = job.valid_images.get();
    if (valid && stamp) {
        const std::lock_guard<std::mutex> hold(valid->mutex);
        const auto it = valid->stamps.find(path);
        if (it != valid->stamps.end() && same_stamp(it->second, *stamp)) return {};
    }
    std::string problem = check_exr(path, width, height);
    if (valid && stamp && problem.empty()) {
        const std::lock_guard<std::mutex> hold(valid->mutex);
        valid->stamps[path] = *stamp;
    }
    return problem;
}

}  // namespace

// With a probe grid in the manifest (docs/probes.md) a frame or the sky is
// done only once its probe tile strips are valid too.
static std::string probe_strip_problem(const BakeJob& job, const std::vector<std::string>& strips) {
    if (!job.manifest.probes) return {};
    for (const std::string& relative : strips) {
        const std::string problem = check_bake_image(
            job, relative, job.manifest.probes->strip_width(), job.manifest.probes->strip_height());
        if (!problem.empty()) return relative + ": " + problem;
    }
    return {};
}

std::string frame_problem(const BakeJob& job, int frame_index) {
    std::vector<std::string> images = {direct_image_path(frame_index), gi_image_path(frame_index)};
    // Without its noise image the importer could not tell the frame's noise
    // from its signal, so a frame missing it is rendered again.
    if (renderer_writes_noise(job)) images.push_back(noise_image_path(frame_index));
    for (const std::string& relative : images) {
        const std::string problem =
            check_bake_image(job, relative, job.manifest.width, job.manifest.height);
        if (!problem.empty()) return relative + ": " + problem;
    }
    return probe_strip_problem(job, {probe_indirect_path(frame_index)});
}

bool renderer_writes_features(const BakeJob& job) {
    return job.renderer == Renderer::blender && job.manifest.mode == "screen";
}

// Empty when both feature images are there at the bake's size. A bake
// without them is still complete (they are optional: bakes from before them,
// POV-Ray's), and they are not rendered again with a sky that exists:
// `blender_render.py --features-only` adds them (docs/manifest.md).
static std::string features_problem(const BakeJob& job) {
    for (const char* relative : {kFeaturesNormalPath, kFeaturesAlbedoPath}) {
        const std::string problem =
            check_bake_image(job, relative, job.manifest.width, job.manifest.height);
        if (!problem.empty()) return std::string(relative) + ": " + problem;
    }
    return {};
}

// Names the feature images in the manifest when they are valid on disk.
static void record_features(BakeJob& job) {
    const bool valid = renderer_writes_features(job) && features_problem(job).empty();
    job.manifest.features_normal = valid ? kFeaturesNormalPath : "";
    job.manifest.features_albedo = valid ? kFeaturesAlbedoPath : "";
}

std::string sky_problem(const BakeJob& job) {
    const std::string problem =
        check_bake_image(job, kSkyImagePath, job.manifest.width, job.manifest.height);
    if (!problem.empty()) return std::string(kSkyImagePath) + ": " + problem;
    return probe_strip_problem(job, {kProbeSkyPath});
}

bool renderer_writes_sky_environment(const BakeJob& job) {
    return job.renderer == Renderer::blender && job.manifest.mode == "atlas";
}

std::string sky_environment_problem(const BakeJob& job) {
    if (!renderer_writes_sky_environment(job)) return {};
    const fs::path path = job.bake_dir / kSkyEnvironmentPath;
    std::error_code ec;
    if (!fs::exists(path, ec)) return std::string(kSkyEnvironmentPath) + ": missing";
    try {
        // 64 x 384 texels (the script's FACE_SIZE): reading it is cheap, and
        // its face size is the script's to choose, so only the shape is checked.
        const Image image = read_image(path);
        if (image.channels < 3 || image.width <= 0 || image.height != 6 * image.width)
            return std::string(kSkyEnvironmentPath) + ": " + size_text(image) +
                   ", not a cubemap strip of six square faces";
    } catch (const std::exception& e) {
        return std::string(kSkyEnvironmentPath) + ": unreadable (" + e.what() + ")";
    }
    return {};
}

SkyWork sky_work(const BakeJob& job) {
    SkyWork work;
    work.sky = !sky_problem(job).empty();
    // The sky's process renders the environment after the sky (blender_atlas.py).
    work.environment_alone = !work.sky && !sky_environment_problem(job).empty();
    return work;
}

RenderCommand sky_environment_command(const BakeJob& job, int threads) {
    RenderCommand command;
    command.argv = blender_running(job, "blender_sky_environment.py");
    for (const std::string& argument :
         {std::string("--manifest"), (job.bake_dir / "manifest.json").string(),
          std::string("--out"), job.bake_dir.string()})
        command.argv.push_back(argument);
    if (threads > 0) {
        command.argv.push_back("--threads");
        command.argv.push_back(std::to_string(threads));
    }
    command.working_dir = job.bake_dir;
    command.log_path = job.bake_dir / "logs" / "sky-environment.log";
    return command;
}

std::optional<DoneFrame> parse_done_line(const std::string& line) {
    static const std::string marker = "sunlapse: done frame ";
    const std::size_t at = line.find(marker);
    if (at == std::string::npos) return std::nullopt;
    DoneFrame done;
    if (std::sscanf(line.c_str() + at + marker.size(), "%d direct+gi %lf", &done.frame_index,
                    &done.seconds) != 2 ||
        done.frame_index < 0 || !(done.seconds >= 0))
        return std::nullopt;
    return done;
}

namespace {

fs::path manifest_path(const BakeJob& job) {
    return job.bake_dir / "manifest.json";
}

void save_manifest(const BakeJob& job) {
    write_manifest(manifest_path(job), job.manifest);
}

void mark_frame_done(BakeJob& job, int index, double seconds) {
    ManifestFrame& frame = job.manifest.frames.at(std::size_t(index));
    frame.direct = direct_image_path(index);
    frame.gi = gi_image_path(index);
    frame.noise = renderer_writes_noise(job) ? noise_image_path(index) : "";
    frame.render_seconds = seconds;
    frame.probe_indirect = job.manifest.probes ? probe_indirect_path(index) : "";
}

constexpr const char* kLogHeader = "# sunlapse bake, ";

void append_log_header(const fs::path& log_path, const RenderCommand& command) {
    std::error_code ec;
    fs::create_directories(log_path.parent_path(), ec);
    std::ofstream log(log_path, std::ios::app);
    const std::time_t now = std::time(nullptr);
    char when[64];
    std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
    log << kLogHeader << when << ": " << shell_command(command.argv) << "\n";
}

// The last `count` lines of `log` that the latest run wrote: those after the
// latest append_log_header(). A batch's log gathers every run's, so a run
// that fails silently must not be blamed with an earlier run's words.
std::vector<std::string> latest_run_tail(const fs::path& log, std::size_t count) {
    std::vector<std::string> tail = log_tail(log, count);
    const auto header = std::find_if(tail.rbegin(), tail.rend(), [](const std::string& line) {
        return line.rfind(kLogHeader, 0) == 0;
    });
    tail.erase(tail.begin(), header.base());
    return tail;
}

// Render seconds by frame from every log in DIR/logs, later lines winning.
std::map<int, double> render_seconds_from_logs(const fs::path& bake_dir) {
    std::map<int, double> seconds;
    std::vector<fs::path> logs;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(bake_dir / "logs", ec))
        if (entry.path().extension() == ".log") logs.push_back(entry.path());
    std::sort(logs.begin(), logs.end(), [](const fs::path& a, const fs::path& b) {
        std::error_code e1, e2;
        return fs::last_write_time(a, e1) < fs::last_write_time(b, e2);
    });
    for (const fs::path& log : logs) {
        std::ifstream in(log);
        for (std::string line; std::getline(in, line);)
            if (auto done = parse_done_line(line)) seconds[done->frame_index] = done->seconds;
    }
    return seconds;
}

// One renderer process the runner is watching.
struct RunningBatch {
    RenderBatch batch;
    RenderCommand command;
    std::unique_ptr<ChildProcess> process;
    std::chrono::steady_clock::time_point start;
    std::streamoff log_offset = 0;
    std::string partial_line;
    std::map<int, double> done_seconds;  // frames it reported done
    std::vector<int> counted;            // frames already marked done
};

std::string log_tail_text(const fs::path& log) {
    const std::string text = join_lines(latest_run_tail(log, 6));
    return text.empty() ? "(empty)" : text;
}

class Runner {
  public:
    Runner(BakeJob& job, Progress* progress) : job_(job), progress_(progress) {}

    void run(const std::vector<int>& frames, bool sky) {
        const int per_process = threads_per_process(job_.threads, job_.jobs);
        std::vector<RenderBatch> queue =
            plan_batches(frames, sky, job_.jobs, job_.max_frames_per_process);
        std::reverse(queue.begin(), queue.end());  // pop from the back, in frame order
        std::vector<RunningBatch> running;
        while (!queue.empty() || !running.empty()) {
            if (interrupt_requested()) {
                // Keep what the killed processes had finished (temporary +
                // rename: any image there is whole).
                for (RunningBatch& r : running) {
                    r.process->kill();
                    read_new_log_lines(r);
                    finish(r, false);
                }
                running.clear();
                throw Error("interrupted: finished frames are kept in " + job_.bake_dir.string() +
                            "; rerun the same command to render the rest");
            }
            while (!failure_ && !queue.empty() && int(running.size()) < std::max(1, job_.jobs)) {
                running.push_back(start(queue.back(), per_process));
                queue.pop_back();
            }
            if (failure_) queue.clear();
            for (RunningBatch& r : running) read_new_log_lines(r);
            for (auto it = running.begin(); it != running.end();) {
                if (it->process->poll()) {
                    read_new_log_lines(*it);
                    finish(*it, true);
                    it = running.erase(it);
                } else {
                    ++it;
                }
            }
            if (!running.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
        if (failure_) throw Error(*failure_);
    }

  private:
    RunningBatch start(const RenderBatch& batch, int threads) {
        RunningBatch r;
        r.batch = batch;
        r.command = render_command(job_, batch, threads);
        append_log_header(r.command.log_path, r.command);
        std::error_code ec;
        r.log_offset = std::streamoff(fs::file_size(r.command.log_path, ec));
        r.start = std::chrono::steady_clock::now();
        r.process = std::make_unique<ChildProcess>(r.command.argv, r.command.log_path,
                                                   r.command.working_dir);
        return r;
    }

    void read_new_log_lines(RunningBatch& r) {
        std::ifstream in(r.command.log_path, std::ios::binary);
        if (!in) return;
        in.seekg(r.log_offset);
        std::string chunk((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        r.log_offset += std::streamoff(chunk.size());
        r.partial_line += chunk;
        std::size_t newline;
        while ((newline = r.partial_line.find('\n')) != std::string::npos) {
            const std::string line = r.partial_line.substr(0, newline);
            r.partial_line.erase(0, newline + 1);
            if (auto done = parse_done_line(line)) {
                r.done_seconds[done->frame_index] = done->seconds;
                const bool ours = std::find(r.batch.frames.begin(), r.batch.frames.end(),
                                            done->frame_index) != r.batch.frames.end();
                if (ours && frame_problem(job_, done->frame_index).empty())
                    count_done(r, done->frame_index, done->seconds);
            }
        }
    }

    void count_done(RunningBatch& r, int index, double seconds) {
        if (std::find(r.counted.begin(), r.counted.end(), index) != r.counted.end()) return;
        r.counted.push_back(index);
        mark_frame_done(job_, index, seconds);
        save_manifest(job_);
        if (progress_) progress_->advance(1);
    }

    // Records the batch's valid frames (and sky); with report_failures, the
    // first frame that is not valid becomes the bake's failure.
    void finish(RunningBatch& r, bool report_failures) {
        const double wall_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
        const std::string program = renderer_name(job_.renderer);
        const auto fail = [&](const std::string& what, const std::string& problem) {
            if (failure_ || !report_failures) return;
            failure_ = what + " failed: " + program + " " + r.process->describe_exit() +
                       (problem.empty() ? "" : " (" + problem + ")") + "; log " +
                       r.command.log_path.string() + " ends: " + log_tail_text(r.command.log_path);
        };
        for (int index : r.batch.frames) {
            const std::string problem = frame_problem(job_, index);
            if (!problem.empty()) {
                fail("frame " + std::to_string(index), problem);
                continue;
            }
            const auto reported = r.done_seconds.find(index);
            // Without the renderer's own figure, its share of the process's time.
            count_done(
                r, index,
                reported != r.done_seconds.end()
                    ? reported->second
                    : wall_seconds / double(std::max<std::size_t>(1, r.batch.frames.size())));
        }
        if (r.batch.sky) {
            const std::string problem = sky_problem(job_);
            if (problem.empty()) {
                job_.manifest.sky = kSkyImagePath;
                if (job_.manifest.probes) job_.manifest.probe_sky = kProbeSkyPath;
                record_features(job_);
                save_manifest(job_);
            } else {
                fail("the sky image", problem);
            }
        }
        // Outputs valid but a non-zero exit still means something went wrong.
        if (!r.process->succeeded()) fail(r.batch.label(), "");
    }

    BakeJob& job_;
    Progress* progress_;
    std::optional<std::string> failure_;
};

}  // namespace

void render_frames(BakeJob& job, const std::vector<int>& frame_indices, bool sky,
                   Progress* progress) {
    for (int index : frame_indices)
        if (index < 0 || std::size_t(index) >= job.manifest.frames.size())
            throw Error("render_frames: frame " + std::to_string(index) +
                        " is not in the manifest (" + std::to_string(job.manifest.frames.size()) +
                        " frames)");
    if (frame_indices.empty() && !sky) return;
    fs::create_directories(job.bake_dir / "logs");
    Runner(job, progress).run(frame_indices, sky);
}

namespace {

// frame_problem() of every frame of the manifest, on every core: decoding
// the images is what a verify run spends its time on.
std::vector<std::string> frame_problems(const BakeJob& job) {
    const std::size_t count = job.manifest.frames.size();
    std::vector<std::string> problems(count);
    std::atomic<std::size_t> next{0};
    std::mutex failure_mutex;
    std::exception_ptr failure;
    const auto check = [&] {
        try {
            for (std::size_t i; (i = next++) < count;)
                problems[i] = frame_problem(job, job.manifest.frames[i].index);
        } catch (...) {
            const std::lock_guard<std::mutex> hold(failure_mutex);
            if (!failure) failure = std::current_exception();
            next = count;
        }
    };
    const std::size_t workers =
        std::min<std::size_t>(count, std::max(1u, std::thread::hardware_concurrency()));
    std::vector<std::thread> threads;
    for (std::size_t w = 1; w < workers; ++w) threads.emplace_back(check);
    check();
    for (std::thread& t : threads) t.join();
    if (failure) std::rethrow_exception(failure);
    return problems;
}

}  // namespace

std::vector<int> frames_to_render(BakeJob& job, const std::vector<int>& selected) {
    if (!job.valid_images) job.valid_images = std::make_shared<ValidImages>();
    const std::vector<std::string> problems = frame_problems(job);
    std::map<int, double> logged;
    bool logs_read = false;
    std::vector<int> todo;
    for (std::size_t i = 0; i < job.manifest.frames.size(); ++i) {
        ManifestFrame& frame = job.manifest.frames[i];
        if (problems[i].empty()) {
            double seconds = frame.render_seconds;
            if (seconds <= 0) {
                if (!logs_read) logged = render_seconds_from_logs(job.bake_dir), logs_read = true;
                const auto it = logged.find(frame.index);
                seconds = it == logged.end() ? 0.0 : it->second;
            }
            mark_frame_done(job, frame.index, seconds);
            continue;
        }
        frame.direct.clear();
        frame.gi.clear();
        frame.noise.clear();
        frame.probe_indirect.clear();
        frame.render_seconds = 0;
        if (selected.empty() ||
            std::find(selected.begin(), selected.end(), frame.index) != selected.end())
            todo.push_back(frame.index);
    }
    job.manifest.sky = sky_problem(job).empty() ? kSkyImagePath : "";
    job.manifest.probe_sky = job.manifest.probes && !job.manifest.sky.empty() ? kProbeSkyPath : "";
    record_features(job);
    return todo;
}

namespace {

struct FolderLock {
    int fd = -1;
    ~FolderLock() {
        if (fd >= 0) ::close(fd);
    }
};

std::shared_ptr<const void> lock_bake_folder(const fs::path& dir) {
    auto lock = std::make_shared<FolderLock>();
    const fs::path path = dir / ".lock";
    lock->fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock->fd < 0)
        throw Error(path.string() +
                    ": cannot create the bake folder's lock file: " + std::strerror(errno));
    if (::flock(lock->fd, LOCK_EX | LOCK_NB) != 0) {
        std::string holder;
        char buffer[32] = {};
        if (::pread(lock->fd, buffer, sizeof buffer - 1, 0) > 0) holder = buffer;
        while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' '))
            holder.pop_back();
        throw Error(dir.string() + ": another sunlapse bake is rendering into this folder" +
                    (holder.empty() ? "" : " (pid " + holder + ")"));
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(lock->fd, 0) == 0) {
        [[maybe_unused]] auto n = ::pwrite(lock->fd, pid.data(), pid.size(), 0);
    }
    return lock;
}

// The folders of a bake's images (the sky aside, a file of its own).
constexpr const char* kImageFolders[] = {"direct", "gi", "noise", "probes"};

void discard_outputs(const fs::path& dir) {
    std::error_code ec;
    for (const char* sub : kImageFolders) fs::remove_all(dir / sub, ec);
    for (const char* sub : {"logs", "povray"}) fs::remove_all(dir / sub, ec);
    fs::remove(dir / kSkyImagePath, ec);
    fs::remove(dir / kAtlasScenePath, ec);  // a changed spec may change the lightmap UVs
}

// The renderer's own words for its version: "Blender 3.4.1", "POV-Ray 3.7.0.10...".
std::string renderer_version(const BakeJob& job) {
    const std::vector<std::string> argv =
        job.renderer == Renderer::blender
            ? std::vector<std::string>{job.blender_program, "--version"}
            : std::vector<std::string>{find_program("povray").string(), "--version"};
    const std::string prefix = job.renderer == Renderer::blender ? "Blender " : "POV-Ray ";
    const std::vector<std::string> lines = output_lines(run_and_capture(argv).output);
    for (const std::string& line : lines)
        if (line.rfind(prefix, 0) == 0) return line;
    return lines.empty() ? "unknown" : lines.front();
}

// The renderer's programs as absolute paths (an Error naming the Debian
// package when one is missing), and its version into the manifest.
void find_renderer(BakeJob& job) {
    if (job.renderer == Renderer::blender) {
        job.blender_program = find_program("blender").string();
    } else {
        job.python_program = find_program("python3").string();
        find_program("povray");  // the script runs it; name the package here
    }
    job.manifest.renderer_version = renderer_version(job);
}

// Atlas mode: frames are only as good as the lightmap UVs they were baked
// through. When the atlas scene is gone, a regenerated one need not match,
// so frames and sky baked before are discarded (and baked again).
void forget_frames_without_atlas_scene(BakeJob& job) {
    if (job.manifest.mode != "atlas") return;
    std::error_code ec;
    if (fs::is_regular_file(job.bake_dir / job.manifest.atlas_scene, ec)) return;
    bool any = !job.manifest.sky.empty();
    for (const ManifestFrame& frame : job.manifest.frames) any = any || !frame.direct.empty();
    if (!any) return;
    std::cerr << "bake: " << (job.bake_dir / job.manifest.atlas_scene).string()
              << " is missing: the frames baked through its lightmap UVs are discarded\n";
    for (const char* sub : {"direct", "gi", "noise"}) fs::remove_all(job.bake_dir / sub, ec);
    fs::remove(job.bake_dir / kSkyImagePath, ec);
    frames_to_render(job, {});
    save_manifest(job);
}

// The script's own one-line reason ("<marker>..." in the log), else the log's tail.
std::string failure_reason(const fs::path& log_path, const std::string& marker) {
    std::string reason;
    for (const std::string& line : latest_run_tail(log_path, 40))
        if (const auto at = line.find(marker); at != std::string::npos)
            reason = line.substr(at + marker.size());
    return reason.empty() ? log_tail_text(log_path) : reason;
}

// Atlas mode: one Blender process makes the atlas scene (lightmap UVs)
// before any frame, so parallel processes all bake the same UVs and a bad
// atlas (charts that do not fit) stops the bake with one line before any
// frame renders. The frame processes would make it themselves under a lock
// (the farm's case); here its failure is reported on its own.
void prepare_atlas_scene(const BakeJob& job) {
    if (job.manifest.mode != "atlas") return;
    std::error_code ec;
    const fs::path scene = job.bake_dir / job.manifest.atlas_scene;
    if (fs::is_regular_file(scene, ec)) return;
    RenderCommand command = render_command(job, RenderBatch{}, threads_per_process(job.threads, 1));
    command.argv.push_back("--prepare-atlas");
    command.log_path = job.bake_dir / "logs" / "atlas-scene.log";
    append_log_header(command.log_path, command);
    std::cerr << "bake: making the atlas scene " << scene.string() << " (lightmap UVs)\n";
    ChildProcess process(command.argv, command.log_path, command.working_dir);
    process.wait();
    if (process.succeeded() && fs::is_regular_file(scene, ec)) return;
    throw Error("the atlas scene " + scene.string() + " failed: " + renderer_name(job.renderer) +
                " " + process.describe_exit() + ": " +
                failure_reason(command.log_path, "blender_render: error: ") + "; log " +
                command.log_path.string());
}

}  // namespace

void render_sky_environment(const BakeJob& job) {
    const RenderCommand command = sky_environment_command(job, threads_per_process(job.threads, 1));
    append_log_header(command.log_path, command);
    std::cerr << "bake: rendering the sky environment "
              << (job.bake_dir / kSkyEnvironmentPath).string()
              << " (the sky was rendered before it existed)\n";
    ChildProcess process(command.argv, command.log_path, command.working_dir);
    // The bake's interrupt handlers are in place here (run_bake): a SIGINT
    // only sets a flag, which this loop must look at, as the Runner does.
    while (!process.poll()) {
        if (interrupt_requested()) {
            process.kill();
            throw Error(
                "interrupted: the sky environment was not finished; the frames and the "
                "sky are kept in " +
                job.bake_dir.string() + "; rerun the same command to render it");
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    const std::string problem = sky_environment_problem(job);
    if (process.succeeded() && problem.empty()) return;
    throw Error(std::string("the sky environment failed: ") + renderer_name(job.renderer) + " " +
                process.describe_exit() + ": " +
                failure_reason(command.log_path, "blender_sky_environment: error: ") +
                (problem.empty() ? "" : " (" + problem + ")") + "; log " +
                command.log_path.string());
}

BakeJob prepare_bake(const BakeOptions& options, bool with_programs) {
    const BakeSpec spec = read_bake_spec(options.spec_path);
    BakeJob job;
    job.renderer = options.renderer ? *options.renderer : parse_renderer(spec.renderer);
    job.jobs = options.jobs.value_or(spec.jobs.value_or(1));
    if (job.jobs < 1) throw Error("--jobs: must be at least 1, got " + std::to_string(job.jobs));
    if (options.threads < 0)
        throw Error("--threads: must be >= 0, got " + std::to_string(options.threads));
    job.threads = options.threads;
    job.manifest = plan_day(spec);
    job.manifest.renderer = renderer_name(job.renderer);
    // The spec checked its own renderer; one named on the command line is
    // checked against the spec here, before the folder is touched.
    if (options.renderer)
        if (const auto refusal = renderer_refusal(spec, renderer_name(job.renderer)))
            throw Error(std::string("--renderer ") + renderer_name(job.renderer) + ": " +
                        options.spec_path.string() + ": " + refusal->key + ": " + refusal->reason);
    job.bake_dir = fs::absolute(options.out_dir).lexically_normal();
    // A bad --frames is refused before the folder is made or touched.
    if (!options.frames.empty()) parse_frame_range(options.frames, int(job.manifest.frames.size()));

    std::error_code ec;
    fs::create_directories(job.bake_dir, ec);
    if (ec) throw Error(job.bake_dir.string() + ": cannot create the bake folder: " + ec.message());
    job.folder_lock = lock_bake_folder(job.bake_dir);

    const fs::path existing_path = manifest_path(job);
    if (fs::exists(existing_path)) {
        std::optional<Manifest> old;
        std::string refusal;
        try {
            old = read_manifest(existing_path);
            if (old->spec_hash != job.manifest.spec_hash)
                refusal = existing_path.string() +
                          " was planned from a different spec (spec hash " + old->spec_hash +
                          " there, " + job.manifest.spec_hash + " for " +
                          options.spec_path.string() + ")";
            else if (old->renderer != job.manifest.renderer)
                refusal = existing_path.string() + " was baked with " + old->renderer + ", not " +
                          job.manifest.renderer;
        } catch (const Error& e) {
            refusal = std::string(e.what()) + " (cannot resume from it)";
        }
        if (!refusal.empty() && !options.force)
            throw Error(
                refusal +
                "; bake into another folder, or pass --force to discard its frames and re-bake");
        if (!refusal.empty()) {
            std::cerr << "bake: --force: " << refusal << "; discarding its images and logs\n";
            discard_outputs(job.bake_dir);
        } else {
            // Same spec: keep what the old manifest knew that the disk cannot tell.
            for (ManifestFrame& frame : job.manifest.frames)
                if (std::size_t(frame.index) < old->frames.size())
                    frame.render_seconds = old->frames[std::size_t(frame.index)].render_seconds;
            job.manifest.renderer_version = old->renderer_version;
            // A sky already rendered keeps the samples it was rendered with
            // (0 from a manifest before render.sky_samples: the frames').
            if (!old->sky.empty()) job.manifest.sky_samples = old->sky_samples;
        }
    }
    if (with_programs) find_renderer(job);
    for (const char* name : {kAdaptiveRecordName, kAdaptivePlotName}) {
        fs::remove(job.bake_dir / name, ec);
        if (ec)
            throw Error((job.bake_dir / name).string() +
                        ": cannot remove an earlier run's record: " + ec.message());
    }
    frames_to_render(job, {});
    save_manifest(job);
    return job;
}

namespace {

// The images a bake has left in DIR, named by its manifest or not: what
// discard_outputs() would remove, temporaries aside.
std::size_t bake_images_on_disk(const fs::path& dir) {
    std::size_t count = 0;
    std::error_code ec;
    for (const char* sub : kImageFolders) {
        if (!fs::is_directory(dir / sub, ec)) continue;
        for (auto it = fs::recursive_directory_iterator(dir / sub, ec);
             !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
            count += it->is_regular_file(ec) && lower_extension(it->path()) == ".exr" &&
                     it->path().filename().string().rfind(".tmp-", 0) != 0;
    }
    return count + (fs::is_regular_file(dir / kSkyImagePath, ec) ? 1 : 0);
}

bool is_temporary(const fs::directory_entry& entry) {
    const std::string name = entry.path().filename().string();
    std::error_code ec;
    if (entry.is_directory(ec))
        return name.rfind(".cubemap-faces-", 0) == 0 ||
               (name.rfind("work-", 0) == 0 && entry.path().parent_path().filename() == "povray");
    return name.rfind(".tmp-", 0) == 0 || is_temporary_sibling_name(name);
}

}  // namespace

std::size_t remove_leftover_temporaries(const fs::path& dir) {
    std::vector<fs::path> leftovers;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (it->is_symlink(ec) || !is_temporary(*it)) continue;
        leftovers.push_back(it->path());
        it.disable_recursion_pending();  // a work folder goes whole
    }
    std::size_t removed = 0;
    for (const fs::path& path : leftovers) removed += fs::remove_all(path, ec) > 0 && !ec;
    if (removed > 0)
        std::cerr << "bake: " << dir.string() << ": removed " << removed
                  << (removed == 1 ? " temporary" : " temporaries")
                  << " that interrupted renders left\n";
    return removed;
}

ExistingPlan check_existing_plan(const fs::path& dir, const Manifest& planned,
                                 const fs::path& spec_path) {
    const fs::path path = dir / "manifest.json";
    ExistingPlan plan;
    if (!fs::exists(path)) return plan;
    plan.lock = lock_bake_folder(dir);
    std::optional<Manifest> old;
    std::string unreadable;
    try {
        old = read_manifest(path);
    } catch (const Error& e) {
        unreadable = e.what();
    }
    const std::size_t rendered = old ? manifest_files(*old).size() : 0;
    if (old && old->spec_hash == planned.spec_hash) {
        plan.keep = true;
        plan.rendered_files = rendered;
        return plan;
    }
    const std::string remedy =
        "; plan into another folder, or run `sunlapse bake` with --force to discard them and "
        "re-bake";
    const std::string hashes = old ? "(spec hash " + old->spec_hash + " there, " +
                                         planned.spec_hash + " for " + spec_path.string() + ")"
                                   : "";
    if (rendered > 0)
        throw Error(path.string() + " names " + std::to_string(rendered) +
                    " rendered files of another spec " + hashes + remedy);
    // Images the manifest does not name yet (an --emit-jobs farm's, which a
    // bake verifies) are a bake's all the same.
    const std::size_t on_disk = bake_images_on_disk(dir);
    if (on_disk > 0)
        throw Error((old ? path.string() + " was planned from another spec " + hashes
                         : unreadable + " (whose spec cannot be told)") +
                    ", and " + dir.string() + " holds " + std::to_string(on_disk) +
                    (on_disk == 1 ? " rendered image" : " rendered images") + " that a bake of " +
                    spec_path.string() + " would take for its own" + remedy);
    return plan;
}

BakeSummary run_bake(const BakeOptions& options) {
    const bool emit = !options.emit_jobs.empty();
    // A job list that cannot be written is refused before prepare_bake()
    // touches the folder (--force discards its images there); that it
    // replaces none of the bake's files is checked once they are known.
    if (emit)
        check_output_path(options.emit_jobs, "--emit-jobs", {},
                          {{options.spec_path, "the spec"},
                           {options.out_dir / "manifest.json", "the bake's manifest"}});
    // Plan and compare first, without the renderer: a folder that needs
    // nothing can be verified on a machine that has none.
    BakeJob job = prepare_bake(options, false);
    if (emit) {
        std::vector<NamedInput> inputs = bake_files_as_inputs(job.bake_dir, job.manifest);
        inputs.push_back({options.spec_path, "the spec"});
        inputs.push_back({job.manifest.scene, "the scene"});
        check_output_path(options.emit_jobs, "--emit-jobs", {}, inputs);
    }
    if (!emit) forget_frames_without_atlas_scene(job);
    const int frame_count = int(job.manifest.frames.size());
    const std::vector<int> selected = options.frames.empty()
                                          ? std::vector<int>()
                                          : parse_frame_range(options.frames, frame_count);
    std::vector<int> todo = frames_to_render(job, selected);
    const bool sky = job.manifest.sky.empty();
    // An atlas bake whose sky predates its environment gets it here, also
    // under --frames (as the sky does); --emit-jobs leaves it to this
    // verify run, one process of seconds.
    const bool environment_alone = !sky && sky_work(job).environment_alone;

    BakeSummary summary;
    summary.bake_dir = job.bake_dir;
    summary.frame_count = frame_count;
    summary.frames_selected = selected.empty() ? frame_count : int(selected.size());
    summary.frames_skipped = summary.frames_selected - int(todo.size());

    if (emit) {
        // One frame per command: farm tasks are independent and each node pays its own start-up.
        std::string text;
        for (const RenderBatch& batch :
             plan_batches(todo, sky, std::max<int>(1, int(todo.size())), 1)) {
            text += render_command(job, batch, job.threads).shell_line() + "\n";
            ++summary.commands_emitted;
        }
        fs::create_directories(job.bake_dir / "logs");
        write_text_file(options.emit_jobs, text);
        save_manifest(job);
        std::cerr << "bake: wrote " << summary.commands_emitted << " commands to "
                  << options.emit_jobs.string() << " (" << summary.frames_skipped
                  << " frames already done); run each once, in any order, then rerun this "
                     "command without --emit-jobs to verify and complete the manifest\n";
        return summary;
    }

    if (!todo.empty() || sky || environment_alone) {
        find_renderer(job);
        save_manifest(job);
        const int per_process = threads_per_process(job.threads, job.jobs);
        std::cerr << "bake: " << job.bake_dir.string() << ": " << summary.frames_skipped << " of "
                  << summary.frames_selected << " frames already done; rendering " << todo.size()
                  << (sky                 ? " and the sky"
                      : environment_alone ? " and the sky environment"
                                          : "")
                  << " with " << job.manifest.renderer_version << " (" << job.jobs << " process"
                  << (job.jobs == 1 ? "" : "es") << " at once, " << per_process << " thread"
                  << (per_process == 1 ? "" : "s") << " each)\n";
        prepare_atlas_scene(job);
        install_interrupt_handlers();
        Progress progress("bake", int(todo.size()), options.terminal);
        try {
            render_frames(job, todo, sky, &progress);
        } catch (...) {
            progress.finish();
            throw;
        }
        progress.finish();
        if (environment_alone) render_sky_environment(job);
        summary.frames_rendered = int(todo.size());
        summary.sky_rendered = sky;
    }
    const std::vector<int> missing = frames_to_render(job, {});
    save_manifest(job);
    summary.complete = missing.empty() && !job.manifest.sky.empty();
    if (summary.complete) remove_leftover_temporaries(job.bake_dir);
    std::cerr << "bake: " << job.bake_dir.string() << ": " << (frame_count - int(missing.size()))
              << " of " << frame_count << " frames done"
              << (job.manifest.sky.empty() ? ", sky missing" : " and the sky")
              << (summary.complete ? "; complete" : "") << "\n";
    return summary;
}

}  // namespace sunlapse
