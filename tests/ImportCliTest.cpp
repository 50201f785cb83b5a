// `sunlapse import` on synthetic bakes through the real CLI: a good bake makes a
// pack that info and unpack read; each bad bake is refused with one line that
// names the frame and the file, and nothing is written.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <tuple>
#include <utility>
#include <vector>

#include "sunlapse/gltf.h"
#include "sunlapse/pack.h"
#include "sunlapse/probes.h"
#include "sunlapse/reconstruct.h"
#include "synthetic_bake.h"
#include "test_support.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;

// A smooth day of 6 frames with rank-2 indirect light.
test::SyntheticDay small_day() {
    test::SyntheticDay day;
    day.minutes = test::minutes_from(600, 10, 6);
    day.indirect = test::low_rank_indirect(
        day.width, day.height,
        {[](int f) { return 0.3f + 0.02f * f; }, [](int f) { return 0.1f * std::sin(0.5f * f); }});
    return day;
}

std::string read_bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_bytes(const fs::path& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

class ImportCli : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = test::scratch_dir();
        bake = dir / "bake";
        pack = dir / "day.pack.exr";
        test::write_synthetic_bake(bake, small_day());
    }
    // Runs import of the bake into the pack, with `extra` options.
    test::RunResult import(const std::string& extra = "") const {
        return test::run_cli("import '" + bake.string() + "' -o '" + pack.string() + "' " + extra);
    }
    // Runs import on the bake and expects a refusal whose one line contains `expected`.
    void expect_refused(const std::string& expected, const std::string& extra = "") {
        const test::RunResult r = import(extra);
        EXPECT_EQ(r.exit_code, 2) << r.output;
        EXPECT_NE(r.output.find("sunlapse: error: "), std::string::npos) << r.output;
        EXPECT_NE(r.output.find(expected), std::string::npos)
            << "wanted: " << expected << "\ngot: " << r.output;
        EXPECT_FALSE(fs::exists(pack)) << "a refused import must write nothing";
    }
    fs::path dir, bake, pack;
};

