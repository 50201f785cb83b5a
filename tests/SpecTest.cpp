// Every bad spec input through the real CLI: a non-zero exit, one line that
// names the key, and no manifest written (an existing one survives).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <utility>
#include <vector>

#include "atlas_scene.h"
#include "bake_fixture.h"  // EXPECT_CONTAINS
#include "mini_gltf.h"
#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/manifest.h"
#include "sunlapse/spec.h"
#include "test_support.h"
#include "tiny_scene.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json good_spec() {
    return json::parse(R"({
      "scene": "room.gltf",
      "camera": "ViewCamera",
      "location": {"latitude": 55.49, "longitude": 9.47, "utc_offset_hours": 2},
      "date": "2024-06-21",
      "minutes": {"first": 240, "last": 1320, "step": 60},
      "image": {"width": 64, "height": 48},
      "render": {"renderer": "blender", "samples": 8, "bounces": 2},
      "mode": "screen"})");
}

struct Folder {
    fs::path dir, spec, out, manifest;
};

Folder prepare(const std::string& spec_text) {
    Folder f;
    f.dir = test::scratch_dir();
    f.spec = f.dir / "spec.json";
    f.out = f.dir / "out";
    f.manifest = f.out / "manifest.json";
    test::write_camera_only_gltf(f.dir / "room.gltf", "ViewCamera");
    std::ofstream(f.spec) << spec_text;
    return f;
}

std::string plan_args(const Folder& f) {
    return "plan '" + f.spec.string() + "' -o '" + f.out.string() + "'";
}

TEST(Spec, GoodSpecPlansAndWritesTheManifest) {
    const Folder f = prepare(good_spec().dump(2));
    const auto r = test::run_cli(plan_args(f));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(fs::exists(f.manifest));
}

// A bad input: change one key (value) or remove it (nullopt), and what the
// one-line message must contain.
struct BadSpec {
    std::string name;
    std::string pointer;  // JSON pointer of the key to change
    std::optional<json> value;
    std::string expected;  // substring of the message, starting with the key
};

std::ostream& operator<<(std::ostream& o, const BadSpec& b) {
    return o << b.name;
}

class SpecRejects : public ::testing::TestWithParam<BadSpec> {};

TEST_P(SpecRejects, NamesTheKeyExitsNonZeroAndWritesNothing) {
    const BadSpec& bad = GetParam();
    json spec = good_spec();
    const json::json_pointer pointer(bad.pointer);
    if (bad.value) {
        spec[pointer] = *bad.value;
    } else {
        spec[pointer.parent_pointer()].erase(pointer.back());
    }
    const Folder f = prepare(spec.dump(2));
    const auto r = test::run_cli(plan_args(f));
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("spec.json: " + bad.expected), std::string::npos) << r.output;
    // One line: the message itself, nothing else.
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(fs::exists(f.out)) << "plan wrote output for a bad spec";
}

