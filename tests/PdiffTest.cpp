// Yee's perceptual metric (importer/include/sunlapse/pdiff.h): the reference
// tool's conformance table, the two test paths (luminance and colour) apart,
// the identity and one-pixel cases, every refused option, and each part of
// the model checked against its published formula at known points.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "sunlapse/error.h"
#include "sunlapse/image.h"
#include "sunlapse/pdiff.h"
#include "sunlapse/pdiff_parts.h"
#include "test_support.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using test::error_of;

// ---------------------------------------------------------------------------
// Conformance with the reference tool (perceptualdiff 2.1).

struct ConformanceRow {
    std::string a, b, flags, verdict;
    long pixels_failed = 0;
};

std::vector<ConformanceRow> read_expected(const fs::path& tsv) {
    std::ifstream in(tsv);
    std::vector<ConformanceRow> rows;
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        std::istringstream fields(line);
        ConformanceRow row;
        std::string count;
        std::getline(fields, row.a, '\t');
        std::getline(fields, row.b, '\t');
        std::getline(fields, row.flags, '\t');
        std::getline(fields, row.verdict, '\t');
        std::getline(fields, count, '\t');
        row.pixels_failed = std::stol(count);
        rows.push_back(row);
    }
    return rows;
}

// The reference's flags as our options (the table uses one flag a row).
PdiffOptions options_from_flags(const std::string& flags) {
    PdiffOptions options;
    std::istringstream words(flags);
    std::string flag;
    while (words >> flag) {
        if (flag == "(default)") continue;
        if (flag == "-luminance-only") {
            options.luminance_only = true;
            continue;
        }
        double value = 0;
        words >> value;
        if (flag == "-fov")
            options.fov_degrees = value;
        else if (flag == "-gamma")
            options.gamma = value;
        else if (flag == "-luminance")
            options.luminance_cd_m2 = value;
        else if (flag == "-threshold")
            options.threshold_pixels = long(value);
        else if (flag == "-colorfactor")
            options.color_factor = value;
        else
            ADD_FAILURE() << "unknown flag in expected.tsv: " << flag;
    }
    return options;
}

TEST(Pdiff, ConformsToTheReferenceTable) {
    const fs::path root = test::conformance_dir();
    if (root.empty() || !fs::exists(root / "pdiff" / "expected.tsv"))
        GTEST_SKIP() << "conformance cases not found (../shared/conformance/pdiff next to the "
                        "checkout): the reference table is not checked here";
    const fs::path dir = root / "pdiff";
    const std::vector<ConformanceRow> rows = read_expected(dir / "expected.tsv");
    ASSERT_GE(rows.size(), 60u) << "expected.tsv looks truncated";
    // The table printed here is the one docs/metric.md shows.
    std::cout << "| a | b | flags | expected | ours | difference |\n|---|---|---|---|---|---|\n";
    for (const ConformanceRow& row : rows) {
        const Image a = read_image(dir / row.a);
        const Image b = read_image(dir / row.b);
        const PdiffResult result = perceptual_diff(a, b, options_from_flags(row.flags));
        const std::string verdict = result.pass ? "PASS" : "FAIL";
        std::cout << "| " << row.a << " | " << row.b << " | " << row.flags << " | " << row.verdict
                  << " " << row.pixels_failed << " | " << verdict << " " << result.pixels_failed
                  << " | " << result.pixels_failed - row.pixels_failed << " |\n";
        const std::string where = row.a + " vs " + row.b + " " + row.flags;
        EXPECT_EQ(verdict, row.verdict) << where;
        // The tolerance: our float rounding (separable blur, fast
        // exp/log) moves only pixels that sit on a threshold to the last bit.
        const double tolerance = std::max(2.0, 0.01 * double(row.pixels_failed));
        EXPECT_LE(std::abs(double(result.pixels_failed - row.pixels_failed)), tolerance)
            << where << ": expected " << row.pixels_failed << ", got " << result.pixels_failed;
        EXPECT_EQ(result.pixels, long(a.pixel_count()));
    }
}

// ---------------------------------------------------------------------------
// Whole-metric behaviour on synthetic images.

