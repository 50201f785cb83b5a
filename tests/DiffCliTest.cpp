// `sunlapse diff`: exit codes, the one-line and --json outputs, the failure
// map, HDR input through the tone map, and every error as one clear line.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "sunlapse/image.h"
#include "sunlapse/pdiff.h"
#include "sunlapse/tonemap.h"
#include "test_support.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

std::string quoted(const fs::path& p) {
    return "'" + p.string() + "'";
}

// 8-bit grey 0.5 everywhere; `changed` has a 64x64 square at 0.6 (a step
// the metric sees over the square's core, see PdiffTest).
Image grey_image(bool changed) {
    Image image(128, 96, 3, float(std::lround(0.5 * 255)) / 255.0f);
    if (changed)
        for (int y = 16; y < 80; ++y)
            for (int x = 32; x < 96; ++x)
                for (int c = 0; c < 3; ++c) image.at(x, y, c) = float(153) / 255.0f;
    return image;
}

struct Pair {
    fs::path a, b;
};

Pair write_pair(const fs::path& dir) {
    Pair p{dir / "a.png", dir / "b.png"};
    write_png(p.a, grey_image(false));
    write_png(p.b, grey_image(true));
    return p;
}

long lines_in(const std::string& text) {
    return std::count(text.begin(), text.end(), '\n');
}

TEST(DiffCli, IdenticalImagesPassWithExitZero) {
    const Pair p = write_pair(test::scratch_dir());
    const auto r = run_cli("diff " + quoted(p.a) + " " + quoted(p.a));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.output, "PASS: 0 of 12288 pixels fail (threshold 100)\n");
}

TEST(DiffCli, VisibleDifferenceFailsWithExitOneAndTheLibrarysCount) {
    const Pair p = write_pair(test::scratch_dir());
    const PdiffResult expected = perceptual_diff(read_image(p.a), read_image(p.b), {});
    ASSERT_GE(expected.pixels_failed, 100) << "the test pair must fail by default";
    const auto r = run_cli("diff " + quoted(p.a) + " " + quoted(p.b));
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_EQ(r.output, "FAIL: " + std::to_string(expected.pixels_failed) +
                            " of 12288 pixels fail (threshold 100)\n");
    // A threshold above the count passes (PASS when strictly fewer fail).
    const std::string above = std::to_string(expected.pixels_failed + 1);
    const auto pass = run_cli("diff " + quoted(p.a) + " " + quoted(p.b) + " --threshold " + above);
    EXPECT_EQ(pass.exit_code, 0) << pass.output;
    EXPECT_EQ(pass.output, "PASS: " + std::to_string(expected.pixels_failed) +
                               " of 12288 pixels fail (threshold " + above + ")\n");
    const auto at = run_cli("diff " + quoted(p.a) + " " + quoted(p.b) + " --threshold " +
                            std::to_string(expected.pixels_failed));
    EXPECT_EQ(at.exit_code, 1) << at.output;
}

TEST(DiffCli, OptionsReachTheMetric) {
    const Pair p = write_pair(test::scratch_dir());
    PdiffOptions options;
    options.fov_degrees = 20;
    options.gamma = 1.8;
    options.luminance_cd_m2 = 300;
    options.color_factor = 0.5;
    options.luminance_only = true;
    const PdiffResult expected = perceptual_diff(read_image(p.a), read_image(p.b), options);
    const auto r = run_cli("diff " + quoted(p.a) + " " + quoted(p.b) +
                           " --fov 20 --gamma 1.8 --luminance 300 --colorfactor 0.5 "
                           "--luminance-only --json");
    ASSERT_EQ(lines_in(r.output), 1) << r.output;
    const auto j = nlohmann::json::parse(r.output);
    EXPECT_EQ(j["pixels_failed"], expected.pixels_failed);
    EXPECT_EQ(j["fov_degrees"], 20.0);
    EXPECT_EQ(j["gamma"], 1.8);
    EXPECT_EQ(j["luminance_cd_m2"], 300.0);
    EXPECT_EQ(j["color_factor"], 0.5);
    EXPECT_EQ(j["luminance_only"], true);
}