INSTANTIATE_TEST_SUITE_P(
    EachBadInput, SpecRejects,
    ::testing::Values(
        BadSpec{"UnknownTopLevelKey", "/colour", json("red"), "colour: unknown key"},
        BadSpec{"UnknownNestedKey", "/location/altitude", json(10),
                "location.altitude: unknown key"},
        BadSpec{"MissingCamera", "/camera", std::nullopt, "camera: missing key"},
        BadSpec{"MissingStep", "/minutes/step", std::nullopt, "minutes.step: missing key"},
        BadSpec{"MissingRender", "/render", std::nullopt, "render: missing key"},
        BadSpec{"WidthIsAString", "/image/width", json("64"), "image.width: must be an integer"},
        // Quoted as written: read as a long long, 2^64 - 1 was -1 and 2^63 negative.
        BadSpec{"WidthBeyondSigned64Bits", "/image/width", json(18446744073709551615ull),
                "image.width: integer out of range, got 18446744073709551615"},
        BadSpec{"StepOf2To63", "/minutes/step", json(9223372036854775808ull),
                "minutes.step: integer out of range, got 9223372036854775808"},
        BadSpec{"StepIsFractional", "/minutes/step", json(2.5), "minutes.step: must be an integer"},
        BadSpec{"LatitudeIsAString", "/location/latitude", json("55"),
                "location.latitude: must be a number"},
        BadSpec{"LocationIsANumber", "/location", json(3), "location: must be an object"},
        BadSpec{"ImpossibleDate", "/date", json("2023-02-29"), "date: no such day: 2023-02-29"},
        BadSpec{"NoSuchMonth", "/date", json("2024-13-01"), "date: no such month"},
        BadSpec{"DateNotIso", "/date", json("21/06/2024"), "date: must be YYYY-MM-DD"},
        BadSpec{"LatitudeAbove90", "/location/latitude", json(90.5),
                "location.latitude: must be in [-90, 90]"},
        // Quoted as written: 6 digits printed these as 90 and 14, in range.
        BadSpec{"LatitudeJustAbove90", "/location/latitude", json(90.0000001),
                "location.latitude: must be in [-90, 90], got 90.0000001"},
        BadSpec{"UtcOffsetJustAbove14", "/location/utc_offset_hours", json(14.0000001),
                "location.utc_offset_hours: must be in [-14, 14], got 14.0000001"},
        // A newline in it split the message over two lines.
        BadSpec{"UnknownKeyWithANewline", "/location/bad\nkey", json(1),
                "location.\"bad\\nkey\": unknown key"},
        // DEL prints as nothing: "View\x7fCamera" read as "ViewCamera".
        BadSpec{"CameraWithADelete", "/camera",
                json("View\x7f"
                     "Camera"),
                "camera: holds a control character (\"View\\u007fCamera\")"},
        BadSpec{"LatitudeBelowMinus90", "/location/latitude", json(-91),
                "location.latitude: must be in [-90, 90]"},
        BadSpec{"LongitudeAbove180", "/location/longitude", json(181),
                "location.longitude: must be in [-180, 180]"},
        BadSpec{"LongitudeBelowMinus180", "/location/longitude", json(-180.5),
                "location.longitude: must be in [-180, 180]"},
        BadSpec{"StepZero", "/minutes/step", json(0), "minutes.step: must be > 0, got 0"},
        BadSpec{"StepNegative", "/minutes/step", json(-5), "minutes.step: must be > 0, got -5"},
        BadSpec{"FirstAfterLast", "/minutes/first", json(1321),
                "minutes.first: must be <= minutes.last (1320), got 1321"},
        BadSpec{"LastIs1440", "/minutes/last", json(1440),
                "minutes.last: must be <= 1439, got 1440"},
        BadSpec{"WidthZero", "/image/width", json(0), "image.width: must be >= 1, got 0"},
        BadSpec{"HeightNegative", "/image/height", json(-48),
                "image.height: must be >= 1, got -48"},
        BadSpec{"WidthAbsurd", "/image/width", json(16385),
                "image.width: must be <= 16384, got 16385"},
        BadSpec{"HeightAbsurd", "/image/height", json(100000), "image.height: must be <= 16384"},
        BadSpec{"UnknownRenderer", "/render/renderer", json("cycles"),
                "render.renderer: must be \"blender\" or \"povray\", got \"cycles\""},
        BadSpec{"UnknownMode", "/mode", json("lightmap"),
                "mode: must be \"screen\", \"cubemap\" or \"atlas\""},
        BadSpec{"SamplesZero", "/render/samples", json(0), "render.samples: must be >= 1"},
        BadSpec{"BouncesNegative", "/render/bounces", json(-1), "render.bounces: must be >= 0"},
        BadSpec{"SkySamplesZero", "/render/sky_samples", json(0),
                "render.sky_samples: must be >= 1, got 0"},
        BadSpec{"SkySamplesFractional", "/render/sky_samples", json(64.5),
                "render.sky_samples: must be an integer"},
        BadSpec{"SkySamplesAString", "/render/sky_samples", json("512"),
                "render.sky_samples: must be an integer"},
        BadSpec{"UtcOffsetAbsurd", "/location/utc_offset_hours", json(15),
                "location.utc_offset_hours: must be in [-14, 14]"},
        BadSpec{"SceneFileMissing", "/scene", json("nowhere.glb"), "scene: no such file"},
        BadSpec{"SceneIsAFolder", "/scene", json("."), "scene: is a folder, not a file"},
        BadSpec{"SmallerThanBlenderRenders", "/image", json({{"width", 3}, {"height", 2}}),
                "image: Blender renders at least 4 x 4 pixels, got 3x2"},
        BadSpec{"CameraNotInScene", "/camera", json("Balcony"),
                "camera: no camera node \"Balcony\""},
        BadSpec{"CameraEmpty", "/camera", json(""), "camera: must not be empty"},
        BadSpec{"CameraANumber", "/camera", json(5),
                "camera: must be a string, got an integer (5)"},
        BadSpec{"SceneEmpty", "/scene", json(""), "scene: must not be empty"},
        BadSpec{"SceneNotARegularFile", "/scene", json("/dev/null"),
                "scene: not a regular file: /dev/null"},
        // Blender cuts a longer node name on import, and the bake would then
        // not find the camera (POV-Ray has no such limit: below).
        BadSpec{"CameraNameLongerThanBlenderKeeps", "/camera", json(std::string(64, 'C')),
                "camera: Blender keeps 63 bytes of a name, and \"" + std::string(64, 'C') +
                    "\" has 64: give the camera node a shorter name"},
        BadSpec{"YearBeforeTheSunsMeasuredRange", "/date", json("1899-06-21"),
                "date: year must be in [1900, 2100], got 1899-06-21"},
        BadSpec{"YearAfterTheSunsMeasuredRange", "/date", json("2101-06-21"),
                "date: year must be in [1900, 2100], got 2101-06-21"},
        BadSpec{"AtlasWithUnknownKey", "/atlas", json({{"texels", 4}}),
                "atlas.texels: unknown key"},
        BadSpec{"AtlasOutsideAtlasMode", "/atlas", json({{"texels_per_meter", 4}}),
                "atlas: only for mode \"atlas\", got mode \"screen\""},
        BadSpec{"SceneWithAControlCharacter", "/scene", json(std::string("room.gltf\0x", 11)),
                "scene: holds a control character (\"room.gltf\\u0000x\")"},
        BadSpec{"DateWithANewline", "/date", json("2024-06-21\n"),
                "date: holds a control character"},
        BadSpec{"JobsZero", "/jobs", json(0), "jobs: must be >= 1"},
        // The good spec's image is 64x48: a cubemap of it has no square faces.
        BadSpec{"CubemapFaceNotSquare", "/mode", json("cubemap"),
                "image: mode \"cubemap\" needs square faces (width = height = the face size N), "
                "got 64x48"}),
    [](const ::testing::TestParamInfo<BadSpec>& info) { return info.param.name; });