TEST_F(ImportCli, GoodBakeMakesAPackThatInfoAndUnpackRead) {
    const test::RunResult r =
        test::run_cli("import '" + bake.string() + "' -o '" + pack.string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Pack p = read_pack(pack);
    EXPECT_GE(p.components(), 1);
    EXPECT_EQ(p.sun.size(), 6u);
    // Each line is a stage's progress ("import: read: 6/6, ..."), a note
    // that says whose it is, or the result. Notes printed while a stage's
    // bar was open ("reference: ...", "sparse basis, round 1: ...") lacked
    // their "sunlapse import: ".
    int notes = 0;
    for (std::size_t at = 0, end; at < r.output.size(); at = end + 1) {
        end = r.output.find('\n', at);
        if (end == std::string::npos) end = r.output.size();
        const std::string line = r.output.substr(at, end - at);
        const bool note = line.rfind("sunlapse import: ", 0) == 0;
        notes += note;
        EXPECT_TRUE(note || line.rfind("import: ", 0) == 0 || line.rfind("wrote ", 0) == 0) << line;
    }
    EXPECT_NE(r.output.find("sunlapse import: reference: "), std::string::npos) << r.output;
    EXPECT_GE(notes, 3) << r.output;

    const test::RunResult info = test::run_cli("info '" + pack.string() + "' --json");
    ASSERT_EQ(info.exit_code, 0) << info.output;
    const nlohmann::json j = nlohmann::json::parse(info.output);
    EXPECT_EQ(j.at("components").get<int>(), p.components());
    EXPECT_EQ(j.at("keyframe_minutes").get<std::vector<int>>(), p.keyframe_minutes);
    EXPECT_EQ(j.at("format_version").get<int>(), kPackFormatVersion);
    EXPECT_EQ(j.at("first_minute").get<int>(), 600);  // the span it can light
    EXPECT_EQ(j.at("last_minute").get<int>(), 650);

    const test::RunResult text = test::run_cli("info '" + pack.string() + "'");
    EXPECT_EQ(text.exit_code, 0);
    EXPECT_NE(text.output.find("components (K)"), std::string::npos) << text.output;

    const fs::path out = dir / "m625.exr";
    const test::RunResult unpack =
        test::run_cli("unpack '" + pack.string() + "' --minute 625 -o '" + out.string() + "'");
    ASSERT_EQ(unpack.exit_code, 0) << unpack.output;
    EXPECT_EQ(read_image(out).pixels, indirect_at(p, 625).pixels);

    const test::RunResult bad_minute =
        test::run_cli("unpack '" + pack.string() + "' --minute 2000 -o '" + out.string() + "'");
    EXPECT_EQ(bad_minute.exit_code, 2);
    EXPECT_NE(bad_minute.output.find("--minute"), std::string::npos);
}

TEST_F(ImportCli, AHandWrittenRelativeSceneIsTheBakeFoldersNotTheWorkingDirectorys) {
    // The synthetic manifest names its scene "synthetic.glb", relative, as a
    // hand-written one may. Both folders hold a file of that name, different
    // bytes: the pack must name and hash the bake's, whatever the cwd.
    write_bytes(bake / "synthetic.glb", "the bake's scene");
    const fs::path elsewhere = dir / "elsewhere";
    fs::create_directories(elsewhere);
    write_bytes(elsewhere / "synthetic.glb", "a scene that merely shares the name");
    const test::RunResult r =
        test::run_command("cd '" + elsewhere.string() + "' && '" + SUNLAPSE_CLI + "' import '" +
                          bake.string() + "' -o '" + pack.string() + "' --quality none");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Pack p = read_pack(pack);
    EXPECT_EQ(fs::path(p.scene), bake / "synthetic.glb");
    EXPECT_EQ(p.scene_hash, file_hash(bake / "synthetic.glb"));
}

TEST_F(ImportCli, MissingManifest) {
    fs::remove(bake / "manifest.json");
    expect_refused("manifest.json: missing");
}

TEST_F(ImportCli, ManifestThatDoesNotParse) {
    write_bytes(bake / "manifest.json", "{ \"frames\": [ ");
    expect_refused("not valid JSON");
}

TEST_F(ImportCli, ManifestWithANumberTooLargeForADouble) {
    std::string text = read_bytes(bake / "manifest.json");
    const auto at = text.find("\"sky_scale\": ");
    ASSERT_NE(at, std::string::npos);
    text.insert(at + 13, "1e999");  // 1e999 followed by the old digits: still too large
    write_bytes(bake / "manifest.json", text);
    expect_refused("manifest.json: line ");
    expect_refused(": not valid JSON: number overflow parsing '1e999");
}

TEST_F(ImportCli, ManifestLackingAField) {
    nlohmann::json j = nlohmann::json::parse(read_bytes(bake / "manifest.json"));
    j["frames"][2].erase("sky_scale");
    write_bytes(bake / "manifest.json", j.dump());
    expect_refused("frames[2].sky_scale: missing");
}

TEST_F(ImportCli, ManifestWithImpossibleValuesIsRefusedNamingTheKey) {
    const nlohmann::json good = nlohmann::json::parse(read_bytes(bake / "manifest.json"));
    // A probe grid as plan writes one, with one key replaced.
    const auto probes_with = [](const std::string& key, const nlohmann::json& value) {
        nlohmann::json probes = {{"origin", {0, 0, 0}},
                                 {"spacing_m", {1, 1, 1}},
                                 {"counts", {2, 2, 2}},
                                 {"tile", {kProbeTileWidth, kProbeTileHeight}}};
        probes[key] = value;
        return probes;
    };
    for (const auto& [key, value, expected] :
         std::vector<std::tuple<std::string, nlohmann::json, std::string>>{
             {"date", "2024-02-30", "date: no such day: 2024-02-30 (2024-02 has 29 days)"},
             {"date", "21/06/2024", "date: must be YYYY-MM-DD, got \"21/06/2024\""},
             {"samples", -3, "samples: must be >= 1, got -3"},
             {"bounces", -1, "bounces: must be >= 0, got -1"},
             {"mode", "cubemap", "height: a cubemap bake's images are strips of six square faces"},
             {"mode", "lightmap", "mode: must be screen, cubemap or atlas, got \"lightmap\""},
             {"width", 0, "width: must be > 0"},
             {"/location/latitude_deg", 91, "location.latitude_deg: outside [-90, 90]"},
             {"/location/longitude_deg", -181, "location.longitude_deg: outside [-180, 180]"},
             {"/frames/0/minute", -5, "frames[0].minute: outside [0, 1440)"},
             {"/frames/0/sun_elevation_deg", 95, "frames[0].sun_elevation_deg: outside [-91, 91]"},
             {"/frames/0/sun_azimuth_deg", 360, "frames[0].sun_azimuth_deg: outside [0, 360)"},
             {"/frames/0/sky_scale", -0.5, "frames[0].sky_scale: must be >= 0"},
             {"/frames/0/sky_scale", "0.5", "frames[0].sky_scale: must be a number"},
             {"/frames/0/render_seconds", -1, "frames[0].render_seconds: must be >= 0"},
             {"sky_irradiance", {1, -1, 0}, "sky_irradiance: must be >= 0"},
             {"scene", 5, "scene: must be a string"},
             // A pack made from it would carry these, and the pack's reader refuses them.
             {"camera",
              "View\x7f"
              "Camera",
              "camera: holds a control character (\"View\\u007fCamera\")"},
             {"/frames/0/gi", "gi/0000\n.exr",
              "frames[0].gi: holds a control character (\"gi/0000\\n.exr\")"},
             {"location", 3, "location: must be an object"},
             {"frames", nlohmann::json::object(), "frames: must be an array"},
             {"/frames/3", 7, "frames[3]: must be an object"},
             {"atlas_texels_per_meter", 0, "atlas_texels_per_meter: must be > 0"},
             {"height", 0, "height: must be > 0"},
             {"frames", nlohmann::json::array(), "frames: empty, nothing to import"},
             {"mode", "atlas",
              "atlas_scene: missing (an atlas bake names the scene it baked through, with its "
              "lightmap UVs; rerun sunlapse bake to write it)"},
             {"probes", 3, "probes: must be an object"},
             {"probes", probes_with("counts", {1, 1}),
              "probes: counts must be 3 integers and tile 2"},
             {"probes", probes_with("spacing_m", {1, 0, 1}), "probes.spacing_m: must be > 0"},
             {"probes", probes_with("counts", {64, 64, 2}),
              "probes.counts: 8192 probes, more than 4096"},
             // A good grid, and frames baked without it.
             {"probes", probes_with("counts", {2, 2, 2}),
              "frame 0 (minute 600, 10:00): no probe file named, though the manifest has a probe "
              "grid "
              "(bake again to render the probes)"},
             {"", nlohmann::json::array(), "(top level): must be a JSON object"}}) {
        SCOPED_TRACE(key);
        nlohmann::json j = good;
        // A plain key, or a JSON pointer into the manifest ("" the whole of it).
        j[nlohmann::json::json_pointer(key.empty() || key[0] == '/' ? key : "/" + key)] = value;
        write_bytes(bake / "manifest.json", j.dump());
        expect_refused("manifest.json: " + expected);
    }
}

// Frames that name no files: a manifest planned and never baked, and an
// atlas bake whose atlas scene is gone (the frames are its UVs' only).
TEST_F(ImportCli, ABakeWithNothingRenderedOrWithoutItsAtlasSceneIsNamed) {
    nlohmann::json j = nlohmann::json::parse(read_bytes(bake / "manifest.json"));
    const nlohmann::json good = j;
    for (nlohmann::json& frame : j["frames"]) frame["direct"] = frame["gi"] = "";
    write_bytes(bake / "manifest.json", j.dump());
    expect_refused("manifest.json: no frame names its direct and gi files (not baked yet?)");

    j = good;
    j["mode"] = "atlas";
    j["atlas_scene"] = "scene_atlas.glb";
    write_bytes(bake / "manifest.json", j.dump());
    expect_refused((bake / "scene_atlas.glb").string() +
                   ": missing: the atlas scene the frames were baked through (manifest "
                   "atlas_scene); rerun sunlapse bake to bake it again");
}

// Light no renderer writes: the float Gram matrix overflowed, and the import
// ran its closed loop to blame half storage and the pack's coefficients.
TEST_F(ImportCli, LightBeyondAnyRendererIsRefusedNamingThePixel) {
    Image gi = read_image(bake / "gi" / "0003.exr");
    gi.at(4, 2, 1) = 1e20f;
    write_exr(bake / "gi" / "0003.exr", gi);
    expect_refused("frame 3 (minute 630, 10:30): gi file " + (bake / "gi/0003.exr").string() +
                   ": 1e+20 at x 4, y 2 is beyond any light a renderer writes (1e+15)");
}

TEST_F(ImportCli, MissingFile) {
    fs::remove(bake / "gi" / "0002.exr");
    expect_refused("frame 2 (minute 620, 10:20): gi file " + (bake / "gi/0002.exr").string() +
                   ": missing");
    // The sky is no frame (this said "sky: sky file").
    fs::remove(bake / "sky.exr");
    expect_refused("sunlapse: error: sky file " + (bake / "sky.exr").string() + ": missing\n");
}

TEST_F(ImportCli, UnreadableFile) {
    write_bytes(bake / "direct" / "0003.exr", "this is not an EXR file");
    expect_refused("frame 3 (minute 630, 10:30): direct file " +
                   (bake / "direct/0003.exr").string() + ": unreadable");
}

TEST_F(ImportCli, TruncatedFile) {
    const std::string bytes = read_bytes(bake / "gi" / "0001.exr");
    write_bytes(bake / "gi" / "0001.exr", bytes.substr(0, bytes.size() / 2));
    expect_refused("frame 1 (minute 610, 10:10): gi file " + (bake / "gi/0001.exr").string() +
                   ": unreadable");
}

TEST_F(ImportCli, WrongSize) {
    write_exr(bake / "gi" / "0004.exr", Image(16, 12, 3, 0.5f));
    expect_refused("frame 4 (minute 640, 10:40): gi file " + (bake / "gi/0004.exr").string() +
                   ": size 16x12, expected 32x24");
}

TEST_F(ImportCli, MissingChannels) {
    // Rename the R, G, B channels of one file to U, V, W (same order, so the
    // file stays valid): the channel list follows "channels\0chlist\0" and a
    // 4-byte size; each entry is a name, its NUL and 16 bytes.
    std::string bytes = read_bytes(bake / "direct" / "0001.exr");
    const std::string key("channels\0chlist\0", 16);
    const std::size_t at = bytes.find(key);
    ASSERT_NE(at, std::string::npos);
    const std::size_t first = at + key.size() + 4;
    ASSERT_EQ(bytes[first], 'B');
    bytes[first] = 'U';
    bytes[first + 18] = 'V';
    bytes[first + 36] = 'W';
    write_bytes(bake / "direct" / "0001.exr", bytes);
    expect_refused("frame 1 (minute 610, 10:10): direct file " +
                   (bake / "direct/0001.exr").string() + ": missing R, G, B channels");
}

TEST_F(ImportCli, NonFinitePixelsAreRefusedThenFixed) {
    Image gi = read_image(bake / "gi" / "0005.exr");
    gi.at(5, 2, 1) = std::nanf("");
    gi.at(7, 2, 0) = INFINITY;
    gi.at(1, 9, 2) = -INFINITY;
    write_exr(bake / "gi" / "0005.exr", gi);
    expect_refused("frame 5 (minute 650, 10:50): gi file " + (bake / "gi/0005.exr").string() +
                   ": 3 non-finite pixels, first at x 5, y 2 (--fix-nonfinite zeroes them)");

    const test::RunResult r =
        test::run_cli("import '" + bake.string() + "' -o '" + pack.string() + "' --fix-nonfinite");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("zeroed 3 non-finite pixels, first at x 5, y 2"), std::string::npos)
        << r.output;
    EXPECT_TRUE(fs::exists(pack));
}

