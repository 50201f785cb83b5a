// bench/transport_proxy.py, the one-bounce stand-in for a bake's indirect
// light that bench/adaptive_rules.py reads (docs/adaptive.md, "Stand-ins that
// see the transport, tried"): run for real in Blender on a planned day of the
// demo hall, at a coarse grid, it gives every sunlit frame light and the
// night none; each bad manifest it refuses is named in one line.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bake_fixture.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using namespace sunlapse::test;

// Debian's interpreter, which has numpy (python3-numpy); a `python3` earlier
// on PATH (pyenv, a venv) need not.
constexpr const char* kPython = "/usr/bin/python3";

std::string proxy_command(const fs::path& manifest, const fs::path& out) {
    return "blender -b --factory-startup -noaudio -P " +
           quoted(source_root() / "bench" / "transport_proxy.py") + " -- " + quoted(manifest) +
           " " + quoted(out) + " --samples 300 --width 8 --height 6";
}

// The day planned, not rendered: 00:00 to 20:00 every 150 minutes, the first
// two frames before sunrise (04:38 on June 21 at Koldinghus).
fs::path planned_day(const fs::path& dir) {
    TinySpec spec;
    spec.first_minute = 0;
    spec.last_minute = 1200;
    spec.step_minutes = 150;  // 9 frames
    const RunResult planned =
        run_cli("plan " + quoted(write_tiny_spec(dir, spec)) + " -o " + quoted(dir / "plan"));
    EXPECT_EQ(planned.exit_code, 0) << planned.output;
    return dir / "plan" / "manifest.json";
}

TEST(TransportProxy, EverySunlitFrameHasLightAndTheNightNone) {
    if (!have_program("blender")) GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
    const fs::path dir = scratch_dir();
    const fs::path manifest = planned_day(dir);
    const fs::path out = dir / "proxy.npz";
    const RunResult ran = run_command(proxy_command(manifest, out));
    ASSERT_EQ(ran.exit_code, 0) << ran.output;
    EXPECT_NE(ran.output.find("transport_proxy: 9 frames"), std::string::npos) << ran.output;

    // Per frame: its minute, then the view's summed one-bounce and direct
    // light, and whether every value is finite.
    const RunResult read = run_command(
        std::string(kPython) + " -c \"import numpy; d = numpy.load('" + out.string() +
        "'); print(*d['indirect'].shape); "
        "[print(m, i.sum(), x.sum(), int(numpy.isfinite(i).all() and numpy.isfinite(x).all())) "
        "for m, i, x in zip(d['minute'], d['indirect'], d['direct'])]\"");
    ASSERT_EQ(read.exit_code, 0) << read.output;
    std::istringstream lines(read.output);
    int frames = 0, height = 0, width = 0, channels = 0;
    lines >> frames >> height >> width >> channels;
    EXPECT_EQ(frames, 9);
    EXPECT_EQ(height, 6);
    EXPECT_EQ(width, 8);
    EXPECT_EQ(channels, 3);
    const auto planned = nlohmann::json::parse(read_text(manifest));
    double direct_in_all = 0;
    for (int f = 0; f < frames; ++f) {
        int minute = 0, finite = 0;
        double indirect = 0, direct = 0;
        lines >> minute >> indirect >> direct >> finite;
        SCOPED_TRACE("frame " + std::to_string(f) + " at minute " + std::to_string(minute));
        const auto& frame = planned["frames"][std::size_t(f)];
        EXPECT_EQ(minute, frame["minute"].get<int>());
        EXPECT_EQ(finite, 1);
        const bool sun_up = frame["sun_elevation_deg"].get<double>() > 0;
        if (sun_up) {
            // The sun's light reaches the view by one bounce at every sunlit
            // minute: it lights the floor or the walls somewhere in the hall.
            EXPECT_GT(indirect, 0);
        } else {
            EXPECT_EQ(indirect, 0);
            EXPECT_EQ(direct, 0);
        }
        direct_in_all += direct;
    }
    // Sun patches on the floor, seen directly, at some minute of the day.
    EXPECT_GT(direct_in_all, 0);
}

TEST(TransportProxy, ABadManifestIsNamedInOneLine) {
    if (!have_program("blender")) GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
    const fs::path dir = scratch_dir();
    const auto good = nlohmann::json::parse(read_text(planned_day(dir)));
    const auto write = [&](const std::string& name, const std::string& text) {
        std::ofstream(dir / name) << text;
        return dir / name;
    };
    nlohmann::json no_camera = good;
    no_camera.erase("camera");
    nlohmann::json no_sun = good;
    no_sun["frames"][3].erase("sun_direction");
    // Each with what follows "transport_proxy: error: MANIFEST: " in its line
    // (blender_render.py's reader's words).
    const std::vector<std::pair<fs::path, std::string>> cases = {
        {write("broken.json", "{\"frames\": ["), "not JSON"},
        {write("no_camera.json", no_camera.dump()), "missing key 'camera'"},
        {write("no_sun.json", no_sun.dump()), "frame 3: missing key 'sun_direction'"},
        {dir / "absent.json", "cannot read: No such file or directory"},
    };
    for (const auto& [manifest, message] : cases) {
        SCOPED_TRACE(manifest.filename().string());
        const RunResult ran = run_command(proxy_command(manifest, dir / "out.npz"));
        EXPECT_NE(ran.exit_code, 0) << ran.output;
        EXPECT_NE(ran.output.find("transport_proxy: error: " + manifest.string() + ": " + message),
                  std::string::npos)
            << ran.output;
        EXPECT_EQ(ran.output.find("Traceback"), std::string::npos) << ran.output;
        EXPECT_FALSE(fs::exists(dir / "out.npz"));
    }
}

}  // namespace
}  // namespace sunlapse