// The spec opened through "link/.." is the one in the link's parent's
// real folder, and so is its relative scene: read by the text alone,
// "link/.." was dropped and the scene looked for beside the link.
TEST(Spec, ARelativeSceneIsFoundThroughALinkedFolder) {
    const fs::path dir = test::scratch_dir();
    fs::create_directories(dir / "real" / "inner");
    fs::create_directories(dir / "other");
    test::write_camera_only_gltf(dir / "real" / "room.gltf", "ViewCamera");
    std::ofstream(dir / "real" / "spec.json") << good_spec().dump(2);
    fs::create_directory_symlink(fs::path("..") / "real" / "inner", dir / "other" / "link");
    const fs::path through = dir / "other" / "link" / ".." / "spec.json";
    const auto r =
        test::run_cli("plan '" + through.string() + "' -o '" + (dir / "out").string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(fs::path(read_manifest(dir / "out" / "manifest.json").scene),
              fs::canonical(dir / "real" / "room.gltf"));
}

// --plot is written before the manifest, so a plot that cannot be written
// leaves none (its folder here is the manifest-to-be).
TEST(Spec, APlotThatCannotBeWrittenLeavesNoManifest) {
    const Folder f = prepare(good_spec().dump(2));
    const auto r =
        test::run_cli(plan_args(f) + " --plot '" + (f.manifest / "sun.svg").string() + "'");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_FALSE(fs::exists(f.manifest)) << r.output;
    EXPECT_FALSE(fs::exists(f.out)) << "the folder plan made for it stays behind";
}

// The almanac's midnight sun is its upper limb's, at -0.833 degrees; a
// frame is lit when the sun's centre is up. Between the two, plan said
// "the sun stays up all day" over frames that get no sunlight.
TEST(Spec, MidnightSunSaysWhenSomeFramesAreStillDark) {
    const auto plan_at = [](double latitude, double longitude, double utc) {
        json spec = good_spec();
        spec["location"] = {
            {"latitude", latitude}, {"longitude", longitude}, {"utc_offset_hours", utc}};
        spec["minutes"] = {{"first", 0}, {"last", 1435}, {"step", 5}};
        const Folder f = prepare(spec.dump(2));
        const auto r = test::run_cli(plan_args(f));
        EXPECT_EQ(r.exit_code, 0) << r.output;
        const Manifest m = read_manifest(f.manifest);
        return std::pair{r.output,
                         std::count_if(m.frames.begin(), m.frames.end(),
                                       [](const ManifestFrame& x) { return !x.sun_up(); })};
    };
    const auto [dips, dark] = plan_at(65.86, 0, 0);
    ASSERT_GT(dark, 0);
    EXPECT_NE(dips.find("midnight sun: the sun's upper limb stays up all day, but its centre dips "
                        "below the horizon: " +
                        std::to_string(dark) + " of 288 frames get no sunlight"),
              std::string::npos)
        << dips;
    const auto [up, none] = plan_at(78.22, 15.65, 2);
    EXPECT_EQ(none, 0);
    EXPECT_NE(up.find("midnight sun: the sun stays up all day\n"), std::string::npos) << up;
}

TEST(Spec, UnreadableJsonNamesLineAndColumn) {
    // Line 3 lacks the comma after the date value; the parser stops at the
    // end of the unexpected token, "mode" on line 4, columns 3-8.
    const Folder f = prepare(
        "{\n  \"scene\": \"room.gltf\",\n  \"date\": \"2024-06-21\"\n  \"mode\": \"screen\"\n}\n");
    const auto r = test::run_cli(plan_args(f));
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.output.find("spec.json: line 4, column 8: not valid JSON"), std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(f.out));
}

TEST(Spec, ANumberTooLargeForADoubleIsNamedWithItsPlace) {
    // JSON allows 1e400; a double does not. The number starts on line 2, column 15.
    const Folder f = prepare("{\n  \"latitude\": 1e400\n}\n");
    const auto r = test::run_cli(plan_args(f));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(r.output, "sunlapse: error: " + f.spec.string() +
                            ": line 2, column 15: not valid JSON: number overflow parsing "
                            "'1e400'\n");
    EXPECT_FALSE(fs::exists(f.out));
}

TEST(Spec, EachRenderersLimitsAreNamed) {
    json povray = good_spec();
    povray["render"]["renderer"] = "povray";
    povray["render"]["bounces"] = 20;
    EXPECT_EQ(test::error_of([&] { parse_bake_spec(povray.dump(), ".", "spec.json", false); }),
              "spec.json: render.bounces: POV-Ray's radiosity follows at most 19 bounces of the "
              "sky, got 20");
    povray["render"]["bounces"] = 19;
    povray["image"] = {{"width", 1}, {"height", 1}};  // POV-Ray renders a single pixel
    EXPECT_NO_THROW(parse_bake_spec(povray.dump(), ".", "spec.json", false));
}

// A camera the renderers cannot render through is refused by plan, before
// a bake starts Blender or POV-Ray to find out: an orthographic one, and an
// unnamed camera node that the runtime names after its parent
// (core/src/gltf.cpp) but the renderers look up by its own name.
TEST(Spec, ACameraTheRenderersCannotRenderThroughIsNamed) {
    const auto plan_with = [](const std::string& nodes, const std::string& camera) {
        Folder f = prepare(good_spec().dump(2));
        std::ofstream(f.dir / "room.gltf")
            << R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": )"
            << nodes << R"(, "cameras": [)" << camera << "]}";
        return std::make_pair(f, test::run_cli(plan_args(f)));
    };
    const std::string perspective =
        R"({"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}})";
    const auto [ortho, r] = plan_with(
        R"([{"name": "ViewCamera", "camera": 0}])",
        R"({"type": "orthographic", "orthographic": {"xmag": 1, "ymag": 1, "znear": 0.1, "zfar": 9}})");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_CONTAINS(r.output, "spec.json: camera: \"ViewCamera\" in " +
                                  (ortho.dir / "room.gltf").string() +
                                  " is not a perspective camera with a yfov");
    EXPECT_FALSE(fs::exists(ortho.out));

    const auto [child, c] =
        plan_with(R"([{"name": "ViewCamera", "children": [1]}, {"camera": 0}])", perspective);
    EXPECT_EQ(c.exit_code, 2) << c.output;
    EXPECT_CONTAINS(c.output, "spec.json: camera: the camera node under \"ViewCamera\" in " +
                                  (child.dir / "room.gltf").string() + " has no name of its own");
    EXPECT_FALSE(fs::exists(child.out));

    const auto [named, n] = plan_with(R"([{"name": "ViewCamera", "camera": 0}])", perspective);
    EXPECT_EQ(n.exit_code, 0) << n.output;
}

