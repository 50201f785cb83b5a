#include "sunlapse/bake_reader.h"

#include <cmath>

#include "sunlapse/atlas_import.h"
#include "sunlapse/clock.h"
#include "sunlapse/error.h"
#include "sunlapse/keyframes.h"

namespace sunlapse {

namespace fs = std::filesystem;

namespace {

// More negative energy than this fraction of the positive means GI and direct
// do not belong together (different sun, different scene), not noise.
constexpr double kSuspiciousNegativeFraction = 0.05;

// The largest value a frame may hold, W/(m^2 sr): 1e15 squared and summed
// over a billion pixels stays within float.
constexpr float kLargestRadiance = 1e15f;

// Reads one bake image, checking what the manifest promises about it.
Image read_checked(const fs::path& dir, const std::string& relative, const std::string& label,
                   const std::string& role, const Manifest& m, const BakeReadOptions& options,
                   Bake& bake) {
    if (relative.empty()) {
        const std::string manifest = (dir / "manifest.json").string();
        if (role == "sky")
            throw Error(manifest +
                        ": sky: empty, the sky is not rendered yet (rerun sunlapse bake)");
        throw Error(manifest + ": " + label + ": names no " + role +
                    " file, though a frame is rendered with both (rerun sunlapse bake)");
    }
    const fs::path path = dir / relative;
    // "frame 5 (minute 650, 10:50): gi file P", and the sky's "sky file P".
    const std::string where =
        (label == role ? std::string() : label + ": ") + role + " file " + path.string();
    const std::string problem = check_exr(path, m.width, m.height, /*read_pixels=*/false);
    if (!problem.empty()) {
        if (problem == "missing") throw Error(where + ": missing");
        if (problem.rfind("size ", 0) == 0)
            throw Error(where + ": " + problem + " (the manifest's size)");
        throw Error(where + ": " + problem);
    }
    Image image;
    try {
        image = read_image(path);
    } catch (const Error& e) {
        // The door's message starts with the path, which `where` already names.
        const std::string what = e.what();
        const std::string prefix = path.string() + ": ";
        throw Error(where + ": " +
                    (what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what));
    }
    if (image.channels < 3) throw Error(where + ": missing R, G, B channels");
    if (image.channels == 4) {
        // Alpha plays no part in light; keep RGB.
        Image rgb(image.width, image.height, 3);
        for (std::size_t i = 0; i < image.pixel_count(); ++i)
            for (int c = 0; c < 3; ++c) rgb.pixels[i * 3 + c] = image.pixels[i * 4 + c];
        image = std::move(rgb);
    }
    long bad = 0;
    int first_x = -1, first_y = -1;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            bool finite = true;
            for (int c = 0; c < 3; ++c) {
                const float v = image.at(x, y, c);
                finite = finite && std::isfinite(v);
                // Light far beyond any renderer's (the sun's disk is ~2e7
                // W/(m^2 sr)) is a broken file; squared in the float Gram
                // matrix it overflowed, and the failure surfaced as the
                // pack's non-finite coefficients.
                if (std::isfinite(v) && std::abs(v) > kLargestRadiance)
                    throw Error(where + ": " + format_number(v) + " at x " + std::to_string(x) +
                                ", y " + std::to_string(y) +
                                " is beyond any light a renderer writes (" +
                                format_number(kLargestRadiance) + ")");
            }
            if (finite) continue;
            if (bad++ == 0) first_x = x, first_y = y;
            if (options.fix_nonfinite)
                for (int c = 0; c < 3; ++c) image.at(x, y, c) = 0.0f;
        }
    if (bad > 0) {
        const std::string what = std::to_string(bad) + " non-finite pixel" + (bad == 1 ? "" : "s") +
                                 ", first at x " + std::to_string(first_x) + ", y " +
                                 std::to_string(first_y);
        if (!options.fix_nonfinite)
            throw Error(where + ": " + what + " (--fix-nonfinite zeroes them)");
        bake.nonfinite_fixed += bad;
        bake.notes.push_back(where + ": zeroed " + what);
    }
    return image;
}

}  // namespace

std::string frame_label(const ManifestFrame& frame) {
    return "frame " + std::to_string(frame.index) + " (minute " + std::to_string(frame.minute) +
           ", " + clock_text(frame.minute) + ")";
}

IndirectFrame subtract_direct(const Image& gi, const Image& direct, const std::string& where) {
    if (!gi.same_size(direct) || gi.channels != 3 || direct.channels != 3)
        throw Error(where + ": GI is " + size_text(gi) + ", direct is " + size_text(direct) +
                    " (both must be the same size, RGB)");
    IndirectFrame out;
    out.image = Image(gi.width, gi.height, 3);
    for (std::size_t i = 0; i < gi.pixels.size(); ++i) {
        const float v = gi.pixels[i] - direct.pixels[i];
        out.image.pixels[i] = v;
        if (v < 0) {
            ++out.negative_values;
            out.negative_sum += v;
        } else {
            out.positive_sum += v;
        }
    }
    return out;
}