// A smooth, textured 8-bit image: what a render looks like to the metric.
Image textured_image(int width, int height) {
    Image image(width, height, 3);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            for (int c = 0; c < 3; ++c) {
                const double v = 0.5 + 0.3 * std::sin(0.05 * x + 0.7 * c) * std::cos(0.04 * y);
                image.at(x, y, c) = float(std::lround(v * 255.0)) / 255.0f;
            }
    return image;
}

TEST(Pdiff, IdenticalImagesPassWithNoFailures) {
    const Image a = textured_image(64, 48);
    PdiffOptions options;
    options.threshold_pixels = 0;  // even a threshold no difference can pass
    options.want_failure_map = true;
    const PdiffResult result = perceptual_diff(a, a, options);
    EXPECT_TRUE(result.pass);
    EXPECT_EQ(result.pixels_failed, 0);
    EXPECT_EQ(result.pixels, 64 * 48);
    EXPECT_EQ(result.failure_map, std::vector<std::uint8_t>(64 * 48, 0));
}

TEST(Pdiff, GreyRgbAndOpaqueRgbaOfOneImageAreIdentical) {
    Image grey(16, 8, 1), rgb(16, 8, 3), rgba(16, 8, 4);
    for (std::size_t i = 0; i < grey.pixel_count(); ++i) {
        const float v = float(i % 256) / 255.0f;
        grey.pixels[i] = v;
        for (int c = 0; c < 3; ++c) rgb.pixels[i * 3 + std::size_t(c)] = v;
        for (int c = 0; c < 3; ++c) rgba.pixels[i * 4 + std::size_t(c)] = v;
        rgba.pixels[i * 4 + 3] = 1.0f;
    }
    PdiffOptions options;
    options.threshold_pixels = 0;  // only the identity shortcut can pass
    EXPECT_TRUE(perceptual_diff(grey, rgb, options).pass);
    EXPECT_TRUE(perceptual_diff(rgb, rgba, options).pass);
}

TEST(Pdiff, OnePixelDifferenceInALargeImageFailsThatPixelOnly) {
    const int w = 800, h = 600;
    const Image a = textured_image(w, h);
    Image b = a;
    const int px = 417, py = 233;
    for (int c = 0; c < 3; ++c) b.at(px, py, c) = 1.0f;  // a white speck
    PdiffOptions options;
    options.want_failure_map = true;
    const PdiffResult result = perceptual_diff(a, b, options);
    // Only level 0 of the pyramid holds the speck unblurred, and both tests
    // compare level-0 values, so exactly that pixel can fail.
    EXPECT_EQ(result.pixels_failed, 1);
    EXPECT_TRUE(result.pass);  // 1 < 100
    ASSERT_EQ(result.failure_map.size(), std::size_t(w) * h);
    EXPECT_EQ(result.failure_map[std::size_t(py) * w + px], 1);
    options.threshold_pixels = 1;
    EXPECT_FALSE(perceptual_diff(a, b, options).pass);  // 1 is not fewer than 1
}

TEST(Pdiff, RepeatedCallsGiveTheSameAnswer) {
    // The working planes are reused between calls: stale data must not leak.
    const Image a = textured_image(120, 90);
    Image b = a;
    for (int x = 10; x < 60; ++x) b.at(x, 40, 1) = 0.0f;
    const long first = perceptual_diff(a, b, {}).pixels_failed;
    const Image small = textured_image(30, 20);
    Image small_b = small;
    small_b.at(3, 3, 0) = 0.0f;
    (void)perceptual_diff(small, small_b, {});
    EXPECT_EQ(perceptual_diff(a, b, {}).pixels_failed, first);
    EXPECT_GT(first, 0);
}

// Two images of one grey linear level, the second with a square of colour of
// (to float precision) the same luminance Y: only the colour test can see it.
struct ChromaPair {
    Image a, b;
    long square_pixels;
};

ChromaPair equal_luminance_chroma_pair() {
    const int w = 64, h = 64;
    const float grey = 0.2f;
    // Y row of the Adobe RGB matrix: 0.297361 dR + 0.0752847 dB = 0.
    const float d_red = 0.03f;
    const float d_blue = -d_red * 0.297361f / 0.0752847f;
    const auto encode = [](float linear) { return std::pow(linear, 1.0f / 2.2f); };
    ChromaPair pair{Image(w, h, 3, encode(grey)), Image(w, h, 3, encode(grey)), 0};
    for (int y = 16; y < 48; ++y)
        for (int x = 16; x < 48; ++x) {
            pair.b.at(x, y, 0) = encode(grey + d_red);
            pair.b.at(x, y, 2) = encode(grey + d_blue);
            ++pair.square_pixels;
        }
    return pair;
}