// The name limit is Blender's: a POV-Ray spec keeps a long camera name.
TEST(Spec, OnlyBlenderLimitsTheCameraNamesLength) {
    json povray = good_spec();
    povray["render"]["renderer"] = "povray";
    povray["camera"] = std::string(64, 'C');
    EXPECT_NO_THROW(parse_bake_spec(povray.dump(), ".", "spec.json", false));
    povray["camera"] = std::string(63, 'C');
    povray["render"]["renderer"] = "blender";
    EXPECT_NO_THROW(parse_bake_spec(povray.dump(), ".", "spec.json", false));
}

TEST(Spec, AKeyGivenTwiceIsNamed) {
    // JSON allows it and the last would win; in a spec it is a slip.
    std::string text = good_spec().dump(2);
    text.insert(text.rfind('}'), ",\n  \"mode\": \"cubemap\"\n");
    const Folder f = prepare(text);
    const auto r = test::run_cli(plan_args(f));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(r.output, "sunlapse: error: " + f.spec.string() +
                            ": key \"mode\" is given twice in one object\n");
    EXPECT_FALSE(fs::exists(f.out));
}

TEST(Spec, EmptyFileAndTopLevelArrayAreRejected) {
    {
        const Folder f = prepare("");
        const auto r = test::run_cli(plan_args(f));
        EXPECT_NE(r.exit_code, 0);
        EXPECT_NE(r.output.find("not valid JSON"), std::string::npos) << r.output;
    }
    {
        const Folder f = prepare("[1, 2]");
        const auto r = test::run_cli(plan_args(f));
        EXPECT_NE(r.exit_code, 0);
        EXPECT_NE(r.output.find("must be a JSON object"), std::string::npos) << r.output;
    }
}

TEST(Spec, MissingSpecFileIsNamed) {
    const fs::path dir = test::scratch_dir();
    const auto r = test::run_cli("plan '" + (dir / "absent.json").string() + "' -o '" +
                                 (dir / "out").string() + "'");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.output.find("absent.json: cannot open"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out"));
    fs::create_directories(dir / "folder.json");
    const auto folder = test::run_cli("plan '" + (dir / "folder.json").string() + "' -o '" +
                                      (dir / "out").string() + "'");
    EXPECT_EQ(folder.exit_code, 2);
    EXPECT_NE(folder.output.find("folder.json: is a folder, not a file"), std::string::npos)
        << folder.output;
}

TEST(Spec, ExistingManifestSurvivesAFailedPlan) {
    const Folder f = prepare(good_spec().dump(2));
    ASSERT_EQ(test::run_cli(plan_args(f)).exit_code, 0);
    const std::string before = read_text_file(f.manifest);
    json bad = good_spec();
    bad["minutes"]["step"] = 0;
    std::ofstream(f.spec) << bad.dump(2);
    const auto r = test::run_cli(plan_args(f));
    EXPECT_NE(r.exit_code, 0);
    EXPECT_EQ(read_text_file(f.manifest), before);
    // And no temporary left beside it.
    int files = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(f.out)) ++files;
    EXPECT_EQ(files, 1);
}

// A plan names no rendered file; a bake does. These stand in for one.
void name_rendered_frame(const fs::path& manifest) {
    json m = json::parse(read_text_file(manifest));
    m["frames"][3]["direct"] = "direct/0003.exr";
    m["frames"][3]["gi"] = "gi/0003.exr";
    std::ofstream(manifest) << m.dump(2);
}

TEST(Spec, PlanKeepsABakeOfTheSameSpec) {
    const Folder f = prepare(good_spec().dump(2));
    ASSERT_EQ(test::run_cli(plan_args(f)).exit_code, 0);
    name_rendered_frame(f.manifest);
    const std::string baked = read_text_file(f.manifest);
    const auto r = test::run_cli(plan_args(f));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("kept " + f.manifest.string() +
                            ": planned from this spec already, with 2 rendered files"),
              std::string::npos)
        << r.output;
    EXPECT_EQ(read_text_file(f.manifest), baked);
}

TEST(Spec, PlanRefusesToOrphanTheFramesOfAnotherSpec) {
    const Folder f = prepare(good_spec().dump(2));
    ASSERT_EQ(test::run_cli(plan_args(f)).exit_code, 0);
    name_rendered_frame(f.manifest);
    const std::string baked = read_text_file(f.manifest);
    json other = good_spec();
    other["render"]["samples"] = 16;
    std::ofstream(f.spec) << other.dump(2);
    const auto r = test::run_cli(plan_args(f));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("sunlapse: error: " + f.manifest.string() +
                            " names 2 rendered files of another spec (spec hash "),
              std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;
    EXPECT_EQ(read_text_file(f.manifest), baked);
}