TEST_F(ImportCli, FrameNamingOnlyOneFile) {
    nlohmann::json j = nlohmann::json::parse(read_bytes(bake / "manifest.json"));
    j["frames"][3]["gi"] = "";
    write_bytes(bake / "manifest.json", j.dump());
    expect_refused((bake / "manifest.json").string() +
                   ": frame 3 (minute 630, 10:30): names no gi file, though a frame is rendered "
                   "with both (rerun sunlapse bake)");
}

// A frame that is not rendered is interpolated from rendered frames on both
// sides within its sunlit run (an adaptive bake); at a run's end there is
// none on one side: an unfinished bake, refused naming the frame.
TEST_F(ImportCli, ASunlitRunMustBeginAndEndWithARenderedFrame) {
    const nlohmann::json good = nlohmann::json::parse(read_bytes(bake / "manifest.json"));
    ASSERT_GT(good["frames"][0]["sun_irradiance"][1].get<double>(), 0) << "a sunlit day";
    for (const auto& [frame, expected] : std::vector<std::pair<int, std::string>>{
             {0,
              "frame 0 (minute 600, 10:00): the sun is up but the frame is not rendered, and "
              "it begins its sunlit run"},
             {5,
              "frame 5 (minute 650, 10:50): the sun is up but the frame is not rendered, and "
              "it ends its sunlit run"}}) {
        nlohmann::json j = good;
        j["frames"][frame]["direct"] = j["frames"][frame]["gi"] = "";
        write_bytes(bake / "manifest.json", j.dump());
        expect_refused(expected);
    }
    nlohmann::json j = good;
    j["frames"][2]["direct"] = j["frames"][2]["gi"] = "";
    write_bytes(bake / "manifest.json", j.dump());
    const test::RunResult r = import("--quality none --components 2");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("1 sunlit frame was not rendered (an adaptive bake): interpolated "
                            "from its rendered neighbours"),
              std::string::npos)
        << r.output;
}

