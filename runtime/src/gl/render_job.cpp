#include "sunlapse/render_job.h"

#include <optional>
#include <utility>

#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/frame_inputs.h"
#include "sunlapse/gl_context.h"
#include "sunlapse/pack_scene.h"
#include "sunlapse/tonemap.h"
#include "sunlapse/weights.h"

namespace sunlapse {

namespace fs = std::filesystem;

RenderResult run_render_job(const RenderJob& job,
                            const std::function<void(const std::string&)>& warn,
                            const std::function<void(const fs::path&)>& written,
                            const std::function<void(int done, int passes)>& still_pass) {
    const std::string ext = lower_extension(job.output);
    if (ext != ".exr" && ext != ".png")
        throw Error("-o " + job.output.string() +
                    ": expected a .exr (linear) or .png (tone-mapped) file name");
    if (job.minutes.empty())
        throw Error("no minute to render: pass --minute, --time or --timelapse");
    for (double m : job.minutes) check_minute(m, "minute");
    if (job.exposure && !(*job.exposure > 0)) throw Error("--exposure must be positive");

    const Pack pack = read_pack(job.pack);
    if (const std::string outside = minutes_outside_warning(pack, job.minutes); !outside.empty())
        warn(outside);
    const PackScene scene = load_pack_scene(pack, job.pack, job.scene, warn);
    std::vector<DynamicObject> objects;
    for (const AddSpec& add : job.adds) {
        DynamicObject object;
        object.scene = load_gltf(add.object);
        object.position_m = add.position_m;
        object.scale = add.scale;
        objects.push_back(std::move(object));
    }
    check_scene_for_mode(pack.mode, scene.scene, "scene " + scene.path.string());
    if (!job.view.empty() && pack.mode == "screen")
        throw Error("--eye, --target, --yaw, --pitch and --yfov need a cubemap or atlas pack: " +
                    job.pack.string() + " is a screen-mode pack, renders of camera '" +
                    pack.camera + "' that fit only its view");
    const CameraView view = resolve_view(job.view, view_of_camera(scene.camera));
    check_view_for_mode(pack.mode, scene.camera, view);
    const OutputSize fallback = default_output_size(pack);
    const PixelSize size =
        job.size.width > 0 ? job.size : PixelSize{fallback.width, fallback.height};
    if (const std::string problem =
            output_size_problem(pack.mode, pack.width, pack.height, size.width, size.height);
        !problem.empty())
        throw Error("--size " + problem + " ('" + pack.camera + "')");

    // Made before the GL starts, so that a folder that cannot be made fails
    // at once; removed again if the GL or a frame fails.
    FoldersMadeForOutput output_folders(job.output.parent_path());
    if (const fs::path folder = job.output.parent_path(); !folder.empty()) {
        std::error_code ec;
        fs::create_directories(folder, ec);
        if (ec)
            throw Error("-o " + job.output.string() + ": cannot create " + folder.string() + ": " +
                        ec.message());
    }

    gl::HeadlessContext context;
    Renderer renderer(pack, scene.scene, scene.camera, job.settings);
    for (const DynamicObject& o : objects) renderer.add_object(o);
    renderer.set_output_size(size.width, size.height);
    if (!job.view.empty()) renderer.set_view(view);

    RenderResult result;
    result.gl_renderer = context.info().gl_renderer;
    const bool png = ext == ".png";
    // The minute the renderer holds, when it was rendered for the exposure.
    std::optional<double> rendered;
    if (job.exposure) {
        result.exposure = *job.exposure;
    } else if (png) {
        // One exposure for the whole sequence, so a time-lapse does not
        // flicker: the brightest minute's, as the importer exposes its day
        // (a night or dusk minute in the middle would overexpose the rest).
        rendered = brightest_minute(pack, job.minutes);
        renderer.render(frame_inputs_at(pack, *rendered, job.terms),
                        job.timelapse ? nullptr : still_pass);
        result.exposure = auto_exposure(renderer.read_linear());
    }
    for (std::size_t i = 0; i < job.minutes.size(); ++i) {
        // A still is its own brightest minute: rendered once, not twice.
        if (rendered != job.minutes[i])
            renderer.render(frame_inputs_at(pack, job.minutes[i], job.terms),
                            job.timelapse ? nullptr : still_pass);
        rendered.reset();
        const fs::path out = job.timelapse ? timelapse_frame_path(job.output, int(i)) : job.output;
        if (png)
            write_png(out, renderer.read_display(result.exposure));
        else
            write_exr(out, renderer.read_linear());
        result.written.push_back(out);
        if (written) written(out);
    }
    output_folders.keep();
    return result;
}

}  // namespace sunlapse
