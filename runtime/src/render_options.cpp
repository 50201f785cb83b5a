#include "sunlapse/render_options.h"

#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <sstream>

#include "sunlapse/error.h"
#include "sunlapse/uniforms.h"

namespace sunlapse {
namespace {

// A whole-string decimal number (parse_decimal()); false for anything else.
bool parse_float(const std::string& text, double& value) {
    const std::optional<double> parsed = parse_decimal(text);
    if (parsed) value = *parsed;
    return parsed.has_value();
}

std::vector<std::string> split(const std::string& text, char separator) {
    std::vector<std::string> parts;
    std::string part;
    std::istringstream in(text);
    while (std::getline(in, part, separator)) parts.push_back(part);
    if (!text.empty() && text.back() == separator) parts.push_back("");
    return parts;
}

// The numbers of --add, --eye and --target: the scene is drawn in float (1e39
// is no float at all), and a kilometre scene is already large. The first
// three are metres; --add's fourth is its scale.
void check_within_scene(const std::string& named, const std::vector<std::string>& parts,
                        const double* values) {
    constexpr double kLargest = 1e6;
    for (std::size_t i = 0; i < parts.size(); ++i)
        if (std::abs(values[i]) > kLargest)
            throw Error(named + ": '" + parts[i] + "' is beyond " + format_number(kLargest) +
                        (i < 3 ? " metres" : ""));
}

}  // namespace

int parse_clock_time(const std::string& text) {
    // Digits only, one or two for the hour and two for the minute: sscanf
    // alone would take " 9:05", "+9:05" or "12: 5".
    const auto colon = text.find(':');
    const auto digits = [&](std::size_t from, std::size_t to) {
        if (from >= to) return false;
        for (std::size_t i = from; i < to; ++i)
            if (text[i] < '0' || text[i] > '9') return false;
        return true;
    };
    const bool shaped = colon != std::string::npos && colon <= 2 && text.size() == colon + 3 &&
                        digits(0, colon) && digits(colon + 1, text.size());
    const int h = shaped ? std::stoi(text.substr(0, colon)) : -1;
    const int m = shaped ? std::stoi(text.substr(colon + 1)) : -1;
    if (!shaped || h > 23 || m > 59)
        throw Error("--time '" + text + "': expected HH:MM between 00:00 and 23:59");
    return h * 60 + m;
}

double check_minute(double minute, const std::string& option) {
    if (!(minute >= 0.0 && minute <= kMinutesPerDay - 1)) {
        std::ostringstream s;
        s << option << " " << minute << " is outside the day: expected 0 to " << kMinutesPerDay - 1
          << " (minutes since midnight)";
        throw Error(s.str());
    }
    return minute;
}

PixelSize parse_size(const std::string& text) {
    PixelSize s;
    char tail = 0;
    if (std::sscanf(text.c_str(), "%dx%d%c", &s.width, &s.height, &tail) != 2 || s.width < 1 ||
        s.height < 1 || s.width > 16384 || s.height > 16384)
        throw Error("--size '" + text + "': expected WxH, each between 1 and 16384");
    return s;
}

int parse_terms(const std::string& text) {
    int bits = 0;
    for (const std::string& word : split(text, ',')) {
        if (word == "direct")
            bits |= kLayerDirect;
        else if (word == "indirect")
            bits |= kLayerIndirect;
        else if (word == "sky")
            bits |= kLayerSky;
        else
            throw Error("--only '" + text + "': '" + word +
                        "' is not a term; expected a comma list of direct, indirect, sky");
    }
    if (bits == 0) throw Error("--only is empty; expected a comma list of direct, indirect, sky");
    return bits;
}

AddSpec parse_add(const std::string& text) {
    const std::string expected = "; expected OBJ.glb@X,Y,Z or OBJ.glb@X,Y,Z,SCALE (metres)";
    const auto at = text.rfind('@');
    if (at == std::string::npos || at == 0)
        throw Error("--add '" + text + "': no object before '@'" + expected);
    AddSpec spec;
    spec.object = text.substr(0, at);
    const std::vector<std::string> numbers = split(text.substr(at + 1), ',');
    if (numbers.size() != 3 && numbers.size() != 4)
        throw Error("--add '" + text + "': " + std::to_string(numbers.size()) +
                    " numbers after '@'" + expected);
    double v[4] = {0, 0, 0, 1};
    for (std::size_t i = 0; i < numbers.size(); ++i)
        if (!parse_float(numbers[i], v[i]))
            throw Error("--add '" + text + "': '" + numbers[i] + "' is not a number" + expected);
    // Positive as a float too: 1e-300 is a double above 0 and a float of 0.
    if (!(v[3] > 0) || !(float(v[3]) > 0))
        throw Error("--add '" + text + "': the scale must be positive");
    check_within_scene("--add '" + text + "'", numbers, v);
    spec.position_m = glm::vec3(float(v[0]), float(v[1]), float(v[2]));
    spec.scale = float(v[3]);
    return spec;
}

std::vector<double> Timelapse::minutes() const {
    std::vector<double> out;
    for (long i = 0;; ++i) {
        const double m = from + double(i) * step;
        if (m > to + 1e-9) break;
        out.push_back(m);
    }
    return out;
}

Timelapse parse_timelapse(const std::string& text) {
    const std::string expected =
        "; expected FROM:TO:STEP in minutes since midnight, e.g. 360:1200:10";
    const std::vector<std::string> parts = split(text, ':');
    Timelapse t;
    if (parts.size() != 3 || !parse_float(parts[0], t.from) || !parse_float(parts[1], t.to) ||
        !parse_float(parts[2], t.step))
        throw Error("--timelapse '" + text + "'" + expected);
    check_minute(t.from, "--timelapse FROM");
    check_minute(t.to, "--timelapse TO");
    if (t.to < t.from) throw Error("--timelapse '" + text + "': TO is before FROM" + expected);
    if (!(t.step > 0)) throw Error("--timelapse '" + text + "': STEP must be positive" + expected);
    // A step so small that FROM + i STEP stops moving never ends, and one a
    // little larger asks for millions of frames: both are refused by count.
    const double frames = std::floor((t.to - t.from) / t.step + 1e-9) + 1;
    if (frames > kMaxTimelapseFrames)
        throw Error("--timelapse '" + text + "': " + format_number(frames) + " frames, more than " +
                    std::to_string(kMaxTimelapseFrames) + "; STEP must be at least " +
                    format_number((t.to - t.from) / (kMaxTimelapseFrames - 1)) + " minutes");
    return t;
}

std::filesystem::path timelapse_frame_path(const std::filesystem::path& out, int index) {
    char number[16];
    std::snprintf(number, sizeof number, "_%04d", index);
    return out.parent_path() / (out.stem().string() + number + out.extension().string());
}

std::vector<std::string> timelapse_video_command(const std::filesystem::path& out,
                                                 const std::filesystem::path& video, int frames,
                                                 int frames_per_second) {
    const std::filesystem::path pattern =
        out.parent_path() / (out.stem().string() + "_%04d" + out.extension().string());
    // H.264 in yuv420p needs even sizes; pad by at most one pixel. Only this
    // run's frames: an earlier, longer time-lapse into the same folder leaves
    // higher numbers that the pattern would read too.
    return {"ffmpeg",      "-y",
            "-loglevel",   "error",
            "-framerate",  std::to_string(frames_per_second),
            "-i",          pattern.string(),
            "-frames:v",   std::to_string(frames),
            "-vf",         "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            "-c:v",        "libx264",
            "-pix_fmt",    "yuv420p",
            video.string()};
}

glm::vec3 parse_point(const std::string& text, const std::string& option) {
    const std::vector<std::string> parts = split(text, ',');
    double v[3] = {0, 0, 0};
    if (parts.size() != 3 || !parse_float(parts[0], v[0]) || !parse_float(parts[1], v[1]) ||
        !parse_float(parts[2], v[2]))
        throw Error(option + " '" + text + "': expected X,Y,Z (three numbers, metres, glTF axes)");
    check_within_scene(option + " '" + text + "'", parts, v);
    return glm::vec3(float(v[0]), float(v[1]), float(v[2]));
}

bool ViewRequest::empty() const {
    return !eye_m && !target_m && !yaw_deg && !pitch_deg && !yfov_deg;
}

CameraView resolve_view(const ViewRequest& r, const CameraView& named) {
    if (r.target_m && (r.yaw_deg || r.pitch_deg))
        throw Error("give --target or --yaw/--pitch to aim the camera, not both");
    for (const auto& [value, option] :
         {std::pair{r.yaw_deg, "--yaw"}, {r.pitch_deg, "--pitch"}, {r.yfov_deg, "--yfov"}})
        if (value && !std::isfinite(*value)) throw Error(std::string(option) + " is not a number");
    if (r.pitch_deg && !(*r.pitch_deg >= -90.0 && *r.pitch_deg <= 90.0)) {
        std::ostringstream s;
        s << "--pitch " << *r.pitch_deg << ": expected -90 to 90 degrees (up positive)";
        throw Error(s.str());
    }
    if (r.yfov_deg && !(*r.yfov_deg > 0.0 && *r.yfov_deg < 180.0)) {
        std::ostringstream s;
        s << "--yfov " << *r.yfov_deg << ": expected more than 0 and less than 180 degrees";
        throw Error(s.str());
    }
    CameraView v = named;
    const glm::vec3 direction = glm::normalize(named.target_m - named.eye_m);
    if (r.eye_m) v.eye_m = *r.eye_m;
    v.target_m = v.eye_m + direction;
    if (r.target_m) {
        if (glm::length(*r.target_m - v.eye_m) < 1e-6f)
            throw Error("--target is the eye: there is no direction to look in");
        v.target_m = *r.target_m;
    }
    if (r.yaw_deg || r.pitch_deg) {
        const glm::vec2 yaw_pitch = yaw_pitch_of_direction(direction);
        v.target_m = v.eye_m + glm::vec3(yaw_pitch_direction(r.yaw_deg.value_or(yaw_pitch.x),
                                                             r.pitch_deg.value_or(yaw_pitch.y)));
    }
    if (r.yfov_deg) v.yfov_deg = float(*r.yfov_deg);
    return v;
}

}  // namespace sunlapse
