// Blender Cycles and POV-Ray render the same frame of the demo hall; their
// direct images must agree on where the sunlight falls. One comparison tests
// the POV-Ray converter's camera (position, orientation, vertical field of
// view), its handedness (glTF right-handed -> POV-Ray left-handed) and the
// sun's direction at once. A second check compares the brightness of the
// pixels both call sunlit, testing that both renderers use the same units
// (the sun's light colour E/pi in POV-Ray, docs/materials.md); a third the
// averages of the GI and sky images (radiosity vs path tracing, and the sky
// sphere's radiance E_sky/pi).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "bake_fixture.h"
#include "sunlapse/image.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using namespace sunlapse::test;

double luminance(const Image& image, int x, int y) {
    return 0.2126 * image.at(x, y, 0) + 0.7152 * image.at(x, y, 1) + 0.0722 * image.at(x, y, 2);
}

std::vector<bool> lit_mask(const Image& image, double threshold, bool mirrored = false) {
    std::vector<bool> lit(image.pixel_count());
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x)
            lit[std::size_t(y) * image.width + x] =
                luminance(image, mirrored ? image.width - 1 - x : x, y) > threshold;
    return lit;
}

double intersection_over_union(const std::vector<bool>& a, const std::vector<bool>& b) {
    std::size_t both = 0, either = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        both += a[i] && b[i];
        either += a[i] || b[i];
    }
    return either == 0 ? 0.0 : double(both) / double(either);
}

struct RenderedFrame {
    Image direct, gi, sky;
    double sun_radiance = 0;  // luminance of E/pi: a white surface facing the sun
};

RenderedFrame bake_one_frame(const fs::path& dir, const std::string& renderer) {
    TinySpec spec;
    spec.renderer = renderer;
    // 10:00 local summer time: the sun in the south-east shines through the
    // east and south windows onto floor, pillars and benches.
    spec.first_minute = spec.last_minute = 600;
    spec.step_minutes = 10;
    // Large enough that the sunlit patches are many pixels across, so their
    // anti-aliased edges are a small part of them.
    spec.width = 128;
    spec.height = 96;
    spec.bounces = 2;
    const fs::path out = dir / renderer;
    const RunResult r = run_cli("bake " + quoted(write_tiny_spec(dir, spec, renderer + ".json")) +
                                " -o " + quoted(out));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    RenderedFrame frame;
    if (r.exit_code != 0) return frame;
    frame.direct = read_image(out / "direct" / "0000.exr");
    frame.gi = read_image(out / "gi" / "0000.exr");
    frame.sky = read_image(out / "sky.exr");
    const auto manifest = nlohmann::json::parse(read_text(out / "manifest.json"));
    const auto& e = manifest["frames"][0]["sun_irradiance"];
    frame.sun_radiance =
        (0.2126 * e[0].get<double>() + 0.7152 * e[1].get<double>() + 0.0722 * e[2].get<double>()) /
        M_PI;
    return frame;
}

double mean_luminance(const Image& image) {
    double sum = 0;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) sum += luminance(image, x, y);
    return sum / double(image.pixel_count());
}

// Both renderers bake the frame once for all the comparisons below.
class RendererAgreement : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        if (!have_program("blender") || !have_program("povray")) return;
        // CTest runs each test of this suite as its own process, possibly at the
        // same time: each process bakes into its own folder.
        const fs::path dir = fs::current_path() / "scratch" /
                             ("RendererAgreement-" + std::to_string(::getpid()));
        fs::remove_all(dir);
        fs::create_directories(dir);
        blender_ = new RenderedFrame(bake_one_frame(dir, "blender"));
        povray_ = new RenderedFrame(bake_one_frame(dir, "povray"));
    }
    static void TearDownTestSuite() {
        delete blender_;
        delete povray_;
        blender_ = povray_ = nullptr;
    }
    void SetUp() override {
        if (!have_program("blender"))
            GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
        if (!have_program("povray"))
            GTEST_SKIP() << "povray is not on PATH (Debian package povray)";
        ASSERT_GT(blender_->direct.pixel_count(), 0u) << "the Blender bake failed";
        ASSERT_GT(povray_->direct.pixel_count(), 0u) << "the POV-Ray bake failed";
        ASSERT_TRUE(blender_->direct.same_size(povray_->direct)) << "the bakes differ in size";
        ASSERT_GT(blender_->sun_radiance, 0) << "the test frame must have the sun up";
        // Lit: brighter than 1% of a white surface facing the sun. The darkest
        // material (wood, luminance ~0.14) in full sun is ~14%, so every sunlit
        // pixel but grazing ones counts; unlit pixels of a direct image are 0
        // (no bounces, no sky), so the threshold only decides edge pixels.
        threshold_ = 0.01 * blender_->sun_radiance;
        lit_blender_ = lit_mask(blender_->direct, threshold_);
        lit_povray_ = lit_mask(povray_->direct, threshold_);
    }

    static RenderedFrame* blender_;
    static RenderedFrame* povray_;
    double threshold_ = 0;
    std::vector<bool> lit_blender_, lit_povray_;
};