TEST(Pdiff, ColourTestAloneSeesAnEqualLuminanceChange) {
    const ChromaPair pair = equal_luminance_chroma_pair();
    PdiffOptions options;  // white 100 cd/m²: the square adapts to 20 cd/m²
    const PdiffResult colour = perceptual_diff(pair.a, pair.b, options);
    // Delta b* is about 26, so (da² + db²) is far above any factor (<= 10):
    // every pixel of the square fails, and no pixel outside it.
    EXPECT_EQ(colour.pixels_failed, pair.square_pixels);
    options.luminance_only = true;
    EXPECT_EQ(perceptual_diff(pair.a, pair.b, options).pixels_failed, 0);
    options.luminance_only = false;
    options.color_factor = 0.0;
    EXPECT_EQ(perceptual_diff(pair.a, pair.b, options).pixels_failed, 0);
}

TEST(Pdiff, ColourTestIsOffBelowTenCandelas) {
    const ChromaPair pair = equal_luminance_chroma_pair();
    PdiffOptions options;
    options.luminance_cd_m2 = 40;  // the square adapts to 0.2 * 40 = 8 cd/m²: rods
    EXPECT_EQ(perceptual_diff(pair.a, pair.b, options).pixels_failed, 0);
    options.luminance_cd_m2 = 60;  // 12 cd/m²: cones again
    EXPECT_EQ(perceptual_diff(pair.a, pair.b, options).pixels_failed, pair.square_pixels);
}

TEST(Pdiff, LuminanceTestAloneSeesAGreyStep) {
    // A grey square brighter by 20 % (display 0.5 -> 0.6: 21.8 -> 32.5 cd/m²),
    // with no chroma change at all, so the count is the same with and without
    // the colour test. Deeper than 14 pixels inside the square (7 blurs of
    // radius 2) every band is exactly flat, the elevation factor is 1, and
    // the step (10.7 cd/m²) is far above tvi (about 2 cd/m²): all of that
    // core fails. Near the edges masking may hide it; outside nothing differs.
    const int w = 128, h = 128;
    Image a(w, h, 3, 0.5f), b(w, h, 3, 0.5f);
    for (int y = 32; y < 96; ++y)
        for (int x = 32; x < 96; ++x)
            for (int c = 0; c < 3; ++c) b.at(x, y, c) = 0.6f;
    PdiffOptions options;
    options.want_failure_map = true;
    const PdiffResult with_colour = perceptual_diff(a, b, options);
    options.luminance_only = true;
    const PdiffResult luminance_only = perceptual_diff(a, b, options);
    EXPECT_EQ(with_colour.pixels_failed, luminance_only.pixels_failed);
    EXPECT_LE(luminance_only.pixels_failed, 64 * 64);
    for (int y = 32 + 14; y < 96 - 14; ++y)
        for (int x = 32 + 14; x < 96 - 14; ++x)
            ASSERT_EQ(luminance_only.failure_map[std::size_t(y) * w + x], 1) << x << "," << y;
}

TEST(Pdiff, TransparentPixelsAreBlackWhateverTheirColour) {
    // Premultiplied alpha, as the reference: colour under alpha 0 is unseen.
    Image a(32, 32, 4, 0.0f), b(32, 32, 4, 0.0f);
    for (std::size_t i = 0; i < b.pixel_count(); ++i) b.pixels[i * 4 + 0] = 1.0f;  // red, alpha 0
    PdiffOptions options;
    options.threshold_pixels = 0;
    const PdiffResult result = perceptual_diff(a, b, options);
    EXPECT_EQ(result.pixels_failed, 0);
}

// ---------------------------------------------------------------------------
// Refused input, each with its message.

