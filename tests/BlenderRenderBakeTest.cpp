// bake_scripts/blender_render.py run directly (no `sunlapse bake`) on a
// hand-made manifest for the demo hall: 64x48, 16 samples, four frames (a
// night, a low morning sun from the east, the same sun mirrored into the
// afternoon west, a noon sun), plus the sky. Rendered once for the suite.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "mini_gltf.h"
#include "sunlapse/gltf.h"
#include "sunlapse/image.h"
#include "sunlapse/manifest.h"
#include "sunlapse/sun.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace sunlapse;

namespace {

constexpr int kWidth = 64, kHeight = 48;
constexpr int kNight = 0, kMorning = 1, kAfternoon = 2, kNoon = 3;

struct FrameSun {
    int index;
    int minute;
    double elevation_deg, azimuth_deg;
};
// Morning and afternoon mirror each other about the hall's north-south axis;
// 12 degrees is low enough for the sun to cross the 8 m hall and reach the
// opposite wall.
const FrameSun kSuns[] = {{kNight, 120, -10, 20},
                          {kMorning, 420, 12, 95},
                          {kAfternoon, 1020, 12, 265},
                          {kNoon, 780, 50, 180}};

Manifest hall_manifest() {
    Manifest m;
    m.scene = fs::canonical(test::source_root() / "scenes/hall.glb").string();
    m.camera = "ViewCamera";
    m.mode = "screen";
    m.date = "2024-06-21";
    m.width = kWidth;
    m.height = kHeight;
    m.renderer = "blender";
    m.samples = 16;
    m.bounces = 3;
    m.sky_irradiance = sky_irradiance_at_scale_one_w_m2();
    for (const FrameSun& s : kSuns) {
        ManifestFrame f;
        f.index = s.index;
        f.minute = s.minute;
        f.sun_elevation_deg = s.elevation_deg;
        f.sun_azimuth_deg = s.azimuth_deg;
        f.sun_direction = direction_from_elevation_azimuth(s.elevation_deg, s.azimuth_deg);
        f.sun_irradiance =
            s.elevation_deg > 0 ? direct_normal_irradiance_w_m2(s.elevation_deg) : glm::dvec3(0);
        f.sky_scale = s.elevation_deg > 0 ? sky_scale(s.elevation_deg) : 0;
        m.frames.push_back(f);
    }
    return m;
}

std::string read_text(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

std::string quoted(const fs::path& p) {
    return "'" + p.string() + "'";
}

test::RunResult run_blender_render(const fs::path& manifest, const fs::path& out,
                                   const std::string& extra) {
    const fs::path script = test::source_root() / "bake_scripts/blender_render.py";
    return test::run_command("blender -b --factory-startup -noaudio -P " + quoted(script) +
                             " -- --manifest " + quoted(manifest) + " --out " + quoted(out) + " " +
                             extra);
}

double channel_mean(const Image& image, int c) {
    double sum = 0;
    for (std::size_t i = 0; i < image.pixel_count(); ++i)
        sum += image.pixels[i * image.channels + c];
    return sum / double(image.pixel_count());
}

float luminance_at(const Image& image, int x, int y) {
    return 0.2126f * image.at(x, y, 0) + 0.7152f * image.at(x, y, 1) + 0.0722f * image.at(x, y, 2);
}

// Sunlit pixels of a direct image: radiance well above zero. Direct light is
// exactly 0 in shadow (no bounces), and a sunlit Lambert surface of albedo
// >= 0.25 under ~100 W/m^2 (cos at a 12 degree sun) is > 5; 0.5 W/m^2/sr
// keeps only those.
constexpr float kLitLuminance = 0.5f;

struct LitStats {
    int count = 0;
    double centroid_x = 0;  // 0 = left edge, 1 = right edge
};

LitStats lit_stats(const Image& direct) {
    LitStats s;
    for (int y = 0; y < direct.height; ++y)
        for (int x = 0; x < direct.width; ++x)
            if (luminance_at(direct, x, y) > kLitLuminance) {
                ++s.count;
                s.centroid_x += (x + 0.5) / direct.width;
            }
    if (s.count) s.centroid_x /= s.count;
    return s;
}

// Pixels whose colour is the sunlit red wall's: red far above green. No other
// material in the hall is red (the table's wood has R/G about 2).
int red_wall_lit_pixels(const Image& direct) {
    int n = 0;
    for (int y = 0; y < direct.height; ++y)
        for (int x = 0; x < direct.width; ++x)
            if (luminance_at(direct, x, y) > kLitLuminance &&
                direct.at(x, y, 0) > 6 * direct.at(x, y, 1))
                ++n;
    return n;
}

class BlenderRender : public ::testing::Test {
  protected:
    // CTest runs every test of this file as its own process, possibly several
    // at once; they share one render. The first to take the lock renders, the
    // others find the key (manifest + script + scene) unchanged and reuse it.
    static void SetUpTestSuite() {
        if (!test::have_program("blender")) return;
        const fs::path scratch = fs::current_path() / "scratch";
        fs::create_directories(scratch);
        dir_ = scratch / "BlenderRender";
        const int lock = ::open((scratch / "BlenderRender.lock").c_str(), O_CREAT | O_RDWR, 0644);
        if (lock < 0) return;  // SetUp reports the missing render
        ::flock(lock, LOCK_EX);
        manifest_ = hall_manifest();
        const fs::path script = test::source_root() / "bake_scripts/blender_render.py";
        const fs::path manifest_path = scratch / "BlenderRender.manifest.json";
        write_manifest(manifest_path, manifest_);
        const std::string key =
            read_text(manifest_path) + file_hash(script) + file_hash(manifest_.scene);
        if (read_text(dir_ / "key") == key) {
            result_.output = read_text(dir_ / "log");
            result_.exit_code = std::stoi(read_text(dir_ / "exit_code"));
        } else {
            fs::remove_all(dir_);
            fs::create_directories(dir_);
            fs::copy_file(manifest_path, dir_ / "manifest.json");
            result_ = run_blender_render(dir_ / "manifest.json", dir_,
                                         "--frames 0,1,2,3 --sky --threads 2");
            std::ofstream(dir_ / "log") << result_.output;
            std::ofstream(dir_ / "exit_code") << result_.exit_code;
            std::ofstream(dir_ / "key") << key;
        }
        ::flock(lock, LOCK_UN);
        ::close(lock);
    }
    void SetUp() override {
        if (!test::have_program("blender"))
            GTEST_SKIP() << "blender is not installed (apt-get install blender)";
        ASSERT_EQ(result_.exit_code, 0) << result_.output;
    }
    static Image direct(int index) { return read_image(frame_path("direct", index)); }
    static Image gi(int index) { return read_image(frame_path("gi", index)); }
    static fs::path frame_path(const std::string& kind, int index) {
        char name[16];
        std::snprintf(name, sizeof name, "%04d.exr", index);
        return dir_ / kind / name;
    }

    static inline fs::path dir_;
    static inline Manifest manifest_;
    static inline test::RunResult result_;
};

TEST_F(BlenderRender, EveryImageIsPresentFiniteAndTheRightSize) {
    std::vector<fs::path> files = {dir_ / "sky.exr"};
    for (const FrameSun& s : kSuns) {
        files.push_back(frame_path("direct", s.index));
        files.push_back(frame_path("gi", s.index));
    }
    for (const fs::path& file : files) {
        SCOPED_TRACE(file.string());
        ASSERT_TRUE(fs::exists(file));
        const Image image = read_image(file);
        EXPECT_EQ(image.width, kWidth);
        EXPECT_EQ(image.height, kHeight);
        EXPECT_GE(image.channels, 3);
        EXPECT_TRUE(std::all_of(image.pixels.begin(), image.pixels.end(),
                                [](float v) { return std::isfinite(v); }));
    }
    // Temporaries are renamed into place, none is left behind.
    for (const char* sub : {"direct", "gi"})
        for (const auto& entry : fs::directory_iterator(dir_ / sub))
            EXPECT_EQ(entry.path().filename().string().rfind(".tmp", 0), std::string::npos)
                << entry.path();
}

TEST_F(BlenderRender, PrintsOneDoneLinePerFrame) {
    for (const FrameSun& s : kSuns)
        EXPECT_NE(
            result_.output.find("sunlapse: done frame " + std::to_string(s.index) + " direct+gi "),
            std::string::npos)
            << result_.output;
    EXPECT_NE(result_.output.find("sunlapse: done sky "), std::string::npos);
}

TEST_F(BlenderRender, GiHoldsTheDirectLightAndMore) {
    for (int index : {kMorning, kAfternoon, kNoon}) {
        SCOPED_TRACE("frame " + std::to_string(index));
        const Image d = direct(index), g = gi(index);
        for (int c = 0; c < 3; ++c) {
            // In a closed hall with walls of albedo 0.35-0.8, three bounces add
            // far more than 5% to the direct light; 5% catches bounces that were
            // silently off while allowing for any scene change.
            EXPECT_GT(channel_mean(g, c), 1.05 * channel_mean(d, c)) << "channel " << c;
        }
        // Both come from the same samples of one render, so GI - direct (the
        // indirect light) is non-negative in every pixel, not just on average;
        // 1e-4 of the brightest pixel allows float rounding in the compositor.
        const float peak = *std::max_element(g.pixels.begin(), g.pixels.end());
        float most_negative = 0;
        for (std::size_t i = 0; i < g.pixels.size(); ++i)
            most_negative = std::min(most_negative, g.pixels[i] - d.pixels[i]);
        EXPECT_GE(most_negative, -1e-4f * peak);
    }
}

TEST_F(BlenderRender, NightFrameIsBlack) {
    for (const Image& image : {direct(kNight), gi(kNight)})
        EXPECT_TRUE(std::all_of(image.pixels.begin(), image.pixels.end(),
                                [](float v) { return v == 0.0f; }));
    // ...and written without starting a render.
    EXPECT_NE(result_.output.find("sunlapse: done frame 0 direct+gi 0.0"), std::string::npos)
        << result_.output;
}

TEST_F(BlenderRender, SkySeenThroughTheWindowsHasTheManifestRadiance) {
    const Image sky = read_image(dir_ / "sky.exr");
    // The camera looks through the south windows at the uniform sky, whose
    // radiance is sky_irradiance / pi; pixels wholly inside a window show it
    // exactly (nothing is between them and the sky), up to float rounding: 0.5%.
    for (int c = 0; c < 3; ++c) {
        float peak = 0;
        for (int y = 0; y < sky.height; ++y)
            for (int x = 0; x < sky.width; ++x) peak = std::max(peak, sky.at(x, y, c));
        EXPECT_NEAR(peak, manifest_.sky_irradiance[c] / M_PI,
                    0.005 * manifest_.sky_irradiance[c] / M_PI)
            << "channel " << c;
        EXPECT_GT(channel_mean(sky, c), 0.0);
    }
}

TEST_F(BlenderRender, SunlitFloorHasLambertRadiance) {
    // Cycles' sun strength is irradiance: a sunlit Lambert floor of albedo rho
    // under a sun at elevation e shows radiance rho * E * sin(e) / pi. Floor
    // pixels are told apart by their colour ratio (the floor's R/G differs
    // from the stone's and plaster's by >10%). Direct light has no noise
    // inside a lit area, so fully lit floor pixels show exactly that value;
    // pixels on a shadow edge keep the ratio but are darker (k of 16 samples
    // see the sun), and none may be brighter.
    const GltfScene scene = load_gltf(manifest_.scene, true);
    const auto floor = std::find_if(scene.materials.begin(), scene.materials.end(),
                                    [](const GltfMaterial& m) { return m.name == "Floor"; });
    ASSERT_NE(floor, scene.materials.end());
    for (int index : {kMorning, kNoon}) {
        SCOPED_TRACE("frame " + std::to_string(index));
        const ManifestFrame& frame = manifest_.frames[std::size_t(index)];
        const double sin_e = std::sin(frame.sun_elevation_deg * M_PI / 180);
        glm::dvec3 expected;
        for (int c = 0; c < 3; ++c)
            expected[c] = floor->base_color[c] * frame.sun_irradiance[c] * sin_e / M_PI;
        const double expected_ratio = expected.r / expected.g;
        // 1.5%: float rounding of the colours and the 0.53 degree sun disc's
        // spread of cosines are far below it; a wrong cosine (sin(e) vs
        // cos(e)), a missing 1/pi or a Principled diffuse would be far above.
        const double tolerance = 0.015 * expected.r;
        const Image d = direct(index);
        int fully_lit = 0, too_bright = 0;
        for (int y = 0; y < d.height; ++y)
            for (int x = 0; x < d.width; ++x) {
                const float r = d.at(x, y, 0), g = d.at(x, y, 1);
                if (g <= 0.1f || std::abs(r / g - expected_ratio) > 0.01 * expected_ratio) continue;
                if (std::abs(r - expected.r) <= tolerance) ++fully_lit;
                if (r > expected.r + tolerance) ++too_bright;
            }
        // The morning patches near the camera cover hundreds of pixels, the
        // noon patches at the far end a few dozen; 5 is well inside both.
        EXPECT_GE(fully_lit, 5) << "expected floor radiance " << expected.r;
        EXPECT_EQ(too_bright, 0) << "expected floor radiance " << expected.r;
    }
}

TEST_F(BlenderRender, SunlitPatchMovesFromWestToEastOverTheDay) {
    // The camera stands at the north end looking south: image right is west.
    // The morning sun (east) shines in through the east windows onto the
    // floor west of them and onto the red west wall; the afternoon sun does the
    // mirror image. So the lit pixels sit right of centre in the morning and
    // left of it in the afternoon, and only the morning lights the red wall.
    const LitStats morning = lit_stats(direct(kMorning));
    const LitStats afternoon = lit_stats(direct(kAfternoon));
    const int red_morning = red_wall_lit_pixels(direct(kMorning));
    std::printf("lit pixels: morning %d (red wall %d), afternoon %d\n", morning.count, red_morning,
                afternoon.count);
    // Measured 733 and 742 lit pixels of 3072, 131 on the red wall
    // (2026-12-14). 20 and 10 below only say a patch is there at all (a black
    // or misplaced render has none); the centroids carry the test.
    ASSERT_GT(morning.count, 20);
    ASSERT_GT(afternoon.count, 20);
    // The hall is mirror-symmetric but for the red wall, so the two centroids
    // mirror about 0.5 (measured: 0.67 and 0.32). Any wrong axis or sign flips
    // the order; 0.15 of the image width also catches a sun that barely moves.
    EXPECT_GT(morning.centroid_x, afternoon.centroid_x + 0.15)
        << "morning " << morning.centroid_x << ", afternoon " << afternoon.centroid_x;
    EXPECT_GT(red_morning, 10);
    EXPECT_EQ(red_wall_lit_pixels(direct(kAfternoon)), 0);
}

// Bad input: one clear line naming what is wrong, a non-zero exit.
class BlenderRenderBadInput : public ::testing::Test {
  protected:
    void SetUp() override {
        if (!test::have_program("blender"))
            GTEST_SKIP() << "blender is not installed (apt-get install blender)";
        dir_ = test::scratch_dir();
    }
    test::RunResult run_with(const Manifest& m, const std::string& frames) {
        write_manifest(dir_ / "manifest.json", m);
        return run_blender_render(dir_ / "manifest.json", dir_, "--frames " + frames);
    }
    fs::path dir_;
};

TEST_F(BlenderRenderBadInput, FrameNotInTheManifest) {
    const auto r = run_with(hall_manifest(), "7");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.output.find("blender_render: error: "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("no frame with index 7"), std::string::npos) << r.output;
}

TEST_F(BlenderRenderBadInput, CameraNotInTheScene) {
    Manifest m = hall_manifest();
    m.camera = "NoSuchCamera";
    const auto r = run_with(m, "1");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.output.find("no camera node named 'NoSuchCamera'"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "direct/0001.exr"));
}

TEST_F(BlenderRenderBadInput, MissingKey) {
    std::ofstream(dir_ / "manifest.json") << R"({"scene": "x.glb", "camera": "C", "width": 4})";
    const auto r = run_blender_render(dir_ / "manifest.json", dir_, "--frames 0");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.output.find("missing key 'height'"), std::string::npos) << r.output;
}