TEST_F(ImportCli, ManifestWithoutItsSky) {
    nlohmann::json j = nlohmann::json::parse(read_bytes(bake / "manifest.json"));
    j["sky"] = "";
    write_bytes(bake / "manifest.json", j.dump());
    expect_refused((bake / "manifest.json").string() +
                   ": sky: empty, the sky is not rendered yet (rerun sunlapse bake)");
}

TEST_F(ImportCli, BadMaxFailing) {
    expect_refused("--max-failing: 'lots'", "--max-failing lots");
    // Beyond any image: it overflowed to a negative threshold after the read.
    expect_refused("--max-failing: '1e20' is neither a whole pixel count", "--max-failing 1e20");
    // strtod reads hexadecimal.
    expect_refused("--max-failing: '0x10' is neither a whole pixel count", "--max-failing 0x10");
}

TEST_F(ImportCli, BadBasisTile) {
    expect_refused("--basis-tile: must be 1 to 4096 pixels, got 0", "--basis-tile 0");
    expect_refused("--basis-tile: must be 1 to 4096 pixels, got -16", "--basis-tile -16");
    // The tile count overflowed to none: a crash (SIGSEGV) after the closed loop.
    expect_refused("--basis-tile: must be 1 to 4096 pixels, got 2147483647",
                   "--basis-tile 2147483647");
    // Not a number, or not a mode: CLI11's own usage line, naming the option.
    for (const char* extra :
         {"--basis-tile sixteen", "--basis-sparsity dense", "--judge-skipped maybe"}) {
        const test::RunResult r =
            test::run_cli("import '" + bake.string() + "' -o '" + pack.string() + "' " + extra);
        EXPECT_EQ(r.exit_code, 2) << r.output;
        const std::string option = std::string(extra).substr(0, std::string(extra).find(' '));
        EXPECT_NE(r.output.find(option), std::string::npos) << r.output;
        EXPECT_FALSE(fs::exists(pack));
    }
}