TEST(DiffCli, JsonHasVerdictCountsAndThreshold) {
    const Pair p = write_pair(test::scratch_dir());
    const PdiffResult expected = perceptual_diff(read_image(p.a), read_image(p.b), {});
    const auto r = run_cli("diff " + quoted(p.a) + " " + quoted(p.b) + " --json");
    EXPECT_EQ(r.exit_code, 1);
    ASSERT_EQ(lines_in(r.output), 1) << r.output;
    const auto j = nlohmann::json::parse(r.output);
    EXPECT_EQ(j["verdict"], "FAIL");
    EXPECT_EQ(j["pixels_failed"], expected.pixels_failed);
    EXPECT_EQ(j["pixels"], 12288);
    EXPECT_EQ(j["threshold_pixels"], 100);
    EXPECT_TRUE(j["exposure"].is_null());  // PNG: no tone map
    EXPECT_TRUE(j["failure_map"].is_null());
}

// A Linux file name is bytes; JSON text is UTF-8. Such a name was an
// internal error (exit 3) that lost the verdict; its bytes print as U+FFFD.
TEST(DiffCli, JsonNamesAFileWhoseNameIsNotUtf8) {
    const fs::path dir = test::scratch_dir();
    const Pair p = write_pair(dir);
    const fs::path latin1 = dir / "b_\xe4.png";
    fs::copy_file(p.b, latin1);
    const auto r = run_cli("diff " + quoted(p.a) + " " + quoted(latin1) + " --json");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    const auto j = nlohmann::json::parse(r.output);
    EXPECT_EQ(j["verdict"], "FAIL");
    EXPECT_EQ(j["b"], (dir / "b_\xef\xbf\xbd.png").string());
}

TEST(DiffCli, FailureMapShowsFailuresInRedOverGrey) {
    const fs::path dir = test::scratch_dir();
    const Pair p = write_pair(dir);
    const fs::path map = dir / "map.png";
    const auto r =
        run_cli("diff " + quoted(p.a) + " " + quoted(p.b) + " -o " + quoted(map) + " --json");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    const auto j = nlohmann::json::parse(r.output);
    EXPECT_EQ(j["failure_map"], map.string());
    const Image picture = read_image(map);
    ASSERT_EQ(picture.width, 128);
    ASSERT_EQ(picture.height, 96);
    long red = 0, grey = 0;
    for (int y = 0; y < picture.height; ++y)
        for (int x = 0; x < picture.width; ++x) {
            const float r0 = picture.at(x, y, 0), g0 = picture.at(x, y, 1),
                        b0 = picture.at(x, y, 2);
            if (r0 == 1.0f && g0 == 0.0f && b0 == 0.0f)
                ++red;
            else if (r0 == g0 && g0 == b0)
                ++grey;
        }
    EXPECT_EQ(red, j["pixels_failed"].get<long>());
    EXPECT_EQ(red + grey, 128 * 96);  // every pixel is a mark or grey
    // No temporary left beside it (written atomically).
    long files = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
    EXPECT_EQ(files, 3);
}

TEST(DiffCli, HdrInputsAreToneMappedWithOneExposure) {
    const fs::path dir = test::scratch_dir();
    // Two flat halves (0.2 and 1.0, linear): away from the edge every band
    // is flat, so the doubled light fails there (see PdiffTest's grey step).
    Image linear(128, 96, 3, 0.2f);
    for (int y = 0; y < 96; ++y)
        for (int x = 64; x < 128; ++x)
            for (int c = 0; c < 3; ++c) linear.at(x, y, c) = 1.0f;
    Image brighter = linear;
    for (float& v : brighter.pixels) v *= 2.0f;
    write_exr(dir / "a.exr", linear);
    write_exr(dir / "b.exr", brighter);
    const auto same =
        run_cli("diff " + quoted(dir / "a.exr") + " " + quoted(dir / "a.exr") + " --json");
    EXPECT_EQ(same.exit_code, 0) << same.output;
    const auto j = nlohmann::json::parse(same.output);
    // Automatic exposure comes from the first image. 1e-5: JSON float print.
    EXPECT_NEAR(j["exposure"].get<double>(), auto_exposure(linear), 1e-5);
    // Twice the light under the first image's exposure is plainly visible;
    // the same exposure for both is what keeps it visible.
    const auto brighter_run =
        run_cli("diff " + quoted(dir / "a.exr") + " " + quoted(dir / "b.exr") + " --json");
    EXPECT_EQ(brighter_run.exit_code, 1) << brighter_run.output;
    const auto given = run_cli("diff " + quoted(dir / "a.exr") + " " + quoted(dir / "b.exr") +
                               " --exposure 0.5 --json");
    const auto jg = nlohmann::json::parse(given.output);
    EXPECT_EQ(jg["exposure"], 0.5);
    const PdiffResult expected =
        perceptual_diff(display_from_linear(linear, 0.5f), display_from_linear(brighter, 0.5f), {});
    EXPECT_EQ(jg["pixels_failed"], expected.pixels_failed);
}