TEST(Pdiff, RefusesEachBadOptionNamingIt) {
    const Image a(8, 8, 3, 0.5f), b(8, 8, 3, 0.25f);
    const auto with = [&](auto set) {
        PdiffOptions o;
        set(o);
        return error_of([&] { perceptual_diff(a, b, o); });
    };
    EXPECT_EQ(with([](PdiffOptions& o) { o.fov_degrees = 0; }),
              "perceptual diff: field of view 0 degrees is outside (0, 180)");
    EXPECT_EQ(with([](PdiffOptions& o) { o.fov_degrees = 180; }),
              "perceptual diff: field of view 180 degrees is outside (0, 180)");
    EXPECT_EQ(with([](PdiffOptions& o) { o.fov_degrees = -5; }),
              "perceptual diff: field of view -5 degrees is outside (0, 180)");
    EXPECT_EQ(with([](PdiffOptions& o) { o.fov_degrees = std::nan(""); }),
              "perceptual diff: field of view nan degrees is outside (0, 180)");
    EXPECT_EQ(with([](PdiffOptions& o) { o.gamma = 0; }),
              "perceptual diff: gamma 0 must be greater than 0");
    EXPECT_EQ(with([](PdiffOptions& o) { o.gamma = -2.2; }),
              "perceptual diff: gamma -2.2 must be greater than 0");
    EXPECT_EQ(with([](PdiffOptions& o) { o.luminance_cd_m2 = 0; }),
              "perceptual diff: white luminance 0 cd/m2 must be greater than 0");
    EXPECT_EQ(with([](PdiffOptions& o) { o.threshold_pixels = -1; }),
              "perceptual diff: threshold -1 pixels is negative");
    EXPECT_EQ(with([](PdiffOptions& o) { o.color_factor = -0.5; }),
              "perceptual diff: colour factor -0.5 must be 0 or more");
    // The edges of what is allowed are allowed.
    EXPECT_EQ(with([](PdiffOptions& o) { o.fov_degrees = 179.9; }), "(no error)");
    EXPECT_EQ(with([](PdiffOptions& o) { o.color_factor = 0; }), "(no error)");
    EXPECT_EQ(with([](PdiffOptions& o) { o.threshold_pixels = 0; }), "(no error)");
}

TEST(Pdiff, RefusesImagesOfDifferentSizesNamingBoth) {
    const Image a(320, 240, 3, 0.5f), b(200, 150, 3, 0.5f);
    EXPECT_EQ(error_of([&] { perceptual_diff(a, b, {}); }),
              "perceptual diff: the images differ in size: 320x240 and 200x150");
    EXPECT_EQ(error_of([&] { perceptual_diff(Image(), Image(), {}); }),
              "perceptual diff: the images are empty");
}

// ---------------------------------------------------------------------------
// The parts, against their formulas.

TEST(PdiffParts, MirrorIndexRepeatsTheRightEdgeOnly) {
    EXPECT_EQ(pdiff::mirror_index(-1, 10), 1);  // x < 0 reads |x|: pixel 0 not repeated
    EXPECT_EQ(pdiff::mirror_index(-2, 10), 2);
    EXPECT_EQ(pdiff::mirror_index(10, 10), 9);  // x >= W reads 2W - x - 1: W-1 repeated
    EXPECT_EQ(pdiff::mirror_index(11, 10), 8);
    EXPECT_EQ(pdiff::mirror_index(5, 10), 5);
    EXPECT_EQ(pdiff::mirror_index(2, 1), 0);  // a 1-pixel image reads its pixel
    EXPECT_EQ(pdiff::mirror_index(-2, 1), 0);
}

TEST(PdiffParts, BlurKernelAtTheEdges) {
    // An impulse at each end of a 9x1 row. Height 1: every vertical tap reads
    // the row itself, and the kernel sums to 1, so the vertical pass is the
    // identity. 1e-6: float sums of five products.
    const int w = 9;
    std::vector<float> row(w, 0.0f), out(w), scratch(w);
    row[0] = 1.0f;
    pdiff::blur(row.data(), out.data(), scratch.data(), w, 1);
    // Left: taps at -1, -2 read pixels 1, 2 (zero), so pixel 0 keeps 0.4 only.
    EXPECT_NEAR(out[0], 0.4f, 1e-6f);
    EXPECT_NEAR(out[1], 0.25f, 1e-6f);
    EXPECT_NEAR(out[2], 0.05f, 1e-6f);
    EXPECT_NEAR(out[3], 0.0f, 1e-6f);
    std::fill(row.begin(), row.end(), 0.0f);
    row[w - 1] = 1.0f;
    pdiff::blur(row.data(), out.data(), scratch.data(), w, 1);
    // Right: the tap at W reads W-1 again, so the edge pixel gets 0.4 + 0.25.
    EXPECT_NEAR(out[w - 1], 0.65f, 1e-6f);
    EXPECT_NEAR(out[w - 2], 0.30f, 1e-6f);  // 0.25 + 0.05 from the tap at W
    EXPECT_NEAR(out[w - 3], 0.05f, 1e-6f);
    EXPECT_NEAR(out[w - 4], 0.0f, 1e-6f);
}