// Frames an --emit-jobs farm rendered are on disk before any manifest names
// them (the verifying bake does). A plan of another spec over them, or over
// a manifest that does not read, is refused all the same: before, it
// replaced the manifest, and the next bake took the old images for its own.
TEST(Spec, PlanRefusesImagesOnDiskThatNoManifestNamesYet) {
    const Folder f = prepare(good_spec().dump(2));
    ASSERT_EQ(test::run_cli(plan_args(f)).exit_code, 0);
    fs::create_directories(f.out / "gi");
    std::ofstream(f.out / "gi" / "0002.exr") << "rendered elsewhere";
    const std::string planned = read_text_file(f.manifest);
    json other = good_spec();
    other["render"]["samples"] = 16;
    std::ofstream(f.spec) << other.dump(2);
    auto r = test::run_cli(plan_args(f));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output, "sunlapse: error: " + f.manifest.string() +
                                  " was planned from another spec (spec hash ");
    EXPECT_CONTAINS(r.output, ", and " + f.out.string() +
                                  " holds 1 rendered image that a bake of " + f.spec.string() +
                                  " would take for its own; plan into another folder, or run "
                                  "`sunlapse bake` with --force");
    EXPECT_EQ(read_text_file(f.manifest), planned);

    std::ofstream(f.manifest) << "{ torn";
    r = test::run_cli(plan_args(f));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output, "sunlapse: error: " + f.manifest.string());
    EXPECT_CONTAINS(r.output, "(whose spec cannot be told), and " + f.out.string() +
                                  " holds 1 rendered image that");
    EXPECT_EQ(read_text_file(f.manifest), "{ torn");

    // Without images a manifest that does not read is replaced.
    fs::remove_all(f.out / "gi");
    r = test::run_cli(plan_args(f));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NO_THROW(read_manifest(f.manifest));
}

TEST(Spec, PlanReplacesAPlanOfAnotherSpecWithNothingRendered) {
    const Folder f = prepare(good_spec().dump(2));
    ASSERT_EQ(test::run_cli(plan_args(f)).exit_code, 0);
    json other = good_spec();
    other["minutes"]["step"] = 30;
    std::ofstream(f.spec) << other.dump(2);
    const auto r = test::run_cli(plan_args(f));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(json::parse(read_text_file(f.manifest))["frames"].size(), 37u);  // 4:00..22:00
}

TEST(Spec, PlanRefusesWhileABakeRendersIntoTheFolder) {
    const Folder f = prepare(good_spec().dump(2));
    ASSERT_EQ(test::run_cli(plan_args(f)).exit_code, 0);
    ASSERT_TRUE(test::have_program("flock"));
    // flock(1) holds the folder's lock as a running bake does.
    const auto r = test::run_command("flock '" + (f.out / ".lock").string() + "' '" +
                                     std::string(SUNLAPSE_CLI) + "' " + plan_args(f));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("another sunlapse bake is rendering into this folder"),
              std::string::npos)
        << r.output;
}

TEST(Spec, SceneIsResolvedAgainstTheSpecFolderAndStoredAbsolute) {
    const Folder f = prepare(good_spec().dump());
    // Run from another folder: the relative scene path must still resolve.
    const BakeSpec spec = read_bake_spec(f.spec);
    EXPECT_TRUE(spec.scene.is_absolute());
    EXPECT_EQ(fs::canonical(spec.scene), fs::canonical(f.dir / "room.gltf"));
}

TEST(Spec, OptionalAtlasAndJobsAreRead) {
    json j = good_spec();
    j["mode"] = "atlas";
    j["atlas"] = {{"texels_per_meter", 32}};
    j["jobs"] = 3;
    const BakeSpec spec = parse_bake_spec(j.dump(), ".", "spec.json", /*check_scene=*/false);
    ASSERT_TRUE(spec.atlas_texels_per_meter);
    EXPECT_EQ(*spec.atlas_texels_per_meter, 32);
    ASSERT_TRUE(spec.jobs);
    EXPECT_EQ(*spec.jobs, 3);
    const BakeSpec plain = parse_bake_spec(good_spec().dump(), ".", "spec.json", false);
    EXPECT_FALSE(plain.atlas_texels_per_meter);
    EXPECT_FALSE(plain.jobs);
}

// The sky image's samples: the spec's when given, else default_sky_samples();
// the manifest carries them, and a manifest without the key (planned before
// it) means the frames' samples.
TEST(Spec, SkySamplesAreReadDefaultedHashedOnlyWhenGivenAndPlanned) {
    const BakeSpec plain = parse_bake_spec(good_spec().dump(), "/tmp", "s", false);
    EXPECT_FALSE(plain.sky_samples);
    // An eighth of the frames' samples, between samples and 2048: a tiny test
    // day renders its sky as before, the demo day (288 frames) at 1152.
    EXPECT_EQ(default_sky_samples(16, 4), 16);
    EXPECT_EQ(default_sky_samples(32, 25), 100);
    EXPECT_EQ(default_sky_samples(32, 288), 1152);
    EXPECT_EQ(default_sky_samples(32, 1440), 2048);   // a day of minutes: the cap
    EXPECT_EQ(default_sky_samples(4096, 288), 4096);  // never fewer than the frames'
    json j = good_spec();
    j["render"]["sky_samples"] = 1024;
    const BakeSpec given = parse_bake_spec(j.dump(), "/tmp", "s", false);
    ASSERT_TRUE(given.sky_samples);
    EXPECT_EQ(*given.sky_samples, 1024);
    // Another sky is another bake; a spec without the key keeps the hash it had.
    EXPECT_NE(spec_hash(given), spec_hash(plain));
    EXPECT_EQ(canonical_spec_json(plain).find("sky_samples"), std::string::npos);

    const Folder f = prepare(j.dump(2));
    ASSERT_EQ(test::run_cli(plan_args(f)).exit_code, 0);
    EXPECT_EQ(read_manifest(f.manifest).sky_samples, 1024);
    const Folder d = prepare(good_spec().dump(2));
    ASSERT_EQ(test::run_cli(plan_args(d)).exit_code, 0);
    // The good spec: 19 frames (4:00-22:00 hourly) of 8 samples.
    EXPECT_EQ(read_manifest(d.manifest).sky_samples, 19);

    json old = json::parse(read_text_file(d.manifest));
    old.erase("sky_samples");
    write_text_file(d.manifest, old.dump());
    EXPECT_EQ(read_manifest(d.manifest).sky_samples, 0);  // 0: the frames' samples
    old["sky_samples"] = 0;
    write_text_file(d.manifest, old.dump());
    EXPECT_NE(test::error_of([&] { read_manifest(d.manifest); }).find("sky_samples: must be >= 1"),
              std::string::npos);
}