TEST_F(BlenderRenderBadInput, SceneFileMissing) {
    Manifest m = hall_manifest();
    m.scene = (dir_ / "absent.glb").string();
    const auto r = run_with(m, "1");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.output.find("absent.glb: cannot read scene"), std::string::npos) << r.output;
}

// Run by hand or by a farm node, the script refuses bad arguments and bad
// manifests in one line each (after Blender's own banner), exit status 1.
TEST_F(BlenderRenderBadInput, EachBadArgumentOrManifestIsOneLine) {
    write_manifest(dir_ / "good.json", hall_manifest());
    nlohmann::json good = nlohmann::json::parse(read_text((dir_ / "good.json").string()));
    const auto with = [&](const std::string& name,
                          const std::function<void(nlohmann::json&)>& edit) {
        nlohmann::json j = good;
        edit(j);
        std::ofstream(dir_ / name) << j.dump();
        return dir_ / name;
    };
    const fs::path frame_not_object = with("frame.json", [](auto& j) { j["frames"][0] = 7; });
    const fs::path short_sky = with("sky.json", [](auto& j) { j["sky_irradiance"] = {1, 2}; });
    std::ofstream(dir_ / "list.json") << "[]";
    const std::string good_path = (dir_ / "good.json").string();
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"--manifest " + good_path + " --frames 1,x",
         "--frames: expected comma-separated frame indices, got '1,x'"},
        {"--manifest " + good_path, "nothing to render: give --frames and/or --sky"},
        {"--manifest " + good_path + " --frames 1 --threads -1", "--threads: must be >= 0, got -1"},
        {"--manifest " + frame_not_object.string() + " --frames 1",
         frame_not_object.string() + ": frames[0]: expected an object"},
        {"--manifest " + short_sky.string() + " --sky",
         short_sky.string() + ": key 'sky_irradiance' must be an array of 3 numbers"},
        {"--manifest " + (dir_ / "list.json").string() + " --sky",
         (dir_ / "list.json").string() + ": expected a JSON object"},
        {"--manifest " + good_path + " --prepare-atlas",
         good_path + ": --prepare-atlas: the manifest's mode is not atlas"},
    };
    const fs::path script = test::source_root() / "bake_scripts/blender_render.py";
    for (const auto& [args, message] : cases) {
        SCOPED_TRACE(args);
        const auto r =
            test::run_command("blender -b --factory-startup -noaudio -P " + quoted(script) +
                              " -- " + args + " --out " + quoted(dir_ / "out"));
        EXPECT_NE(r.exit_code, 0) << r.output;
        EXPECT_NE(r.output.find("blender_render: error: " + message + "\n"), std::string::npos)
            << r.output;
        EXPECT_EQ(r.output.find("Traceback"), std::string::npos) << r.output;
    }
}

