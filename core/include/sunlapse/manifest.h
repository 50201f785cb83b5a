// The manifest: the one source of truth for the sun at each frame of a bake.
// `sunlapse plan` writes it, `sunlapse bake` completes it with file names and
// timings, the renderers, the importer and (through the pack) the runtime read
// it. Nobody recomputes the sun elsewhere. docs/manifest.md documents the JSON.
//
// Axes are glTF's: +X east, +Y up, -Z north. Minutes are local clock minutes
// since midnight. Irradiance is linear RGB in W/m^2 on a surface facing the sun.
#pragma once

#include <filesystem>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "sunlapse/files.h"
#include "sunlapse/probes.h"

namespace sunlapse {

inline constexpr int kManifestFormatVersion = 1;
// Atlas mode: where the bake writes the scene it bakes (Manifest::atlas_scene).
inline constexpr const char* kAtlasScenePath = "scene_atlas.glb";

struct Location {
    double latitude_deg = 0;   // north positive
    double longitude_deg = 0;  // east positive
    double utc_offset_hours = 0;
};

struct ManifestFrame {
    int index = 0;
    int minute = 0;                     // local clock minutes since midnight
    double sun_elevation_deg = 0;       // apparent (with refraction)
    double sun_azimuth_deg = 0;         // clockwise from north
    glm::dvec3 sun_direction{0, 1, 0};  // unit vector toward the sun, glTF axes
    glm::dvec3 sun_irradiance{0};       // linear RGB, W/m^2; zero below the horizon
    double sky_scale = 0;               // factor on the once-rendered sky image
    // Filled by bake; paths relative to the bake folder. Empty until rendered.
    std::string direct;
    std::string gi;
    // The frame's Monte Carlo noise, when the renderer makes it (Blender):
    // (I_a - I_b) / 2 for the indirect images I = gi - direct of two
    // independent half-sample renders whose mean is direct/gi; same size,
    // float RGB. Empty: none (POV-Ray, older bakes, synthetic days).
    std::string noise;
    // The frame's probe tile strip of indirect light (sunlapse/probes.h),
    // when the manifest has a probe grid; empty until rendered, and absent
    // from the JSON then.
    std::string probe_indirect;
    double render_seconds = 0;

    bool sun_up() const {
        return sun_irradiance.x > 0 || sun_irradiance.y > 0 || sun_irradiance.z > 0;
    }
};

struct Manifest {
    int format_version = kManifestFormatVersion;
    std::string spec_hash;  // hex digest of the canonical spec JSON
    std::string scene;      // absolute glTF path (the spec's, resolved against the spec's
                            // folder; read_manifest() takes a relative one from its folder)
    std::string camera;     // camera node name
    std::string mode;       // screen | cubemap | atlas
    Location location;
    std::string date;           // YYYY-MM-DD
    int width = 0, height = 0;  // image size in pixels
    std::string renderer;       // blender | povray
    int samples = 0, bounces = 0;
    // The samples of the one sky image (the spec's render.sky_samples or its
    // default); 0, absent from the JSON: the same as samples, as bakes
    // planned before the key rendered it.
    int sky_samples = 0;
    // The sky at scale 1: its horizontal irradiance, linear RGB W/m^2. Renderers
    // make a uniform sky of radiance sky_irradiance / pi; see docs/sun.md.
    glm::dvec3 sky_irradiance{0};
    // Filled by bake.
    std::string renderer_version;
    std::string sky;  // sky image path relative to the bake folder
    // Atlas mode (docs/atlas.md): the scene the atlas is baked with, whose
    // TEXCOORD_1 are the lightmap UVs, relative to the bake folder
    // ("scene_atlas.glb", written by the bake before any frame); and the
    // spec's atlas.texels_per_meter, the density of generated lightmap UVs
    // (0: none given). Both absent from the JSON in other modes.
    std::string atlas_scene;
    double atlas_texels_per_meter = 0;
    // The irradiance probe grid (docs/probes.md), written by plan when the
    // spec asks for probes; absent otherwise. probe_sky: the sky's tile strip
    // at scale 1, filled by bake.
    std::optional<ProbeGrid> probes;
    std::string probe_sky;
    // Screen mode: the features the importer's denoiser is guided by
    // (docs/manifest.md "features", bake_scripts/blender_render.py --features):
    // file names inside the bake folder of ONE normal and ONE albedo image for
    // the whole bake (the camera is static). JSON key "features": {"normal",
    // "albedo"}, absent (both empty) when the bake has none.
    std::string features_normal;
    std::string features_albedo;
    std::vector<ManifestFrame> frames;
};

// Reads and validates a manifest; throws Error naming the file and the key.
Manifest read_manifest(const std::filesystem::path& path);
// Writes atomically (temporary + rename).
void write_manifest(const std::filesystem::path& path, const Manifest& manifest);

// Every file the manifest names, relative to the bake folder, in no
// particular order: the frames' images, the sky, the features, the probe
// strips and the atlas scene.
std::vector<std::string> manifest_files(const Manifest& manifest);

// The bake folder `dir`'s manifest.json and every file `manifest` names there,
// each described for check_output_path() ("one of the bake's files (gi/0003.exr)"):
// what an output must not overwrite.
std::vector<NamedInput> bake_files_as_inputs(const std::filesystem::path& dir,
                                             const Manifest& manifest);

}  // namespace sunlapse