// Every error: exit 2, exactly one line, naming what is wrong.
void expect_error(const std::string& args, const std::string& message) {
    const auto r = run_cli("diff " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_EQ(lines_in(r.output), 1) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos)
        << args << "\nwanted: " << message << "\ngot:    " << r.output;
}

TEST(DiffCli, DifferentSizesNameBothFilesAndSizes) {
    const fs::path dir = test::scratch_dir();
    write_png(dir / "small.png", Image(20, 10, 3, 0.5f));
    write_png(dir / "large.png", Image(32, 24, 3, 0.5f));
    expect_error(
        quoted(dir / "small.png") + " " + quoted(dir / "large.png"),
        "sunlapse: error: diff: the images differ in size: " + (dir / "small.png").string() +
            " is 20x10, " + (dir / "large.png").string() + " is 32x24");
}

TEST(DiffCli, UnreadableCorruptAndUnknownFilesAreNamed) {
    const fs::path dir = test::scratch_dir();
    const Pair p = write_pair(dir);
    expect_error(quoted(dir / "missing.png") + " " + quoted(p.b),
                 (dir / "missing.png").string() + ": no such file");
    expect_error(quoted(dir) + " " + quoted(p.b), dir.string() + ": is a folder, not an image");
    { std::ofstream(dir / "corrupt.png") << "not a png at all"; }
    expect_error(quoted(p.a) + " " + quoted(dir / "corrupt.png"),
                 (dir / "corrupt.png").string() + ": not a readable PNG");
    { std::ofstream(dir / "corrupt.exr") << "not an exr either"; }
    expect_error(quoted(dir / "corrupt.exr") + " " + quoted(p.b),
                 (dir / "corrupt.exr").string() + ": unreadable EXR");
    { std::ofstream(dir / "image.tga") << "whatever"; }
    expect_error(quoted(dir / "image.tga") + " " + quoted(p.b),
                 (dir / "image.tga").string() + ": unknown image format '.tga'");
}

TEST(DiffCli, BadOptionValuesAreRefused) {
    const Pair p = write_pair(test::scratch_dir());
    const std::string files = quoted(p.a) + " " + quoted(p.b);
    expect_error(files + " --fov 0", "field of view 0 degrees is outside (0, 180)");
    expect_error(files + " --fov 180", "field of view 180 degrees is outside (0, 180)");
    expect_error(files + " --fov -10", "field of view -10 degrees is outside (0, 180)");
    expect_error(files + " --gamma 0", "gamma 0 must be greater than 0");
    expect_error(files + " --gamma -1", "gamma -1 must be greater than 0");
    expect_error(files + " --luminance 0", "white luminance 0 cd/m2 must be greater than 0");
    expect_error(files + " --luminance -5", "white luminance -5 cd/m2 must be greater than 0");
    expect_error(files + " --threshold -1", "threshold -1 pixels is negative");
    expect_error(files + " --colorfactor -0.5", "colour factor -0.5 must be 0 or more");
    expect_error(files + " --exposure 0", "diff: --exposure 0 must be a positive number");
    expect_error(files + " -o map.jpg", "diff: the failure map map.jpg must be a .png file");
}

// The failure map never replaces an image it was made from.
TEST(DiffCli, TheFailureMapNeverReplacesAnInput) {
    const Pair p = write_pair(test::scratch_dir());
    const Image before = read_image(p.a);
    expect_error(quoted(p.a) + " " + quoted(p.b) + " -o " + quoted(p.a),
                 "-o " + p.a.string() + ": is the first image; write the output elsewhere");
    expect_error(quoted(p.a) + " " + quoted(p.b) + " -o " + quoted(p.b),
                 "-o " + p.b.string() + ": is the second image; write the output elsewhere");
    EXPECT_EQ(read_image(p.a).pixels, before.pixels);
}

TEST(DiffCli, BadOptionsFailBeforeAnyFileIsRead) {
    // The option is named even when the files do not exist.
    expect_error("nowhere-a.png nowhere-b.png --gamma 0", "gamma 0 must be greater than 0");
}

}  // namespace
}  // namespace sunlapse