TEST_F(ImportCli, BadBoostAndSkyStorage) {
    expect_refused("--sky-storage quantized: needs --basis-storage quantized or diffused",
                   "--sky-storage quantized");
    expect_refused("--boost-failing: must be a whole number from 0 to 16, got '17'",
                   "--boost-failing 17");
    expect_refused("--boost-failing: must be a whole number from 0 to 16, got '-1'",
                   "--boost-failing -1");
    expect_refused("--boost-after: must be a whole number >= 0, got '-2'", "--boost-after -2");
    // Not a mode: CLI11's own words, naming the option.
    expect_refused("--sky-storage: png not in {quantized,half}", "--sky-storage png");
}

// Numbers out of range, NaN, words for numbers and empty values: one line
// each, naming the option and what it got, before the bake is read.
TEST_F(ImportCli, OptionErrorsAreOneLineNamingTheOptionAndTheValue) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"--components 0", "--components: must be a whole number >= 1, got '0'"},
        {"--components three", "--components: must be a whole number >= 1, got 'three'"},
        {"--sparsity-start nan", "--sparsity-start: must be a number from 0 to 1, got 'nan'"},
        {"--fov nan", "--fov: must be a number from 0.01 to 179, got 'nan'"},
        {"--variance 2", "--variance: must be a number from 1e-09 to 1, got '2'"},
        {"--denoise-search 65", "--denoise-search: must be a whole number from 0 to 64, got '65'"},
        {"--max-failing ''", "--max-failing: the value is empty"},
    };
    for (const auto& [extra, expected] : cases) {
        SCOPED_TRACE(extra);
        const test::RunResult r =
            test::run_cli("import '" + bake.string() + "' -o '" + pack.string() + "' " + extra);
        EXPECT_EQ(r.exit_code, 2) << r.output;
        EXPECT_EQ(r.output, "sunlapse: error: " + expected + " (see 'sunlapse import --help')\n");
        EXPECT_FALSE(fs::exists(pack));
    }
}

