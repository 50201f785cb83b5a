// Added objects lit by a pack's irradiance probes on the GPU (docs/probes.md):
// the shader's light equals the CPU evaluation (probe_field.h) pixel by
// pixel, the scene around the object is untouched, and a pack without
// probes keeps the paper's screen-space light on the object.
#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <memory>

#include "gl_fixture.h"
#include "sunlapse/error.h"
#include "sunlapse/gl_context.h"
#include "sunlapse/probe_field.h"
#include "sunlapse/renderer.h"
#include "test_support.h"
#include "tiny_scene.h"

namespace sunlapse {
namespace {

class ProbesGLTest : public test::HeadlessGlTest {};

constexpr int kWidth = 48, kHeight = 36;
constexpr float kObjectHeight_m = 0.5f;

// A horizontal plate at kObjectHeight_m, x in [-3, 3], z in [-1, 1], facing up.
DynamicObject plate(glm::vec3 albedo) {
    GltfMesh m;
    m.positions = {{-3, kObjectHeight_m, -1},
                   {3, kObjectHeight_m, -1},
                   {3, kObjectHeight_m, 1},
                   {-3, kObjectHeight_m, 1}};
    m.normals.assign(4, glm::vec3(0, 1, 0));
    m.indices = {0, 2, 1, 0, 3, 2};
    m.material = 0;
    DynamicObject object;
    GltfMaterial material;
    material.base_color = glm::vec4(albedo, 1.0f);
    object.scene.materials.push_back(material);
    object.scene.meshes.push_back(m);
    return object;
}

// Probes at x = -4, 0, 4 (y = 0, z = 0): light growing along x over an
// isotropic part, brighter facing up; keyframe coefficients 1, 2, 3.
PackProbes linear_probes() {
    PackProbes probes;
    probes.origin = {-4, 0, 0};
    probes.spacing_m = {4, 1, 1};
    probes.counts = {3, 1, 1};
    Image basis(kProbeShCoefficients, 3, 3), sky(kProbeShCoefficients, 3, 3);
    for (int p = 0; p < 3; ++p) {
        basis.at(0, p, 0) = 20.0f + 20.0f * float(p);  // red far above the screen light
        basis.at(0, p, 1) = 1.0f + float(p);
        basis.at(0, p, 2) = 0.5f;
        for (int c = 0; c < 3; ++c) {
            basis.at(2, p, c) = 0.8f;   // Y_1,0: the +Y (up) lobe
            basis.at(3, p, c) = -0.3f;  // Y_1,1: along x, seen only from the side
            sky.at(0, p, c) = 0.25f * float(p + 1);
        }
    }
    probes.basis = {basis};
    probes.coefficients = {1.0f, 2.0f, 3.0f};
    probes.sky = sky;
    return probes;
}

// World point where the centre of pixel (x, y) meets the plate's plane.
glm::vec3 plate_point(const GltfCamera& camera, int x, int y) {
    const float t = std::tan(0.5f * camera.yfov_radians);
    const float ndc_x = 2.0f * (float(x) + 0.5f) / float(kWidth) - 1.0f;
    const float ndc_y = 1.0f - 2.0f * (float(y) + 0.5f) / float(kHeight);
    const glm::vec3 eye = camera.position();
    const glm::vec3 ray =
        glm::vec3(camera.world *
                  glm::vec4(ndc_x * t * float(kWidth) / float(kHeight), ndc_y * t, -1.0f, 0.0f));
    return eye + ray * ((kObjectHeight_m - eye.y) / ray.y);
}

TEST_F(ProbesGLTest, ProbeLightOnAnAddedObjectEqualsTheCpuEvaluation) {
    const std::filesystem::path scene_path = test::scratch_dir() / "floor.gltf";
    test::write_tiny_scene(scene_path, {.with_box = false});
    Pack pack = test::tiny_pack(kWidth, kHeight, 2, scene_path);
    pack.probes = linear_probes();
    const GltfScene scene = load_gltf(scene_path);
    const GltfCamera& camera = *scene.find_camera("Camera");
    const glm::vec3 albedo(0.6f, 0.4f, 0.2f);
    const double minute = 690;  // between the keyframes 600 and 720

    Renderer with(pack, scene, camera);
    with.add_object(plate(albedo));
    FrameInputs inputs = frame_inputs_at(pack, minute, kLayerIndirect | kLayerSky);
    with.render(inputs);
    const Image gpu = with.read_linear();

    Pack plain_pack = pack;
    plain_pack.probes.reset();
    Renderer without(plain_pack, scene, camera);
    without.add_object(plate(albedo));
    without.render(inputs);
    const Image screen = without.read_linear();

    const ProbeField field = probe_field_at(pack, minute);
    double worst = 0, peak = 0;
    int on_plate = 0, brighter = 0;
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            const glm::vec3 at = plate_point(camera, x, y);
            const bool inside = std::abs(at.x) < 2.9f && std::abs(at.z) < 0.9f;
            const bool outside = std::abs(at.x) > 3.1f || std::abs(at.z) > 1.1f;
            for (int c = 0; c < 3; ++c) {
                if (inside) {
                    const float expected =
                        albedo[c] * probe_radiance(field, at, {0, 1, 0}, inputs.terms)[c];
                    worst = std::max(worst, double(std::abs(gpu.at(x, y, c) - expected)));
                    peak = std::max(peak, double(expected));
                } else if (outside) {
                    // The floor around the plate keeps its screen-space light exactly.
                    EXPECT_EQ(gpu.at(x, y, c), screen.at(x, y, c)) << x << ", " << y;
                }
            }
            if (inside) {
                ++on_plate;
                brighter += gpu.at(x, y, 0) > screen.at(x, y, 0);
            }
        }
    ASSERT_GT(on_plate, 100);
    // The shader interpolates the fragment's world position (float) where
    // the test intersects the pixel's ray analytically: ~1e-6 m apart, so the
    // light differs by ~1e-6 of its peak. 1e-4 of the peak still catches a
    // wrong probe index, SH constant or trilinear weight (all >= 1e-2).
    EXPECT_LT(worst, 1e-4 * peak) << "peak " << peak;
    // The probes' red here (7 to 16 on the plate) is far above tiny_pack's
    // screen-space red (its mean 2 plus sky 1.5 s(t), about 3.5): with probes
    // the plate is brighter everywhere.
    EXPECT_EQ(brighter, on_plate);
}

}  // namespace
}  // namespace sunlapse
