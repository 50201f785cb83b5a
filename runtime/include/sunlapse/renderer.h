// The GL renderer (OpenGL 4.5 core) and the host-engine "plugin" surface.
//
// IndirectLight is what a host engine uses on its own: it uploads a pack's
// images once and, per frame, sets the uniforms that shaders/sunlapse_indirect.glsl
// reads. Renderer draws a whole frame with it (docs/runtime.md):
//
//     L = L_direct + s(t) L_sky + max(0, mean + sum_k c_k(t) B_k)
//
// L_direct: Lambert with the glTF albedo (base colour factor x sRGB-decoded
// texture) under the sun's irradiance E, radiance E/pi x albedo x cos(theta)
// x visibility, the visibility from an orthographic sun shadow map fitted to
// the scene's bounds. Output is linear HDR radiance in the bake's units; the
// display path adds exposure and sunlapse's tone map (tonemap.h).
//
// Every call needs the GL context that was current at construction.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sunlapse/frame_inputs.h"
#include "sunlapse/gltf.h"
#include "sunlapse/image.h"
#include "sunlapse/lookup_modes.h"
#include "sunlapse/pack.h"
#include "sunlapse/uniforms.h"

namespace sunlapse {

enum class ShadowFilter : int {
    Hardware = 0,  // one depth compare, 2x2 bilinear
    Pcf = 1,       // fixed (2r+1)^2 grid of bilinear compares
    Pcss = 2,      // penumbra from blocker distance x the sun's angular diameter
};

struct RendererSettings {
    int shadow_map_size = 2048;  // texels per side
    ShadowFilter shadow_filter = ShadowFilter::Pcss;
    int pcf_radius_texels = 2;               // r of Pcf's (2r+1)^2 kernel (Pcss: a 37-tap disc)
    float shadow_bias_texels = 0.5f;         // normal offset, texels (1.5 shifted low-sun patches)
    float sun_angular_diameter_deg = 0.53f;  // the renderers' sun disc
    float specular_strength = 0.0f;          // Blinn-Phong, off: the bake is Lambert
    float specular_exponent = 32.0f;
    // Direct light drawn at S x S samples per pixel and resolved with Cycles'
    // pixel filter (Blackman-Harris, 3 px across), so its edges match the
    // bake's (docs/runtime.md, "Anti-aliasing"); 1: one sample at the pixel
    // centre. Sky and indirect light are the pack's (already filtered) images.
    int supersampling = 1;
    // The direct pass drawn P times (1, 2, 4 or 8), the S x S grid shifted
    // each time by one of Direct3D's standard P-sample positions within a
    // sample's cell, every pass resolved with the pixel filter at its own
    // sample positions and the results averaged: S x S x P samples in a
    // rotated pattern at the memory of S x S, for P times the direct pass's
    // cost. A regular grid aliases a sliver thinner than 1/S pixel that runs
    // almost along it (docs/runtime.md "Anti-aliasing"). Applies wherever the
    // frame is supersampled or P > 1.
    int jitter_passes = 1;
    IndirectLookup lookup = IndirectLookup::ScreenPca;
};

// The pack's indirect light and sky on the GPU, for any fragment shader that
// includes shaders/sunlapse_indirect.glsl.
class IndirectLight {
  public:
    // Uploads the pack: in ScreenPca, K basis images (+ the mean) in one
    // half-float texture array; in ScreenTwoFrame (the paper's path, for the
    // benchmark), every keyframe's full indirect image instead. Plus the sky.
    // Cubemap and atlas packs are uploaded as ScreenPca's and looked up as
    // their mode says (lookup_for_pack(): `lookup` matters for screen packs).
    explicit IndirectLight(const Pack& pack, IndirectLookup lookup = IndirectLookup::ScreenPca);
    ~IndirectLight();
    IndirectLight(const IndirectLight&) = delete;
    IndirectLight& operator=(const IndirectLight&) = delete;