// A scene the importer cannot read is named in the script's one error line
// (docs/bake-blender.md), which is all `sunlapse bake` quotes; before, the
// line was the importer's "RuntimeError: Error: Bad GLB: ..." alone.
TEST_F(BlenderRenderBadInput, TruncatedSceneIsNamed) {
    const std::string hall = read_text((test::source_root() / "scenes/hall.glb").string());
    std::ofstream(dir_ / "torn.glb", std::ios::binary) << hall.substr(0, hall.size() / 2);
    Manifest m = hall_manifest();
    m.scene = (dir_ / "torn.glb").string();
    const auto r = run_with(m, "1");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.output.find("blender_render: error: " + (dir_ / "torn.glb").string() +
                            ": the glTF importer failed: "),
              std::string::npos)
        << r.output;
}

}  // namespace

namespace {

// This machine's name as the bake scripts write it into their temporaries
// (bake_scripts/temporaries.py: `.tmp-HOST-PID-...`).
std::string scripts_host_name() {
    const auto r =
        test::run_command("python3 -c \"import sys; sys.path.insert(0, '" +
                          (test::source_root() / "bake_scripts").string() +
                          "'); import temporaries; print(temporaries.owner().rsplit('-', 1)[0])\"");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return r.output.substr(0, r.output.find('\n'));
}

// The owner tags themselves, in plain Python: a host name may hold hyphens
// and digits, and only this machine's dead processes are stale.
TEST(BlenderRenderTemporaries, OwnerTagsNameTheMachineAndTheProcess) {
    const std::string host = scripts_host_name();
    ASSERT_FALSE(host.empty());
    const std::string check =
        "import os, sys; sys.path.insert(0, '" + (test::source_root() / "bake_scripts").string() +
        "'); import temporaries as t; "
        "print(t.parse_owner('node-12-345'), t.parse_owner('345'), t.parse_owner('a/b-1'), "
        "t.parse_owner(t.owner()) == ('" +
        host +
        "', os.getpid()), "
        "t.is_stale('" +
        host + "-99999999'), t.is_stale('" + host +
        "-%d' % os.getpid()), "
        "t.is_stale('othermachine-99999999'), t.is_stale('notapid'))";
    const auto r = test::run_command("python3 -c \"" + check + "\" 2>&1");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.output, "('node-12', 345) None None True True False False False\n");
}