TEST(Spec, FrameMinutesStepFromFirstUpToLast) {
    json j = good_spec();
    j["minutes"] = {{"first", 0}, {"last", 10}, {"step", 4}};
    EXPECT_EQ(parse_bake_spec(j.dump(), ".", "s", false).frame_minutes(),
              (std::vector<int>{0, 4, 8}));
    j["minutes"] = {{"first", 700}, {"last", 700}, {"step", 5}};
    EXPECT_EQ(parse_bake_spec(j.dump(), ".", "s", false).frame_minutes(), (std::vector<int>{700}));
}

TEST(Spec, HashFollowsWhatIsRenderedOnly) {
    const BakeSpec a = parse_bake_spec(good_spec().dump(), "/tmp", "s", false);
    // Key order and whitespace do not matter.
    const BakeSpec b = parse_bake_spec(good_spec().dump(4), "/tmp", "s", false);
    EXPECT_EQ(spec_hash(a), spec_hash(b));
    EXPECT_EQ(spec_hash(a).size(), 16u);
    json j = good_spec();
    j["render"]["samples"] = 9;
    EXPECT_NE(spec_hash(parse_bake_spec(j.dump(), "/tmp", "s", false)), spec_hash(a));
    j = good_spec();
    j["jobs"] = 4;  // how many processes render does not change the images
    EXPECT_EQ(spec_hash(parse_bake_spec(j.dump(), "/tmp", "s", false)), spec_hash(a));
    // The same relative scene from another folder is another scene.
    EXPECT_NE(spec_hash(parse_bake_spec(good_spec().dump(), "/var", "s", false)), spec_hash(a));
}

json good_cubemap_spec(int face_size) {
    json j = good_spec();
    j["mode"] = "cubemap";
    j["image"] = {{"width", face_size}, {"height", face_size}};
    return j;
}

TEST(Spec, CubemapPlansAStripOfSixFaces) {
    // The manifest's size is what every image file of the bake holds: the
    // vertical strip of six N x N faces (docs/cubemap.md).
    const Folder f = prepare(good_cubemap_spec(24).dump(2));
    const auto r = test::run_cli(plan_args(f));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Manifest m = read_manifest(f.manifest);
    EXPECT_EQ(m.mode, "cubemap");
    EXPECT_EQ(m.width, 24);
    EXPECT_EQ(m.height, 6 * 24);
}

TEST(Spec, CubemapRefusesWhatItCannotBake) {
    json povray = good_cubemap_spec(24);
    povray["render"]["renderer"] = "povray";
    EXPECT_EQ(test::error_of([&] { parse_bake_spec(povray.dump(), ".", "spec.json", false); }),
              "spec.json: render.renderer: mode \"cubemap\" is baked by \"blender\" only, got "
              "\"povray\"");
    // 6 x 2731 = 16386 rows would pass the largest image side.
    EXPECT_EQ(test::error_of([&] {
                  parse_bake_spec(good_cubemap_spec(2731).dump(), ".", "spec.json", false);
              }),
              "spec.json: image.width: mode \"cubemap\" stores a strip of 6 faces, so the face "
              "size must be <= 2730, got 2731");
    EXPECT_NO_THROW(parse_bake_spec(good_cubemap_spec(2730).dump(), ".", "spec.json", false));
}

TEST(Spec, LeapDayOfALeapYearIsFine) {
    json j = good_spec();
    j["date"] = "2024-02-29";
    EXPECT_NO_THROW(parse_bake_spec(j.dump(), ".", "s", false));
    j["date"] = "2100-02-29";  // 2100 is not a leap year
    EXPECT_THROW(parse_bake_spec(j.dump(), ".", "s", false), Error);
}