std::vector<NamedInput> bake_inputs(const fs::path& dir) {
    try {
        const Manifest manifest = read_manifest(dir / "manifest.json");
        std::vector<NamedInput> inputs = bake_files_as_inputs(dir, manifest);
        // Read by the import beside the manifest's files, which do not name it.
        if (manifest.mode == "atlas")
            inputs.push_back(
                {dir / kAtlasSkyEnvironmentFile,
                 std::string("the bake's sky environment (") + kAtlasSkyEnvironmentFile + ")"});
        return inputs;
    } catch (const Error&) {
        // read_bake() will say what is wrong with it; until then it is an input.
        return {{dir / "manifest.json", "the bake's manifest"}};
    }
}

Bake read_bake(const fs::path& dir, const BakeReadOptions& options,
               const FrameReadCallback& on_frame) {
    Bake bake;
    bake.dir = dir;
    const fs::path manifest_path = dir / "manifest.json";
    if (!fs::is_directory(dir))
        throw Error(dir.string() + ": not a bake folder (" +
                    (fs::exists(dir) ? "a file, not a folder" : "no such folder") + ")");
    if (!fs::exists(manifest_path))
        throw Error(manifest_path.string() + ": missing (not a bake folder?)");
    bake.manifest = read_manifest(manifest_path);
    const Manifest& m = bake.manifest;
    if (m.frames.empty())
        throw Error(manifest_path.string() + ": frames: empty, nothing to import");
    for (std::size_t f = 1; f < m.frames.size(); ++f)
        if (m.frames[f].minute <= m.frames[f - 1].minute)
            throw Error(manifest_path.string() +
                        ": frames: minutes are not strictly increasing at " +
                        frame_label(m.frames[f]));
    if (options.on_manifest) options.on_manifest(int(m.frames.size()));
    bake.sky = read_checked(dir, m.sky, "sky", "sky", m, options, bake);
    int unrendered = 0;
    for (const ManifestFrame& frame : m.frames) {
        const std::string label = frame_label(frame);
        if (frame.direct.empty() && frame.gi.empty()) {
            ++unrendered;
            bake.rendered.push_back(false);
            bake.direct.emplace_back();
            bake.indirect.emplace_back();
            bake.noise.emplace_back();
            if (on_frame) on_frame(frame.index);
            continue;
        }
        bake.rendered.push_back(true);
        Image direct = read_checked(dir, frame.direct, label, "direct", m, options, bake);
        const Image gi = read_checked(dir, frame.gi, label, "gi", m, options, bake);
        IndirectFrame indirect = subtract_direct(gi, direct, label);
        if (-indirect.negative_sum > kSuspiciousNegativeFraction * indirect.positive_sum &&
            -indirect.negative_sum > 0)
            bake.notes.push_back(
                label + ": GI is below direct for " + std::to_string(indirect.negative_values) +
                " values (" +
                (indirect.positive_sum > 0
                     ? "negative energy " +
                           format_number(-indirect.negative_sum / indirect.positive_sum * 100) +
                           "% of the positive"
                     : std::string("and nowhere above it")) +
                "): do the direct and GI renders match?");
        bake.direct.push_back(std::move(direct));
        bake.indirect.push_back(std::move(indirect.image));
        bake.noise.push_back(
            frame.noise.empty() ? Image()
                                : read_checked(dir, frame.noise, label, "noise", m, options, bake));
        if (on_frame) on_frame(frame.index);
    }
    if (unrendered == int(m.frames.size()))
        throw Error(manifest_path.string() +
                    ": no frame names its direct and gi files (not baked yet?)");
    // A sunlit frame not rendered is interpolated from the rendered frames
    // around it in its sunlit run, as `bake --adaptive` leaves them; one
    // with none on a side (the run's first or last frame not rendered) has
    // nothing to interpolate from, and the day would show no indirect light
    // there: an unfinished bake (`bake --frames`), not an adaptive one.
    std::vector<bool> sunlit(m.frames.size());
    for (std::size_t f = 0; f < m.frames.size(); ++f) sunlit[f] = m.frames[f].sun_up();
    int skipped_sunlit = 0;
    for (const auto& [first, last] : usable_runs(sunlit)) {
        for (const int edge : {first, last})
            if (!bake.rendered[std::size_t(edge)])
                throw Error(manifest_path.string() + ": " +
                            frame_label(m.frames[std::size_t(edge)]) +
                            ": the sun is up but the frame is not rendered, and it " +
                            (edge == first ? "begins" : "ends") +
                            " its sunlit run, so nothing is there to interpolate it from "
                            "(an unfinished bake? rerun sunlapse bake)");
        for (int f = first; f <= last; ++f) skipped_sunlit += !bake.rendered[std::size_t(f)];
    }
    if (skipped_sunlit > 0)
        bake.notes.push_back(
            std::to_string(skipped_sunlit) + " sunlit frame" +
            (skipped_sunlit == 1 ? " was" : "s were") +
            " not rendered (an adaptive bake): interpolated from " +
            (skipped_sunlit == 1 ? "its" : "their") +
            " rendered neighbours, no "
            "keyframe (docs/import.md, \"Skipped frames in the tile-sparse basis\")");
    return bake;
}

}  // namespace sunlapse
