// The words of `sunlapse render` and `sunlapse view`, parsed (pure: no GL),
// each bad value one Error that names the option and says what is expected.
#pragma once

#include <filesystem>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "sunlapse/lookup_modes.h"

namespace sunlapse {

inline constexpr int kMinutesPerDay = 1440;

// "HH:MM" (00:00 .. 23:59) -> minutes since midnight.
int parse_clock_time(const std::string& text);
// Checks 0 <= minute <= 1439 (fractions allowed); throws Error naming `option`.
double check_minute(double minute, const std::string& option);

struct PixelSize {
    int width = 0, height = 0;
};
// "WxH", each 1..16384.
PixelSize parse_size(const std::string& text);

// "direct,indirect,sky" (any non-empty subset, any order) -> LayerBits.
int parse_terms(const std::string& text);

// --add OBJ.glb@X,Y,Z[,SCALE]: where a dynamic object goes, metres, world axes.
struct AddSpec {
    std::filesystem::path object;
    glm::vec3 position_m{0.0f};
    float scale = 1.0f;
};
AddSpec parse_add(const std::string& text);

// "X,Y,Z" in metres, glTF world axes (--eye, --target); throws Error naming `option`.
glm::vec3 parse_point(const std::string& text, const std::string& option);

// The camera words of `render` (docs/runtime-modes.md). Unset: the named camera's.
struct ViewRequest {
    std::optional<glm::vec3> eye_m;     // --eye: where the camera is
    std::optional<glm::vec3> target_m;  // --target: a point it looks at
    std::optional<double> yaw_deg;      // --yaw: 0 north (-Z), 90 east (+X)
    std::optional<double> pitch_deg;    // --pitch: up positive, -90..90
    std::optional<double> yfov_deg;     // --yfov: vertical field of view, 0 < yfov < 180
    bool empty() const;
};

// The view a request makes from the named camera's: --eye moves it (keeping
// its direction unless aimed), --target or --yaw/--pitch aim it (a missing
// one of yaw and pitch keeps the named camera's), --yfov zooms. Throws Error
// for --target together with --yaw/--pitch, a pitch outside -90..90, a yfov
// outside (0, 180) or a non-finite value. Which views a pack's mode allows is
// check_view_for_mode()'s (lookup_modes.h).
CameraView resolve_view(const ViewRequest& request, const CameraView& named);

// --timelapse FROM:TO:STEP in minutes of the day: FROM <= TO, STEP > 0, at
// most kMaxTimelapseFrames frames (a whole day at 1/60 minute, a second, is
// 86400).
inline constexpr int kMaxTimelapseFrames = 100000;
struct Timelapse {
    double from = 0, to = 0, step = 1;
    std::vector<double> minutes() const;  // from, from + step, ... <= to
};
Timelapse parse_timelapse(const std::string& text);

// OUT.png -> OUT_0007.png: the numbered frames of a time-lapse.
std::filesystem::path timelapse_frame_path(const std::filesystem::path& out, int index);
// The ffmpeg command that turns the first `frames` of those frames into
// OUT.mp4 (H.264, yuv420p, even-sized), writing `video`.
std::vector<std::string> timelapse_video_command(const std::filesystem::path& out,
                                                 const std::filesystem::path& video, int frames,
                                                 int frames_per_second = 24);

}  // namespace sunlapse