TEST(Spec, OptionalProbesAreReadHashedAndChecked) {
    json j = good_spec();
    j["probes"] = {{"spacing_m", 1.5}};
    const BakeSpec spec = parse_bake_spec(j.dump(), ".", "spec.json", false);
    ASSERT_TRUE(spec.probe_spacing_m);
    EXPECT_EQ(*spec.probe_spacing_m, 1.5);
    const BakeSpec plain = parse_bake_spec(good_spec().dump(), ".", "spec.json", false);
    EXPECT_FALSE(plain.probe_spacing_m);
    // Probes change what is baked, so the hash.
    EXPECT_NE(spec_hash(spec), spec_hash(plain));

    auto error_with = [](json probes, const std::string& renderer = "blender") {
        json bad = good_spec();
        bad["probes"] = std::move(probes);
        bad["render"]["renderer"] = renderer;
        return test::error_of([&] { parse_bake_spec(bad.dump(), ".", "spec.json", false); });
    };
    EXPECT_EQ(error_with({{"spacing", 1}}),
              "spec.json: probes.spacing: unknown key (allowed here: spacing_m)");
    EXPECT_EQ(error_with(json::object()), "spec.json: probes.spacing_m: missing key");
    EXPECT_EQ(error_with({{"spacing_m", 0}}),
              "spec.json: probes.spacing_m: must be in [0.05, 1000] metres, got 0");
    EXPECT_EQ(error_with({{"spacing_m", "1"}}),
              "spec.json: probes.spacing_m: must be a number, got a string (\"1\")");
    EXPECT_EQ(error_with(1.5), "spec.json: probes: must be an object, got a number (1.5)");
    EXPECT_EQ(error_with({{"spacing_m", 1}}, "povray"),
              "spec.json: probes: only the \"blender\" renderer bakes probes, got \"povray\"");
    json atlas = good_spec();
    atlas["mode"] = "atlas";
    atlas["atlas"] = {{"texels_per_meter", 8}};
    atlas["probes"] = {{"spacing_m", 1}};
    // Every mode bakes probes (atlas bakes through blender_atlas.py's hook).
    EXPECT_EQ(parse_bake_spec(atlas.dump(), ".", "spec.json", false).probe_spacing_m, 1.0);
}

TEST(Spec, TooManyProbesForTheSceneAreRefusedNamingTheCount) {
    // A 16 x 16 m floor (and a box up to 2 m): 5 cm cells would be 320 x 40 x 320.
    const fs::path dir = test::scratch_dir();
    test::write_tiny_scene(dir / "floor.gltf", {.camera_name = "ViewCamera"});
    json j = good_spec();
    j["scene"] = "floor.gltf";
    j["probes"] = {{"spacing_m", 0.05}};
    EXPECT_EQ(test::error_of([&] { parse_bake_spec(j.dump(), dir, "spec.json"); }),
              "spec.json: probes.spacing_m: a spacing of 0.05 m makes more than 4096 probes in "
              "the scene's bounds (16 x 2 x 16 m); use a larger spacing");
    j["probes"] = {{"spacing_m", 4}};
    EXPECT_NO_THROW(parse_bake_spec(j.dump(), dir, "spec.json"));
}

// Atlas mode (docs/atlas.md) on the atlas test scene: a 4 x 4 m floor, a
// 4 x 2 m wall and a 1 m box, 30 m^2 of surface, without TEXCOORD_1 unless asked.
json atlas_spec(const fs::path& dir, bool own_lightmap_uvs) {
    test::write_atlas_scene(dir / "court.glb",
                            {.own_lightmap_uvs = own_lightmap_uvs, .camera_name = "ViewCamera"});
    json j = good_spec();
    j["scene"] = "court.glb";
    j["mode"] = "atlas";
    j["atlas"] = {{"texels_per_meter", 8}};
    return j;
}

TEST(Spec, AtlasIsBakedByBlenderOnly) {
    const fs::path dir = test::scratch_dir();
    json j = atlas_spec(dir, false);
    j["render"]["renderer"] = "povray";
    EXPECT_EQ(test::error_of([&] { parse_bake_spec(j.dump(), dir, "spec.json"); }),
              "spec.json: render.renderer: mode \"atlas\" is baked by \"blender\" only, got "
              "\"povray\"");
}

TEST(Spec, AtlasDensityOutOfRangeAndASceneWithoutMeshesAreNamed) {
    const fs::path dir = test::scratch_dir();
    json j = atlas_spec(dir, false);
    for (const int texels : {0, -1, 5000}) {
        j["atlas"]["texels_per_meter"] = texels;
        EXPECT_EQ(test::error_of([&] { parse_bake_spec(j.dump(), dir, "spec.json"); }),
                  "spec.json: atlas.texels_per_meter: must be in (0, 4096], got " +
                      std::to_string(texels));
    }
    // A scene of one camera has nothing to bake lightmaps of.
    test::write_camera_only_gltf(dir / "room.gltf", "ViewCamera");
    j["atlas"]["texels_per_meter"] = 8;
    j["scene"] = "room.gltf";
    EXPECT_EQ(test::error_of([&] { parse_bake_spec(j.dump(), dir, "spec.json"); }),
              "spec.json: scene: mode \"atlas\" needs meshes to bake, found none");
}

TEST(Spec, AtlasWithoutLightmapUvsNeedsADensity) {
    const fs::path dir = test::scratch_dir();
    json j = atlas_spec(dir, false);
    j.erase("atlas");
    EXPECT_EQ(test::error_of([&] { parse_bake_spec(j.dump(), dir, "spec.json"); }),
              "spec.json: atlas.texels_per_meter: missing: mesh \"Floor\" has no TEXCOORD_1, so "
              "the bake generates lightmap UVs and needs their density (texels per metre)");
    // Through the CLI too: one line, nothing planned.
    std::ofstream(dir / "spec.json") << j.dump(2);
    const auto r = test::run_cli("plan '" + (dir / "spec.json").string() + "' -o '" +
                                 (dir / "out").string() + "'");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.output.find("spec.json: atlas.texels_per_meter: missing: mesh \"Floor\""),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(dir / "out" / "manifest.json"));
}

TEST(Spec, AtlasDensityThatCannotFitNamesWhatWould) {
    const fs::path dir = test::scratch_dir();
    json j = atlas_spec(dir, false);
    // 64 x 48 = 3072 texels hold 30 m^2 at sqrt(3072 / 30) = 10.119 texels per
    // metre at most (before any padding); 12 needs 30 * 144 = 4320 texels.
    j["atlas"]["texels_per_meter"] = 12;
    EXPECT_EQ(test::error_of([&] { parse_bake_spec(j.dump(), dir, "spec.json"); }),
              "spec.json: atlas.texels_per_meter: 12 texels per metre over the scene's 30 m^2 of "
              "surface needs at least 4320 texels, more than the 64x48 atlas holds; at most 10.11 "
              "texels per metre could fit (before padding)");
    j["atlas"]["texels_per_meter"] = 10;
    EXPECT_NO_THROW(parse_bake_spec(j.dump(), dir, "spec.json"));
}