TEST(PdiffParts, BlurIsSeparableWithTheSameRuleAlongY) {
    // A 3x7 image with its top row set: each column is the row case above.
    const int w = 3, h = 7;
    std::vector<float> image(w * h, 0.0f), out(w * h), scratch(w * h);
    for (int x = 0; x < w; ++x) image[std::size_t(x)] = 1.0f;
    pdiff::blur(image.data(), out.data(), scratch.data(), w, h);
    for (int x = 0; x < w; ++x) {
        EXPECT_NEAR(out[std::size_t(0 * w + x)], 0.4f, 1e-6f);
        EXPECT_NEAR(out[std::size_t(1 * w + x)], 0.25f, 1e-6f);
        EXPECT_NEAR(out[std::size_t(2 * w + x)], 0.05f, 1e-6f);
        EXPECT_NEAR(out[std::size_t(3 * w + x)], 0.0f, 1e-6f);
    }
}

TEST(PdiffParts, BlurKeepsAConstantImage) {
    const int w = 37, h = 23;  // odd sizes: both edge rules and the vector tail
    std::vector<float> image(std::size_t(w * h), 7.5f), out(image.size()), scratch(image.size());
    pdiff::blur(image.data(), out.data(), scratch.data(), w, h);
    for (float v : out) EXPECT_NEAR(v, 7.5f, 7.5f * 1e-6f);  // float sum of 25 weights
}

// Reference values below are the published formulas evaluated in double
// precision (csf: Barten as Yee gives it; tvi: Ward Larson 1997).
TEST(PdiffParts, CsfPeaksAtYeesNormalizingFrequency) {
    // 525.1536 at 3.248 cpd and 100 cd/m²; 1e-5 relative: float with fast exp.
    EXPECT_NEAR(pdiff::csf(3.248f, 100.0f), 525.1536f, 525.1536f * 1e-5f);
    // 3.248 cpd is where the CSF peaks at 100 cd/m² (Yee's F_freq divides by it).
    EXPECT_GT(pdiff::csf(3.248f, 100.0f), pdiff::csf(3.0f, 100.0f));
    EXPECT_GT(pdiff::csf(3.248f, 100.0f), pdiff::csf(3.5f, 100.0f));
    // Against the formula in double at other frequencies and adaptations.
    for (double f : {0.5, 2.0, 8.4, 30.0})
        for (double l : {0.01, 1.0, 20.0, 1000.0}) {
            const double a = 440.0 * std::pow(1.0 + 0.7 / l, -0.2);
            const double b = 0.3 * std::pow(1.0 + 100.0 / l, 0.15);
            const double expected =
                a * f * std::exp(-b * f) * std::sqrt(1.0 + 0.06 * std::exp(b * f));
            EXPECT_NEAR(pdiff::csf(float(f), float(l)), expected, expected * 2e-5)
                << "f " << f << " L " << l;
        }
}

