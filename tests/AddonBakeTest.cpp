// bake_scripts/sunlapse_addon.py registered in background Blender (through
// tests/data/addon_driver.py): "Write spec" must write a spec that sunlapse
// itself accepts, beside a .glb of the open scene; "Bake" must run the
// sunlapse binary with that spec and follow its progress lines.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "sunlapse/image.h"
#include "sunlapse/manifest.h"
#include "sunlapse/spec.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace sunlapse;

namespace {

std::string quoted(const fs::path& p) {
    return "'" + p.string() + "'";
}

std::string read_text(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

class Addon : public ::testing::Test {
  protected:
    void SetUp() override {
        if (!test::have_program("blender"))
            GTEST_SKIP() << "blender is not installed (apt-get install blender)";
        dir_ = test::scratch_dir();
    }
    test::RunResult drive(const std::string& extra) {
        const fs::path driver = test::source_root() / "tests/data/addon_driver.py";
        return test::run_command("blender -b --factory-startup -noaudio -P " + quoted(driver) +
                                 " -- --scene " + quoted(test::source_root() / "scenes/hall.glb") +
                                 " --spec " + quoted(spec_path()) + " --bake-dir " +
                                 quoted(dir_ / "bake") + " " + extra);
    }
    // A stand-in for the sunlapse binary: records its arguments, prints
    // progress the way `sunlapse bake` does when not on a terminal, then
    // exits with `exit_code`.
    fs::path fake_sunlapse(int exit_code) {
        const fs::path fake = dir_ / "fake-sunlapse";
        std::ofstream(fake) << "#!/bin/sh\n"
                            << "echo \"$@\" > '" << (dir_ / "fake-args").string() << "'\n"
                            << "echo 'bake: /bakes/1/5: 0 of 2 frames already done' >&2\n"
                            << "echo 'bake: 1/2, 30 per minute, ETA 2s' >&2\n"
                            << "echo 'bake: 2/2, 30 per minute' >&2\n"
                            << (exit_code ? "echo 'sunlapse: error: frame 1: blender crashed' >&2\n"
                                          : "")
                            << "exit " << exit_code << "\n";
        fs::permissions(fake, fs::perms::owner_all);
        return fake;
    }
    fs::path spec_path() const { return dir_ / "spec" / "day.json"; }
    fs::path dir_;
};

TEST_F(Addon, WriteSpecWritesASpecThatSunlapseReads) {
    const auto r = drive("");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    ASSERT_NE(r.output.find("addon_driver: write_spec FINISHED"), std::string::npos) << r.output;

    // read_bake_spec is strict (unknown, missing, mistyped keys) and checks
    // that the scene exists and holds the camera.
    const BakeSpec spec = read_bake_spec(spec_path());
    EXPECT_EQ(spec.scene, fs::canonical(dir_ / "spec" / "day.glb"));
    EXPECT_EQ(spec.camera, "ViewCamera");
    EXPECT_DOUBLE_EQ(spec.location.latitude_deg, 55.49);
    EXPECT_DOUBLE_EQ(spec.location.longitude_deg, 9.47);
    EXPECT_DOUBLE_EQ(spec.location.utc_offset_hours, 2.0);
    EXPECT_EQ(spec.date, "2024-06-21");
    EXPECT_EQ(spec.first_minute, 720);
    EXPECT_EQ(spec.last_minute, 735);
    EXPECT_EQ(spec.step_minutes, 15);
    EXPECT_EQ(spec.width, 32);
    EXPECT_EQ(spec.height, 24);
    EXPECT_EQ(spec.renderer, "blender");
    EXPECT_EQ(spec.samples, 4);
    EXPECT_EQ(spec.bounces, 2);
    EXPECT_EQ(spec.mode, "screen");

    // ...and `sunlapse plan` makes a day of it: 12:00 and 12:15.
    const auto planned =
        test::run_cli("plan " + quoted(spec_path()) + " -o " + quoted(dir_ / "plan"));
    ASSERT_EQ(planned.exit_code, 0) << planned.output;
    EXPECT_EQ(read_manifest(dir_ / "plan" / "manifest.json").frames.size(), 2u);
}

TEST_F(Addon, WriteSpecRefusesAnImpossibleDate) {
    const auto r = drive("--date 2023-02-29");
    EXPECT_NE(r.output.find("addon_driver: write_spec CANCELLED"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("date: '2023-02-29' is not a real date"), std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(spec_path()));
}

// The JSON chunk of a binary glTF.
nlohmann::json glb_json(const fs::path& path) {
    const std::string bytes = read_text(path);
    if (bytes.size() < 20 || bytes.compare(0, 4, "glTF") != 0) return {};
    std::uint32_t length = 0;
    std::memcpy(&length, bytes.data() + 12, sizeof length);
    return nlohmann::json::parse(bytes.substr(20, length));
}

// glTF's COLOR_0 multiplies the base colour, and Blender's importer would
// have the bake's Cycles renders use it, where the runtime and POV-Ray take
// the base colour alone (docs/materials.md). So the scene the add-on writes
// has no vertex colours, even where the open scene's meshes have them.
TEST_F(Addon, WriteSpecExportsNoVertexColours) {
    const auto r = drive("--vertex-colours");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    ASSERT_NE(r.output.find("addon_driver: write_spec FINISHED"), std::string::npos) << r.output;
    const nlohmann::json gltf = glb_json(dir_ / "spec" / "day.glb");
    ASSERT_TRUE(gltf.contains("meshes")) << "not a .glb with meshes";
    std::size_t primitives = 0;
    for (const auto& mesh : gltf["meshes"])
        for (const auto& primitive : mesh["primitives"]) {
            ++primitives;
            EXPECT_FALSE(primitive["attributes"].contains("COLOR_0"))
                << mesh.value("name", "a mesh") << " has vertex colours";
        }
    EXPECT_GT(primitives, 0u);
}

TEST_F(Addon, BakeRunsTheBinaryAndFollowsItsProgress) {
    const fs::path fake = fake_sunlapse(0);
    const auto r = drive("--bake --binary " + quoted(fake));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("addon_driver: bake FINISHED"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("sunlapse addon: progress 1/2"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("addon_driver: status 'done' progress '2/2'"), std::string::npos)
        << r.output;
    // A folder's name is not progress: the unanchored pattern read 1/5.
    EXPECT_EQ(r.output.find("progress 1/5"), std::string::npos) << r.output;
    EXPECT_EQ(read_text(dir_ / "fake-args"),
              "bake " + spec_path().string() + " -o " + (dir_ / "bake").string() + "\n");
}

// The panel's two switches become bake's options: a user who changed the
// day could not bake it into the same folder (bake refuses a changed spec
// without --force), nor ask for the adaptive bake.
TEST_F(Addon, BakePassesAdaptiveAndReplaceChangedAsBakesOptions) {
    const fs::path fake = fake_sunlapse(0);
    const auto r = drive("--bake --adaptive --replace-changed --binary " + quoted(fake));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("addon_driver: bake FINISHED"), std::string::npos) << r.output;
    EXPECT_EQ(read_text(dir_ / "fake-args"), "bake " + spec_path().string() + " -o " +
                                                 (dir_ / "bake").string() +
                                                 " --adaptive --force\n");
}

TEST_F(Addon, BakeReportsAFailingBinary) {
    const fs::path fake = fake_sunlapse(3);
    const auto r = drive("--bake --binary " + quoted(fake));
    EXPECT_NE(r.output.find("addon_driver: bake CANCELLED"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("sunlapse bake failed with exit status 3"), std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("frame 1: blender crashed"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("addon_driver: status 'failed (3)'"), std::string::npos) << r.output;
}

TEST_F(Addon, BakeNamesAMissingBinary) {
    const auto r = drive("--bake --binary " + quoted(dir_ / "no-such-sunlapse"));
    EXPECT_NE(r.output.find("addon_driver: bake CANCELLED"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("no-such-sunlapse"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("add-on's preferences"), std::string::npos) << r.output;
}

TEST_F(Addon, BakeInTheUserInterfaceShowsProgressWhileItRuns) {
    // With a window, Bake is a modal operator polling the process on a timer;
    // xvfb gives Blender a display (Mesa draws it on the CPU).
    if (!test::have_program("xvfb-run"))
        GTEST_SKIP() << "xvfb-run is not installed (apt-get install xvfb)";
    const fs::path fake = dir_ / "slow-sunlapse";
    std::ofstream(fake) << "#!/bin/sh\n"
                        << "echo 'bake: 1/2, 30 per minute, ETA 2s' >&2\n"
                        << "sleep 2\n"
                        << "echo 'bake: 2/2, 30 per minute' >&2\n";
    fs::permissions(fake, fs::perms::owner_all);
    const fs::path driver = test::source_root() / "tests/data/addon_ui_driver.py";
    const auto r = test::run_command(
        "xvfb-run -a blender --factory-startup -noaudio -P " + quoted(driver) + " -- --spec " +
        quoted(spec_path()) + " --bake-dir " + quoted(dir_ / "bake") + " --binary " + quoted(fake));
    EXPECT_NE(r.output.find("addon_ui_driver: invoke RUNNING_MODAL"), std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("addon_ui_driver: status running 1/2"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("addon_ui_driver: status done 2/2"), std::string::npos) << r.output;
    EXPECT_TRUE(fs::exists(spec_path()));
}

TEST_F(Addon, BakeWithTheRealBinaryRendersTheDay) {
    // Two frames at 32x24, 4 samples: Blender inside sunlapse inside Blender.
    const auto r = drive("--bake --binary " + quoted(SUNLAPSE_CLI));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    ASSERT_NE(r.output.find("addon_driver: bake FINISHED"), std::string::npos) << r.output;
    const Manifest m = read_manifest(dir_ / "bake" / "manifest.json");
    ASSERT_EQ(m.frames.size(), 2u);
    for (const ManifestFrame& f : m.frames) {
        EXPECT_EQ(check_exr(dir_ / "bake" / f.direct, 32, 24), "") << f.direct;
        EXPECT_EQ(check_exr(dir_ / "bake" / f.gi, 32, 24), "") << f.gi;
    }
}

}  // namespace
