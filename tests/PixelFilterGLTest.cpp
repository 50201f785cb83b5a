// The renderer's anti-aliasing (RendererSettings::supersampling,
// runtime/src/gl/pixel_filter.h): the direct light drawn S x S per pixel and
// resolved on the GPU with Cycles' pixel filter must equal the same scene
// drawn S times larger and filtered on the CPU (tests/support/runtime_quality.h,
// the filter the quality figures use); the pack's sky and indirect light must
// come through unfiltered, at the output's pixels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <memory>
#include <vector>

#include "gl_fixture.h"
#include "runtime_quality.h"
#include "sunlapse/error.h"
#include "sunlapse/frame_inputs.h"
#include "sunlapse/gl_context.h"
#include "sunlapse/renderer.h"

namespace sunlapse {
namespace {

class PixelFilterGLTest : public test::HeadlessGlTest {};

// A horizontal square of side 2 * half_m at height y_m, facing up.
GltfMesh plate(float half_m, float y_m, int material) {
    GltfMesh m;
    m.positions = {{-half_m, y_m, -half_m},
                   {half_m, y_m, -half_m},
                   {half_m, y_m, half_m},
                   {-half_m, y_m, half_m}};
    m.normals.assign(4, glm::vec3(0, 1, 0));
    m.indices = {0, 2, 1, 0, 3, 2};
    m.material = material;
    return m;
}

// A floor with a plate floating above it, rotated so that the plate's
// silhouette and its shadow's edges cross the pixel grid at an angle: every
// edge a staircase without anti-aliasing.
GltfScene plate_over_floor() {
    GltfScene scene;
    GltfMaterial grey, white;
    grey.base_color = glm::vec4(0.5f, 0.5f, 0.5f, 1.0f);
    white.base_color = glm::vec4(0.9f, 0.8f, 0.7f, 1.0f);
    scene.materials = {grey, white};
    scene.meshes = {plate(4.0f, 0.0f, 0), plate(1.2f, 1.0f, 1)};
    const glm::mat4 turn = glm::rotate(glm::mat4(1.0f), 0.4f, glm::vec3(0, 1, 0));
    for (glm::vec3& p : scene.meshes[1].positions) p = glm::vec3(turn * glm::vec4(p, 1.0f));
    return scene;
}

GltfCamera top_camera() {
    GltfCamera c;
    c.name = "Camera";
    c.yfov_radians = 0.9f;
    c.world = glm::translate(glm::mat4(1.0f), glm::vec3(0, 8, 0)) *
              glm::rotate(glm::mat4(1.0f), -1.5707963f, glm::vec3(1, 0, 0));
    return c;
}

// A pack of one component, with a sky and a mean that vary per pixel (a
// checkerboard: filtering it would change it everywhere).
Pack checker_pack(int w, int h) {
    Pack p;
    p.width = w;
    p.height = h;
    p.camera = "Camera";
    p.keyframe_minutes = {600, 700};
    p.coefficients = {0.5f, 0.5f};
    p.variance = {1.0f};
    Image checker(w, h, 3), flat(w, h, 3, 0.25f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) checker.at(x, y, c) = ((x + y) % 2) ? 2.0f : 0.5f;
    p.basis = {flat};
    p.mean = checker;
    p.sky = checker;
    return p;
}

FrameInputs sun_inputs(int terms) {
    FrameInputs in;
    in.weights = {0.5f};
    in.sun_direction = glm::normalize(glm::vec3(0.5f, 1.0f, 0.3f));
    in.sun_irradiance = glm::vec3(800.0f, 700.0f, 600.0f);
    in.sky_scale = 0.5f;
    in.terms = terms;
    return in;
}

Image render(const Pack& pack, int supersampling, int w, int h, int terms, int jitter_passes = 1,
             const GltfScene& scene = plate_over_floor()) {
    RendererSettings settings;
    settings.supersampling = supersampling;
    settings.jitter_passes = jitter_passes;
    Renderer renderer(pack, scene, top_camera(), settings);
    renderer.set_output_size(w, h);
    renderer.render(sun_inputs(terms));
    return renderer.read_linear();
}

double largest_difference(const Image& a, const Image& b, double& largest_value) {
    double worst = 0;
    largest_value = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            for (int c = 0; c < 3; ++c) {
                worst = std::max(worst, double(std::abs(a.at(x, y, c) - b.at(x, y, c))));
                largest_value = std::max(largest_value, double(std::abs(b.at(x, y, c))));
            }
    return worst;
}

TEST_F(PixelFilterGLTest, SupersampledDirectLightIsCyclesPixelFilterOfTheLargerImage) {
    constexpr int kW = 48, kH = 36, kS = 4;
    const Pack pack = checker_pack(kW, kH);
    const Image gpu = render(pack, kS, kW, kH, kLayerDirect);
    const Image cpu =
        quality::cycles_pixel_filter(render(pack, 1, kS * kW, kS * kH, kLayerDirect), kS);
    double peak = 0;
    const double worst = largest_difference(gpu, cpu, peak);
    ASSERT_GT(peak, 100.0) << "the sunlit plate must be in view";
    // The same samples, filtered in the same order of weights: they differ by
    // the supersampled image's half-float storage (2^-11 relative) and float
    // sums, so 2e-3 of the brightest value.
    EXPECT_LE(worst, 2e-3 * peak);
    // And the filter did something: the one-sample image differs at the
    // edges, by 0.1 of the peak (50 times the bound above, so no rounding
    // can pass for it; an edge pixel moves by up to the whole peak).
    const Image plain = render(pack, 1, kW, kH, kLayerDirect);
    EXPECT_GT(largest_difference(plain, cpu, peak), 0.1 * peak);
}

double rms_difference(const Image& a, const Image& b) {
    double sum = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            for (int c = 0; c < 3; ++c) {
                const double d = double(a.at(x, y, c)) - double(b.at(x, y, c));
                sum += d * d;
            }
    return std::sqrt(sum / double(a.width * a.height * 3));
}

// Jittered passes (RendererSettings::jitter_passes) put each pass's samples
// at k + 0.5 - shift and resolve them there. Against the Cycles filter of a
// 16x larger image (as dense as the test can afford), S x S with 4 passes
// must be closer than S x S alone, and than S x S with the shifts taken the
// wrong way round (which is what a sign slip in the resolve would give).
TEST_F(PixelFilterGLTest, JitteredPassesComeCloserToTheDenseFilteredImage) {
    constexpr int kW = 48, kH = 36, kS = 2, kDense = 16;
    const Pack pack = checker_pack(kW, kH);
    const Image dense = quality::cycles_pixel_filter(
        render(pack, 1, kDense * kW, kDense * kH, kLayerDirect), kDense);
    const double grid = rms_difference(render(pack, kS, kW, kH, kLayerDirect), dense);
    const double jittered = rms_difference(render(pack, kS, kW, kH, kLayerDirect, 4), dense);
    ASSERT_GT(grid, 0.0);
    // 2 x 2 x 4 samples against 2 x 2: a regular grid's error at an edge
    // falls as 1/S, and four passes resolve an edge at 1/(4S) in both axes,
    // so they should at least halve it. Measured: 0.22 of the grid's error,
    // and 0.75 with the shifts' sign flipped in the resolve (pixel_filter.frag).
    EXPECT_LT(jittered, 0.5 * grid) << "grid " << grid << ", jittered " << jittered;
}

// A sliver a fifth of a sample wide (a 3 x 3 grid's), nearly along the
// pixel columns, is what a regular grid aliases worst: each output row
// catches it with 0 or 1 column of samples, so its light flickers from row to
// row though its width does not change (the window reveal at 9:02 in
// docs/runtime.md "Anti-aliasing"). Four jittered passes resolve it at
// 1/12 pixel.
TEST_F(PixelFilterGLTest, JitteredPassesSteadyASliverThinnerThanTheGrid) {
    constexpr int kW = 48, kH = 36;
    const Pack pack = checker_pack(kW, kH);
    // The top camera sees 2 * 8 * tan(0.45) = 7.7 m across 36 rows (the
    // wider axis of the 48 x 36 frame is x): 0.21 m per pixel. A strip 1/15
    // of a pixel wide, turned 2 degrees off the camera's columns.
    GltfScene scene;
    GltfMaterial black, white;
    black.base_color = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    white.base_color = glm::vec4(1.0f, 1.0f, 1.0f, 1.0f);
    scene.materials = {black, white};
    GltfMesh strip = plate(1.0f, 0.01f, 1);
    const float half_width = 0.5f * 0.214f / 15.0f;
    for (glm::vec3& p : strip.positions) {
        p.x = p.x > 0 ? half_width : -half_width;
        p.z *= 3.0f;
        p = glm::vec3(glm::rotate(glm::mat4(1.0f), glm::radians(2.0f), glm::vec3(0, 1, 0)) *
                      glm::vec4(p, 1.0f));
    }
    scene.meshes = {plate(6.0f, 0.0f, 0), strip};
    // The relative spread of the strip's light summed across each row, over
    // the rows it crosses (away from its ends).
    const auto flicker = [&](int passes) {
        const Image im = render(pack, 3, kW, kH, kLayerDirect, passes, scene);
        std::vector<double> rows;
        for (int y = 6; y < kH - 6; ++y) {
            double sum = 0;
            for (int x = 0; x < kW; ++x) sum += im.at(x, y, 0);
            rows.push_back(sum);
        }
        double mean = 0, var = 0;
        for (double r : rows) mean += r / double(rows.size());
        for (double r : rows) var += (r - mean) * (r - mean) / double(rows.size());
        return mean > 0 ? std::sqrt(var) / mean : 1e9;
    };
    const double grid = flicker(1), jittered = flicker(4);
    // The grid's three columns of samples catch a 1/15 px strip in about
    // one row in five, so its rows' sums spread by about twice their mean
    // (measured 1.9): more than 1 says the case does alias. Four passes
    // put 12 columns of samples, in different sub-rows, across each pixel,
    // and the pixel filter's 3-pixel window averages sub-rows of about 9
    // rows: measured 0.16. Half the grid's spread is far from both.
    EXPECT_GT(grid, 1.0) << "the regular grid should flicker here";
    EXPECT_LT(jittered, 0.5 * grid) << "grid " << grid << ", jittered " << jittered;
}

TEST_F(PixelFilterGLTest, SkyAndIndirectLightAreNotFilteredAgain) {
    constexpr int kW = 48, kH = 36;
    const Pack pack = checker_pack(kW, kH);
    const Image light = render(pack, 1, kW, kH, kLayerSky | kLayerIndirect);
    for (int passes : {1, 4}) {
        const Image all = render(pack, 4, kW, kH, kLayerAll, passes);
        const Image direct = render(pack, 4, kW, kH, kLayerDirect, passes);
        Image sum = direct;
        for (std::size_t i = 0; i < sum.pixels.size(); ++i) sum.pixels[i] += light.pixels[i];
        double peak = 0;
        const double worst = largest_difference(all, sum, peak);
        // The checkerboard's pixels alternate 0.5 / 2 (x sky scale and
        // weight): filtered once more, each would move by about a third of
        // that. Only float rounding of the additions is allowed (1e-5 of
        // the peak).
        EXPECT_LE(worst, 1e-5 * peak) << passes << " passes";
    }
}

// Renderer construction with `settings` must throw exactly `message`.
void expect_refused(const RendererSettings& settings, const char* message) {
    const Pack pack = checker_pack(8, 6);
    try {
        Renderer renderer(pack, plate_over_floor(), top_camera(), settings);
        ADD_FAILURE() << "accepted; expected: " << message;
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), message);
    }
}

TEST_F(PixelFilterGLTest, SupersamplingOutsideOneToEightIsRefused) {
    RendererSettings settings;
    settings.supersampling = 9;
    expect_refused(settings, "supersampling 9 is outside 1..8 samples per pixel and axis");
}

TEST_F(PixelFilterGLTest, JitterPassesOtherThanOneTwoFourOrEightAreRefused) {
    RendererSettings settings;
    settings.jitter_passes = 3;
    expect_refused(settings, "jitter passes 3 is not 1, 2, 4 or 8");
    settings.jitter_passes = 0;
    expect_refused(settings, "jitter passes 0 is not 1, 2, 4 or 8");
}

}  // namespace
}  // namespace sunlapse