// -o must not replace the bake it reads: its manifest (not a .exr), or an
// image the manifest names (left byte for byte as it was).
TEST_F(ImportCli, OutputOverTheBakesOwnFilesIsRefused) {
    const fs::path gi = bake / "gi" / "0002.exr";
    const std::string before = read_bytes(gi);
    for (const auto& [out, expected] : std::vector<std::pair<fs::path, std::string>>{
             {bake / "manifest.json", "must be a .exr file"},
             {gi, "is one of the bake's files (gi/0002.exr); write the output elsewhere"},
             {bake / "gi", "is a folder, not a file"}}) {
        const test::RunResult r =
            test::run_cli("import '" + bake.string() + "' -o '" + out.string() + "'");
        EXPECT_EQ(r.exit_code, 2) << r.output;
        EXPECT_NE(r.output.find("sunlapse: error: -o " + out.string() + ": " + expected),
                  std::string::npos)
            << r.output;
    }
    EXPECT_EQ(read_bytes(gi), before);
    EXPECT_TRUE(nlohmann::json::accept(read_bytes(bake / "manifest.json")));
}

// A report that cannot be written leaves no pack, and a pack already there
// as it was: its folder is made before any work, and the pack waits under a
// temporary name until the report is written. (A report file that could not
// be written, here a folder holding its name, left the pack written, and
// exit 2.)
TEST_F(ImportCli, AReportThatCannotBeWrittenLeavesNoPack) {
    std::ofstream(dir / "afile") << "in the way";
    expect_refused(
        "--report " + (dir / "afile").string() + ": cannot make the folder: Not a directory",
        "--report '" + (dir / "afile").string() + "'");
    const fs::path report = dir / "report";
    fs::create_directories(report / "report.json" / "kept");
    expect_refused((report / "report.json").string() + ": cannot rename into place: Is a directory",
                   "--quality none --components 1 --report '" + report.string() + "'");
    std::vector<std::string> left;
    for (const fs::directory_entry& e : fs::directory_iterator(dir))
        left.push_back(e.path().filename().string());
    std::sort(left.begin(), left.end());
    EXPECT_EQ(left, (std::vector<std::string>{"afile", "bake", "report"})) << "a staged pack left";

    ASSERT_EQ(import("--quality none --components 1").exit_code, 0);
    const std::string good = read_bytes(pack);
    for (const fs::path& bad : {dir / "afile" / "report", report}) {
        const test::RunResult r =
            import("--quality none --components 2 --report '" + bad.string() + "'");
        EXPECT_EQ(r.exit_code, 2) << r.output;
        EXPECT_EQ(read_bytes(pack), good) << bad;
    }
}