TEST(BlenderRenderTemporaries, LeftoversOfDeadRendersAreRemovedLiveOnesKept) {
    if (!test::have_program("blender"))
        GTEST_SKIP() << "blender is not installed (apt-get install blender)";
    const fs::path dir = test::scratch_dir();
    fs::create_directories(dir / "direct");
    fs::create_directories(dir / "gi");
    // A pid far above Linux's pid_max (4194304) belongs to no process: a
    // render killed mid-frame. This test's own pid is alive: a render still
    // running in parallel, whose files must stay. So must another machine's
    // on a shared farm folder, whose process this machine cannot see, and an
    // older script's PID-only names, which `sunlapse bake` removes once the
    // bake is complete (BakeRunnerTest, LeftoverTemporaries).
    const std::string host = scripts_host_name();
    const std::string live = std::to_string(::getpid());
    const std::vector<fs::path> dead = {dir / ("direct/.tmp-" + host + "-99999999-direct-0001.exr"),
                                        dir / ("gi/.tmp-" + host + "-99999999-gi-0001.exr"),
                                        dir / ("direct/.tmp-" + host + "-99999999-black.exr")};
    const std::vector<fs::path> kept = {
        dir / ("direct/.tmp-" + host + "-" + live + "-direct-0001.exr"),
        dir / "direct/.tmp-othermachine-99999999-direct-0001.exr",
        dir / "direct/.tmp-99999999-direct-0001.exr", dir / "direct/.tmp-notapid-direct-0001.exr",
        dir / "gi/unrelated.txt"};
    for (const auto& p : dead) std::ofstream(p) << "partial";
    for (const auto& p : kept) std::ofstream(p) << "partial";
    write_manifest(dir / "manifest.json", hall_manifest());
    const auto r = run_blender_render(dir / "manifest.json", dir, "--frames 0");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    for (const auto& p : dead) EXPECT_FALSE(fs::exists(p)) << p;
    for (const auto& p : kept) EXPECT_TRUE(fs::exists(p)) << p;
}