TEST(PdiffParts, TviAtKnownPointsOfEachPiece) {
    struct Point {
        float luminance, threshold;
    };
    // Ward Larson 1997's fit in double, written here from the paper (log10
    // threshold against log10 adaptation luminance, five pieces), not from
    // pdiff.cpp.
    const auto ward_larson = [](double luminance) {
        const double l = std::log10(luminance);
        double r;
        if (l < -3.94)
            r = -2.86;
        else if (l < -1.44)
            r = std::pow(0.405 * l + 1.6, 2.18) - 2.86;
        else if (l < -0.0184)
            r = l - 0.395;
        else if (l < 1.9)
            r = std::pow(0.249 * l + 0.65, 2.7) - 0.72;
        else
            r = l - 1.255;
        return std::pow(10.0, r);
    };
    // One point in each of the fit's five pieces, plus the ends, with the
    // formula's value to six digits (a check of its transcription above).
    const Point points[] = {{1e-5f, 0.00138038f}, {1e-3f, 0.00184003f}, {0.01f, 0.00547234f},
                            {0.1f, 0.0402717f},   {0.5f, 0.201359f},    {1.0f, 0.391302f},
                            {20.0f, 1.62641f},    {100.0f, 5.55904f},   {1000.0f, 55.5904f}};
    for (const Point& p : points) {
        const double expected = ward_larson(p.luminance);
        EXPECT_NEAR(expected, p.threshold, p.threshold * 1e-5) << p.luminance;
        // 2e-5 relative: float log/exp round trips
        EXPECT_NEAR(pdiff::tvi(p.luminance), expected, expected * 2e-5) << p.luminance;
    }
}

TEST(PdiffParts, MaskingIsOneWithoutContrastAndGrowsAsDalys) {
    EXPECT_NEAR(pdiff::masking(0.0f), 1.0f, 1e-6f);
    for (double c : {0.001, 0.01, 0.1, 1.0}) {
        const double expected =
            std::pow(1.0 + std::pow(0.0153 * std::pow(392.498 * c, 0.7), 4.0), 0.25);
        EXPECT_NEAR(pdiff::masking(float(c)), expected, expected * 2e-5) << c;
    }
}

TEST(PdiffParts, PixelsPerDegreeForKnownWidthAndFov) {
    // fov 90: tan(45°) = 1, so the field is 360/pi "degrees" wide and 360
    // pixels across give exactly pi pixels per degree.
    EXPECT_NEAR(pdiff::pixels_per_degree(360, 90.0), std::numbers::pi_v<float>, 1e-5f);
    // fov 45: 2 tan(22.5°) 180/pi = 47.4657 degrees across.
    EXPECT_NEAR(pdiff::field_width_degrees(45.0), 47.4657f, 1e-3f);
    EXPECT_NEAR(pdiff::pixels_per_degree(800, 45.0), 800.0f / 47.4657f, 1e-3f);
}

TEST(PdiffParts, AdaptationLevelIsTheFirstPowerOfTwoAbove) {
    EXPECT_EQ(pdiff::adaptation_level(0.5f), 0);  // 2^0 = 1 > 0.5
    EXPECT_EQ(pdiff::adaptation_level(1.0f), 1);  // strictly greater
    EXPECT_EQ(pdiff::adaptation_level(6.74f), 3);
    EXPECT_EQ(pdiff::adaptation_level(pdiff::field_width_degrees(45.0)), 6);  // 47.5
    EXPECT_EQ(pdiff::adaptation_level(pdiff::field_width_degrees(20.0)), 5);  // 20.2
    EXPECT_EQ(pdiff::adaptation_level(pdiff::field_width_degrees(89.9)), 7);  // 114
    EXPECT_EQ(pdiff::adaptation_level(1000.0f), pdiff::kPyramidLevels - 1);   // capped
}

TEST(PdiffParts, FastMathAgreesWithTheStandardLibrary) {
    // A few ulp: 4e-7 relative for exp2 over the whole float range it covers,
    // 2e-7 absolute (plus relative) for log2.
    for (float x = -125.0f; x < 127.0f; x += 0.173f) {
        const double expected = std::exp2(double(x));
        EXPECT_NEAR(pdiff::fast_exp2(x), expected, expected * 4e-7) << x;
    }
    for (double x = 1e-37; x < 1e37; x *= 1.37) {
        const double expected = std::log2(x);
        EXPECT_NEAR(pdiff::fast_log2(float(x)), expected, 2e-7 + std::abs(expected) * 2e-7) << x;
    }
    EXPECT_EQ(pdiff::fast_log2(0.0f), -126.0f);  // clamped to the smallest normal
    EXPECT_EQ(pdiff::fast_exp2(-500.0f), std::exp2(-126.0f));
    EXPECT_NEAR(pdiff::fast_pow(0.5f, 2.2f), std::pow(0.5f, 2.2f), 1e-6f);
}

}  // namespace
}  // namespace sunlapse