    // Per frame: only the uniform buffer changes.
    void set_minute(double minute);  // weights_at + sun_at of the pack
    void set_inputs(const FrameInputs& inputs);
    // Binds the uniform buffer and the textures where the include expects them.
    void bind() const;

    // Nearest-texel lookups (the default) are exact, and cheapest, when the
    // frame has the pack's pixel size; switch to bilinear for any other size.
    void set_linear_filtering(bool linear);

    IndirectLookup lookup() const;
    // Bytes of texture memory the uploaded images take (array + sky + an atlas
    // pack's sky environment).
    std::size_t texture_bytes() const;
    const SunlapseIndirectUniforms& uniforms() const;

    // The text of shaders/sunlapse_indirect.glsl, for a host's shader.
    static std::string glsl_include();

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// A mesh added at run time (`--add`): direct light and shadows of its own,
// casts shadows onto the scene; sky and indirect light from the pack's
// irradiance probes when it has them (docs/probes.md), else from the
// screen-space images behind it.
struct DynamicObject {
    GltfScene scene;
    glm::vec3 position_m{0.0f};  // where the object's origin goes, world
    float scale = 1.0f;
};

class Renderer {
  public:
    // The camera is the pack's (screen mode: the basis images are its renders);
    // screen packs are drawn at the pack's aspect, cubemap and atlas packs at
    // the frame's (default size: default_output_size()). Throws Error for a
    // pack whose mode this renderer cannot draw, an atlas pack over a scene
    // with a mesh without TEXCOORD_1 (naming it), or GL errors while uploading.
    Renderer(const Pack& pack, const GltfScene& scene, const GltfCamera& camera,
             RendererSettings settings = {});
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    void add_object(const DynamicObject& object);

    // The frame's pixel size (default: default_output_size(pack)). Screen
    // packs must keep the pack's aspect within 1 % (throws Error otherwise);
    // cubemap and atlas packs take any.
    void set_output_size(int width, int height);
    int width() const;
    int height() const;

    // The view override (glTF world axes, metres; default: the named
    // camera). Atlas packs take any eye, target and 0 < yfov < 180; cubemap
    // packs only turning (and zooming) at the named camera's position; screen
    // packs no other view than the named camera's. Throws Error saying why
    // (check_view_for_mode(), lookup_modes.h). Up is +Y (camera_to_world()).
    void set_view(const glm::vec3& eye_m, const glm::vec3& target_m, float yfov_deg);
    void set_view(const CameraView& view);
    const CameraView& view() const;

    // Draws the frame into the renderer's linear HDR framebuffer. on_pass,
    // when given, is called after each of the frame's direct-light passes
    // (RendererSettings::jitter_passes) has finished on the GPU, with the
    // passes done and their count: a progress bar for stills that take
    // minutes (the wait for the GPU costs a frame in flight, so a viewer
    // passes none).
    void render(const FrameInputs& inputs,
                const std::function<void(int done, int passes)>& on_pass = nullptr);
    // The last frame: linear RGB radiance, row 0 at the top.
    Image read_linear() const;
    // The last frame tone-mapped on the GPU (exposure, ACES fit, 1/2.2), RGB in [0, 1].
    Image read_display(float exposure) const;
    // Tone-maps the last frame into `framebuffer` (0: the window) of the given size.
    void draw_display(unsigned framebuffer, int width, int height, float exposure) const;

    // Texture memory: the pack's images, and all of it (pack + shadow map +
    // framebuffers + albedo textures).
    std::size_t indirect_texture_bytes() const;
    std::size_t texture_bytes() const;
    const IndirectLight& indirect() const;
    // GPU time of the last render() in ms from a GL timer query (waits for it).
    double last_gpu_ms() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

namespace gl {
// The embedded text of shaders/<name> with its #include lines resolved (for
// hosts, tools and tests; SUNLAPSE_SHADER_DIR in the environment overrides).
std::string shader_text(const std::string& name);
}  // namespace gl

}  // namespace sunlapse