// A refused import leaves no --report folder behind, however deep; one that
// was there stays. The pack's own name as the report's folder is refused
// before any work (it failed at the end, leaving an empty folder).
TEST_F(ImportCli, ARefusedImportLeavesNoReportFolder) {
    const fs::path deep = dir / "r" / "deep";
    expect_refused("--max-failing: 'lots'", "--max-failing lots --report '" + deep.string() + "'");
    EXPECT_FALSE(fs::exists(dir / "r"));
    expect_refused("--sky-storage quantized: needs",
                   "--sky-storage quantized --report '" + deep.string() + "'");
    EXPECT_FALSE(fs::exists(dir / "r"));
    fs::create_directories(dir / "kept");
    expect_refused("--max-failing: 'lots'",
                   "--max-failing lots --report '" + (dir / "kept" / "new").string() + "'");
    EXPECT_TRUE(fs::is_directory(dir / "kept"));
    EXPECT_FALSE(fs::exists(dir / "kept" / "new"));

    expect_refused(
        "--report " + pack.string() + ": is the pack's -o; give the report a folder of its own",
        "--report '" + pack.string() + "'");
}

// A name whose temporaries are past a file system's 255 bytes failed only
// when the pack was written, after the whole import.
TEST_F(ImportCli, AnOutputNameTooLongForItsTemporariesIsRefusedFirst) {
    const fs::path long_name = dir / (std::string(246, 'a') + ".exr");
    const test::RunResult r =
        test::run_cli("import '" + bake.string() + "' -o '" + long_name.string() + "'");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(r.output, "sunlapse: error: -o " + long_name.string() +
                            ": the file name is 250 bytes; at most 200 (its temporaries, written "
                            "beside it, are longer)\n");
}

// A frame that half floats cannot hold (one pixel at 1e7, past half's
// 65504) stays visibly different however K and the keyframes grow: the
// import says so and exits 1, pointing to the report, or to --report when
// there is none (it pointed to "the report" that was never written).
TEST_F(ImportCli, AFrameThePackCannotHoldEndsWithExitOneAndSaysWhereToLook) {
    test::SyntheticDay day = small_day();
    const auto smooth = day.indirect;
    day.indirect = [smooth](int f) {
        Image image = smooth(f);
        if (f == 3) image.at(7, 5, 0) = 1e7f;
        return image;
    };
    fs::remove_all(bake);
    test::write_synthetic_bake(bake, day);
    test::RunResult r = import();
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("sunlapse import: warning: some frames remain visibly different "
                            "(--report DIR shows which)\n"),
              std::string::npos)
        << r.output;
    EXPECT_TRUE(fs::exists(pack));  // the smallest pack found, as with a report
    const fs::path report = dir / "report";
    r = import("--report '" + report.string() + "'");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("sunlapse import: warning: some frames remain visibly different (see " +
                            (report / "index.html").string() + ")\n"),
              std::string::npos)
        << r.output;
}

// GI below direct beyond noise means the two renders do not belong together;
// the note says how much, and where GI is nowhere above direct, says that
// (it printed a percentage of 37 digits, divided by 1e-30).
TEST_F(ImportCli, GiBelowDirectIsNotedInWordsAPersonCanRead) {
    const Image gi = read_image(bake / "gi" / "0002.exr");
    write_exr(bake / "direct" / "0002.exr", Image(gi.width, gi.height, 3, 5.0f));
    Image half_over = read_image(bake / "direct" / "0004.exr");
    const Image gi4 = read_image(bake / "gi" / "0004.exr");
    // Direct 0.1 above GI over the left half: as much negative energy as
    // the left half's 0.1 x 3 channels x 16 x 24 pixels against what is left.
    for (int y = 0; y < half_over.height; ++y)
        for (int x = 0; x < half_over.width / 2; ++x)
            for (int c = 0; c < 3; ++c) half_over.at(x, y, c) = gi4.at(x, y, c) + 0.1f;
    write_exr(bake / "direct" / "0004.exr", half_over);
    const test::RunResult r = import("--quality none --components 1");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("frame 2 (minute 620, 10:20): GI is below direct for 2304 values (and "
                            "nowhere above it): do the direct and GI renders match?"),
              std::string::npos)
        << r.output;
    const auto at = r.output.find(
        "frame 4 (minute 640, 10:40): GI is below direct for 1152 "
        "values (negative energy ");
    ASSERT_NE(at, std::string::npos) << r.output;
    const std::string percent = r.output.substr(at, r.output.find('\n', at) - at);
    EXPECT_NE(percent.find("% of the positive): do the direct and GI renders match?"),
              std::string::npos)
        << percent;
    EXPECT_EQ(percent.find("e+"), std::string::npos) << percent;
}