// The sky's Cycles seed (blender_render.sky_seed) is no frame's and never 0,
// blender_reference.py's default: a clean reference with seed 0 would share
// the sky's noise pattern and flatter the comparison (docs/runtime.md,
// "The sky's seed"). Checked in Blender's own Python, for the bake seeds a
// farm or a test uses (0-3) and every frame a day can have (1440).
TEST(BlenderRenderSeeds, TheSkysSeedIsNoFramesAndNotTheReferencesDefault) {
    if (!test::have_program("blender"))
        GTEST_SKIP() << "blender is not installed (apt-get install blender)";
    const std::string check =
        "import sys; sys.path.insert(0, '" + (test::source_root() / "bake_scripts").string() +
        "'); import blender_render as r; "
        "frames = {s for b in range(4) for i in range(1440) for s in r.frame_seeds(i, b)}; "
        "skies = [r.sky_seed(b) for b in range(4)]; "
        "bad = [s for s in skies if s == 0 or s in frames]; "
        "print('sky seeds', skies, 'clash' if bad or len(set(skies)) < 4 else 'apart')";
    const auto r = test::run_command(
        "blender -b --factory-startup -noaudio --python-exit-code 1 --python-expr \"" + check +
        "\" 2>&1");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("apart"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("clash"), std::string::npos) << r.output;
}