TEST(Spec, AtlasSceneWithItsOwnLightmapUvsNeedsNoDensity) {
    const fs::path dir = test::scratch_dir();
    json j = atlas_spec(dir, true);
    j.erase("atlas");
    EXPECT_NO_THROW(parse_bake_spec(j.dump(), dir, "spec.json"));
}

TEST(Spec, AtlasPlanNamesTheAtlasSceneAndItsDensity) {
    const fs::path dir = test::scratch_dir();
    std::ofstream(dir / "spec.json") << atlas_spec(dir, false).dump(2);
    const auto r = test::run_cli("plan '" + (dir / "spec.json").string() + "' -o '" +
                                 (dir / "out").string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Manifest m = read_manifest(dir / "out" / "manifest.json");
    EXPECT_EQ(m.mode, "atlas");
    EXPECT_EQ(m.atlas_scene, kAtlasScenePath);
    EXPECT_EQ(m.atlas_texels_per_meter, 8);
    // A screen spec's manifest has neither key.
    std::ofstream(dir / "screen.json") << good_spec().dump(2);
    test::write_camera_only_gltf(dir / "room.gltf", "ViewCamera");
    ASSERT_EQ(test::run_cli("plan '" + (dir / "screen.json").string() + "' -o '" +
                            (dir / "screen").string() + "'")
                  .exit_code,
              0);
    const std::string text = read_text_file(dir / "screen" / "manifest.json");
    EXPECT_EQ(text.find("atlas_scene"), std::string::npos) << text;
    EXPECT_EQ(read_manifest(dir / "screen" / "manifest.json").atlas_scene, "");
}

// The demo script's own options stop before it installs or builds anything.
// Its --help printed two lines of the script's code, and --out with no
// folder died on bash's "$2: unbound variable".
TEST(Spec, TheDemoScriptsHelpAndBadOptionsStopBeforeInstalling) {
    const std::string script =
        "bash '" + (test::source_root() / "scripts" / "demo.sh").string() + "'";
    const test::RunResult help = test::run_command(script + " --help");
    EXPECT_EQ(help.exit_code, 0) << help.output;
    EXPECT_NE(help.output.find("bash scripts/demo.sh [--full] [--out DIR]"), std::string::npos)
        << help.output;
    EXPECT_NE(help.output.find("demo-full/"), std::string::npos) << help.output;
    EXPECT_EQ(help.output.find("set -e"), std::string::npos) << help.output;
    EXPECT_EQ(help.output.find("# "), std::string::npos) << help.output;
    for (const char* args : {" --out", " --out ''", " --full --out"}) {
        const test::RunResult r = test::run_command(script + args);
        EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
        EXPECT_EQ(r.output, "demo.sh: --out needs a folder\n") << args;
    }
    const test::RunResult unknown = test::run_command(script + " --fll");
    EXPECT_EQ(unknown.exit_code, 2);
    EXPECT_EQ(unknown.output, "demo.sh: unknown option '--fll' (try --help)\n");
}

// scripts/demo.sh names its specs by path (the small default and --full); a
// spec it names that is missing or stale would only show when someone ran
// the hour-long --full demo. Each must read as a spec of the demo hall, and
// --full must be the default day at 800 x 600, nothing else changed.
TEST(Spec, TheDemoScriptsSpecsExistAndDifferOnlyInSize) {
    const std::string script = read_text_file(test::source_root() / "scripts" / "demo.sh");
    const std::regex named(R"(scenes/[A-Za-z0-9_.]+\.json)");
    std::vector<std::string> specs;
    for (auto it = std::sregex_iterator(script.begin(), script.end(), named);
         it != std::sregex_iterator(); ++it)
        specs.push_back(it->str());
    ASSERT_EQ(specs,
              (std::vector<std::string>{"scenes/hall.day.json", "scenes/hall.day.full.json"}));

    const BakeSpec small = read_bake_spec(test::source_root() / specs[0]);
    BakeSpec full = read_bake_spec(test::source_root() / specs[1]);
    EXPECT_EQ(small.width, 200);
    EXPECT_EQ(small.height, 150);
    EXPECT_EQ(full.width, 800);
    EXPECT_EQ(full.height, 600);
    full.width = small.width;
    full.height = small.height;
    EXPECT_EQ(canonical_spec_json(full), canonical_spec_json(small));
}

TEST(Spec, AtlasSceneOutsideTheBakeFolderIsRefusedByTheManifestReader) {
    const fs::path dir = test::scratch_dir();
    std::ofstream(dir / "spec.json") << atlas_spec(dir, false).dump(2);
    ASSERT_EQ(test::run_cli("plan '" + (dir / "spec.json").string() + "' -o '" +
                            (dir / "out").string() + "'")
                  .exit_code,
              0);
    json m = json::parse(read_text_file(dir / "out" / "manifest.json"));
    m["atlas_scene"] = "../elsewhere.glb";
    std::ofstream(dir / "out" / "manifest.json") << m.dump(2);
    EXPECT_EQ(test::error_of([&] { read_manifest(dir / "out" / "manifest.json"); }),
              (dir / "out" / "manifest.json").string() +
                  ": atlas_scene: must be a file name inside the bake folder, got "
                  "\"../elsewhere.glb\"");
}

}  // namespace
}  // namespace sunlapse