// unpack writes an .exr, and never over the pack it reads.
TEST_F(ImportCli, UnpackRefusesToReplaceItsPackOrWriteAnotherFormat) {
    ASSERT_EQ(test::run_cli("import '" + bake.string() + "' -o '" + pack.string() + "'").exit_code,
              0);
    const std::string good = read_bytes(pack);
    for (const auto& [out, expected] : std::vector<std::pair<fs::path, std::string>>{
             {pack, "is the input pack; write the output elsewhere"},
             {dir / "m625.png", "must be a .exr file"}}) {
        const test::RunResult r =
            test::run_cli("unpack '" + pack.string() + "' --minute 625 -o '" + out.string() + "'");
        EXPECT_EQ(r.exit_code, 2) << r.output;
        EXPECT_EQ(r.output, "sunlapse: error: -o " + out.string() + ": " + expected + "\n");
    }
    EXPECT_EQ(read_bytes(pack), good);
    EXPECT_FALSE(fs::exists(dir / "m625.png"));
}

TEST_F(ImportCli, NotABakeFolder) {
    const test::RunResult r =
        test::run_cli("import '" + (dir / "nothing").string() + "' -o '" + pack.string() + "'");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("nothing: not a bake folder (no such folder)"), std::string::npos)
        << r.output;
    std::ofstream(dir / "afile") << "not a folder";
    const test::RunResult file =
        test::run_cli("import '" + (dir / "afile").string() + "' -o '" + pack.string() + "'");
    EXPECT_EQ(file.exit_code, 2);
    EXPECT_NE(file.output.find("afile: not a bake folder (a file, not a folder)"),
              std::string::npos)
        << file.output;
}

TEST_F(ImportCli, ReportHasEveryPart) {
    const fs::path report = dir / "report";
    const test::RunResult r = test::run_cli("import '" + bake.string() + "' -o '" + pack.string() +
                                            "' --report '" + report.string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    for (const char* name : {"report.json", "variance.svg", "keyframes_per_hour.svg", "error.svg",
                             "worst_frame.png", "index.html"})
        EXPECT_TRUE(fs::exists(report / name)) << name;
    const nlohmann::json j = nlohmann::json::parse(read_bytes(report / "report.json"));
    ASSERT_EQ(j.at("frames").size(), 6u);
    EXPECT_TRUE(j.at("frames")[0].at("keyframe").get<bool>());  // a day's first frame is always one
    EXPECT_EQ(j.at("sizes").at("pack_bytes").get<std::uint64_t>(), fs::file_size(pack));
    EXPECT_GT(j.at("sizes").at("raw_float_bytes").get<std::uint64_t>(), 0u);
    EXPECT_TRUE(j.at("timings_seconds").contains("closed loop"));
    // The tile-sparse basis: its rounds, and the map of K_j when applied.
    const nlohmann::json& sparsity = j.at("basis_sparsity");
    if (sparsity.at("applied").get<bool>()) {
        EXPECT_FALSE(sparsity.at("iterations").empty());
        EXPECT_TRUE(fs::exists(report / "basis_tiles.png"));
        EXPECT_EQ(sparsity.at("judge"), "frames");  // the default --sparsity-judge
    } else {
        EXPECT_FALSE(sparsity.at("reason_off").get<std::string>().empty());
    }
    EXPECT_FALSE(j.at("per_component").empty());
    EXPECT_EQ(j.at("skipped_frames_judged"), 0);  // a uniform bake skips none
    // Nor has it an adaptive bake's picture to show.
    EXPECT_FALSE(fs::exists(report / "adaptive_bake.svg"));
    EXPECT_EQ(read_bytes(report / "index.html").find("The adaptive bake"), std::string::npos);
}

}  // namespace
}  // namespace sunlapse