RenderedFrame* RendererAgreement::blender_ = nullptr;
RenderedFrame* RendererAgreement::povray_ = nullptr;

TEST_F(RendererAgreement, DirectSunlightFallsOnTheSamePixels) {
    const std::size_t lit_count =
        std::size_t(std::count(lit_blender_.begin(), lit_blender_.end(), true));
    // A frame with hardly any sun in view would make the comparison meaningless.
    ASSERT_GT(lit_count, blender_->direct.pixel_count() / 50) << "too little sunlight in view";
    const double iou = intersection_over_union(lit_blender_, lit_povray_);
    const double iou_mirrored =
        intersection_over_union(lit_blender_, lit_mask(povray_->direct, threshold_, true));
    std::printf(
        "lit pixels: blender %zu, povray %zu of %zu; IoU %.3f, IoU with POV-Ray mirrored %.3f\n",
        lit_count, std::size_t(std::count(lit_povray_.begin(), lit_povray_.end(), true)),
        blender_->direct.pixel_count(), iou, iou_mirrored);
    // 0.8: the patches' edges differ (Cycles' sun has the real sun's 0.53
    // degree disc and soft shadow edges, POV-Ray's parallel light is hard;
    // pixel filters differ), and at 128x96 edges are ~15% of the lit pixels.
    EXPECT_GE(iou, 0.8);
    // The test can fail: a left-right mirror (the handedness bug it guards
    // against) must score clearly worse than the real agreement. Measured
    // IoU 0.915 and 0.029 mirrored (2026-12-14); 0.2 is the edges' share
    // allowed above (1 - 0.8), so a mirror must lose more than they may.
    EXPECT_LT(iou_mirrored, iou - 0.2);
}

TEST_F(RendererAgreement, SunlitPixelsHaveTheSameRadiance) {
    // Where both are sunlit, POV-Ray's radiance over Cycles'.
    std::vector<double> ratios;
    for (int y = 0; y < blender_->direct.height; ++y)
        for (int x = 0; x < blender_->direct.width; ++x) {
            const std::size_t i = std::size_t(y) * blender_->direct.width + x;
            if (lit_blender_[i] && lit_povray_[i])
                ratios.push_back(luminance(povray_->direct, x, y) /
                                 luminance(blender_->direct, x, y));
        }
    ASSERT_FALSE(ratios.empty());
    std::nth_element(ratios.begin(), ratios.begin() + std::ptrdiff_t(ratios.size() / 2),
                     ratios.end());
    const double median_ratio = ratios[ratios.size() / 2];
    std::printf("median POV-Ray / Cycles radiance over pixels lit in both: %.3f\n", median_ratio);
    // Lambert on both sides with the same albedo and E/pi: equal but for
    // Cycles' noise at 16 samples and edge pixels; a wrong pi or a gamma
    // left on would be off by a factor of 3 or more.
    EXPECT_NEAR(median_ratio, 1.0, 0.1);
}

TEST_F(RendererAgreement, GiAndSkyImagesAgreeOnAverage) {
    const double gi_ratio = mean_luminance(povray_->gi) / mean_luminance(blender_->gi);
    const double sky_ratio = mean_luminance(povray_->sky) / mean_luminance(blender_->sky);
    std::printf("mean luminance POV-Ray / Cycles: GI %.3f, sky %.3f\n", gi_ratio, sky_ratio);
    // 3%: the image means average out Cycles' noise (<1% over 12288
    // pixels), and POV-Ray's sparse irradiance cache (error_bound 0.5) left
    // both means within 1.2% of Cycles' here (GI 1.006-1.011, sky 1.007).
    // One bounce fewer or more is 5% in this hall at 2 bounces (the sky's
    // radiosity once had a level too few: 0.953), and a sky that lights
    // nothing but itself or a wrong pi would be off by 40% or more.
    EXPECT_NEAR(gi_ratio, 1.0, 0.03);
    EXPECT_NEAR(sky_ratio, 1.0, 0.03);
}

}  // namespace
}  // namespace sunlapse
