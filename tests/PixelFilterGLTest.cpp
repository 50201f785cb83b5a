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

#include "runtime_quality.h"
#include "gl_fixture.h"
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

Image render(const Pack& pack, int supersampling, int w, int h, int terms) {
    RendererSettings settings;
    settings.supersampling = supersampling;
    Renderer renderer(pack, plate_over_floor(), top_camera(), settings);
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
    // And the filter did something: the one-sample image differs at the edges.
    const Image plain = render(pack, 1, kW, kH, kLayerDirect);
    EXPECT_GT(largest_difference(plain, cpu, peak), 0.1 * peak);
}

TEST_F(PixelFilterGLTest, SkyAndIndirectLightAreNotFilteredAgain) {
    constexpr int kW = 48, kH = 36;
    const Pack pack = checker_pack(kW, kH);
    const Image all = render(pack, 4, kW, kH, kLayerAll);
    const Image direct = render(pack, 4, kW, kH, kLayerDirect);
    const Image light = render(pack, 1, kW, kH, kLayerSky | kLayerIndirect);
    Image sum = direct;
    for (std::size_t i = 0; i < sum.pixels.size(); ++i) sum.pixels[i] += light.pixels[i];
    double peak = 0;
    const double worst = largest_difference(all, sum, peak);
    // The checkerboard's pixels alternate 0.5 / 2 (x sky scale and weight):
    // filtered once more, each would move by about a third of that. Only
    // float rounding of the additions is allowed (1e-5 of the peak).
    EXPECT_LE(worst, 1e-5 * peak);
}

TEST_F(PixelFilterGLTest, SupersamplingOutsideOneToEightIsRefused) {
    RendererSettings settings;
    settings.supersampling = 9;
    const Pack pack = checker_pack(8, 6);
    try {
        Renderer renderer(pack, plate_over_floor(), top_camera(), settings);
        FAIL() << "supersampling 9 was accepted";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "supersampling 9 is outside 1..8 samples per pixel and axis");
    }
}

}  // namespace
}  // namespace sunlapse
