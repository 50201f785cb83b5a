// The bake spec: what to bake (scene, camera, place, date, minutes, image size,
// renderer settings, mode). JSON; docs/spec.md documents every key. Reading is
// strict: an unknown key, a missing key, a wrong type or an impossible value
// is an Error whose one line names the file and the key.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sunlapse/manifest.h"  // Location

namespace sunlapse {

struct BakeSpec {
    std::filesystem::path scene;  // absolute, resolved against the spec's folder
    std::string camera;           // camera node name in the scene
    Location location;
    std::string date;  // YYYY-MM-DD, a real Gregorian date
    int year = 0, month = 0, day = 0;
    int first_minute = 0, last_minute = 0, step_minutes = 0;  // local clock, inclusive
    int width = 0, height = 0;
    std::string renderer;  // blender | povray
    int samples = 0, bounces = 0;
    // "render": {"sky_samples"}: the samples of the bake's ONE sky-only image
    // (docs/spec.md). Absent: default_sky_samples(), and the hash is
    // that of a spec without the key, so bakes planned before it keep theirs.
    std::optional<int> sky_samples;
    std::string mode;  // screen | cubemap | atlas
    // Optional keys for later stages (documented in docs/spec.md).
    std::optional<double> atlas_texels_per_meter;  // "atlas": {"texels_per_meter"}
    std::optional<int> jobs;                       // parallel renderer processes
    // "probes": {"spacing_m"}: bake an irradiance probe grid of about this
    // spacing inside the scene's bounds (docs/probes.md). Absent: no probes.
    std::optional<double> probe_spacing_m;

    // first, first + step, ... up to and including last when it falls on a step.
    std::vector<int> frame_minutes() const;
};

// The sky image's samples when the spec does not say: samples x frames / 8,
// at least samples and at most max(samples, 2048). The sky is rendered once
// per bake but enters every frame of the composite at s(t) with ONE noise
// pattern, so its noise is never averaged away (docs/runtime.md, "Quality
// against Cycles": a 512-sample sky gains 2.2 dB over the demo's 32; "The
// sky's seed": 1152 samples instead of 512 take the demo hours' failing
// pixels against clean Cycles from 0.67 / 0.81 / 0.78 % to 0.54 / 0.62 /
// 0.67 %); an eighth of the frames' samples keeps it a small part of the
// bake, so tiny test days (3-8 frames) render it as before.
constexpr int kDefaultSkySamplesCap = 2048;
int default_sky_samples(int samples, int frame_count);

// A civil date "YYYY-MM-DD" of a year in [1900, 2100] (where the sun's
// accuracy is measured): fills `date` and returns "", or returns what is
// wrong ("no such day: 2023-02-29 (2023-02 has 28 days)").
struct CivilDate {
    int year = 0, month = 0, day = 0;
};
std::string civil_date_problem(const std::string& text, CivilDate& date);

// What keeps `renderer` ("blender" or "povray") from baking the spec: its
// mode, its probes, its bounces or its image size, as the spec key at fault
// and why; nullopt when nothing does. parse_bake_spec() refuses the spec's
// own renderer with it, and `bake --renderer` the one it names.
struct RendererRefusal {
    std::string key, reason;
};
std::optional<RendererRefusal> renderer_refusal(const BakeSpec& spec, const std::string& renderer);

// Reads, validates and resolves a spec file, including that the scene file
// exists and holds the named camera.
BakeSpec read_bake_spec(const std::filesystem::path& spec_path);

// The same from text. `where` prefixes every message (usually the file name);
// spec_dir resolves a relative scene path. With check_scene = false the scene
// file is neither opened nor required to exist.
BakeSpec parse_bake_spec(const std::string& json_text, const std::filesystem::path& spec_dir,
                         const std::string& where, bool check_scene = true);

// The spec as canonical JSON (sorted keys, absolute scene path, no `jobs`,
// which does not change what is rendered).
std::string canonical_spec_json(const BakeSpec& spec);

// Hex digest (FNV-1a 64) of canonical_spec_json: same spec, same hash.
std::string spec_hash(const BakeSpec& spec);

// FNV-1a 64 as 16 hex digits.
std::string fnv1a64_hex(const void* data, std::size_t size);

}  // namespace sunlapse