// glTF multiplies COLOR_0 into the base colour; the runtime's direct light,
// POV-Ray and the atlas's irradiance x albedo use the base colour alone, so
// the bake must too (docs/materials.md). A floor of albedo (0.8, 0.6, 0.4)
// carrying a COLOR_0 of 0.25, under a sun straight up with irradiance pi:
// its direct radiance is the albedo, where Blender's importer, left alone,
// made it a quarter of that.
TEST(BlenderRenderVertexColours, AreNotPartOfTheAlbedo) {
    if (!test::have_program("blender"))
        GTEST_SKIP() << "blender is not installed (apt-get install blender)";
    const fs::path dir = test::scratch_dir();
    std::vector<test::AtlasQuad> floor = {test::atlas_test_quads()[0]};
    floor[0].vertex_color = glm::vec3(0.25f);
    test::write_atlas_gltf(dir / "floor.gltf", floor, "Top", {0, 3, 0.01f}, {0, 0, 0});
    Manifest m = hall_manifest();
    m.scene = (dir / "floor.gltf").string();
    m.camera = "Top";
    m.bounces = 0;
    m.sky_irradiance = glm::dvec3(0);
    m.frames.resize(1);
    m.frames[0].sun_elevation_deg = 90;
    m.frames[0].sun_direction = glm::dvec3(0, 1, 0);
    m.frames[0].sun_irradiance = glm::dvec3(M_PI);
    write_manifest(dir / "manifest.json", m);
    const auto r = run_blender_render(dir / "manifest.json", dir, "--frames 0");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Image direct = read_image(dir / "direct/0000.exr");
    const glm::vec3 albedo = floor[0].albedo;
    // 1%: a flat floor under one parallel sun has no shadow and no edge in
    // view; what is left is Cycles' sampling of the sun's disc. A vertex
    // colour kept in the albedo would be 75 % off.
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(channel_mean(direct, c), albedo[c], 0.01 * albedo[c]) << "channel " << c;
}

}  // namespace
