// The uniform blocks that the runtime's shaders read, declared without GL so
// that their std140 layout is checked by a pure test (tests/UniformsTest.cpp).
// Each struct mirrors a GLSL block byte for byte; change both together:
//   SunlapseIndirectUniforms  <->  shaders/sunlapse_indirect.glsl, block SunlapseIndirect
//   SceneFrameUniforms        <->  shaders/scene_common.glsl, block SceneFrame
//   DrawUniforms              <->  shaders/scene_common.glsl, block Draw
//
// std140 rules used here: vec4 and mat4 columns align to 16 bytes; scalars to
// 4; an array of scalars would get a 16-byte stride, so the weights travel
// packed four to a vec4.
#pragma once

#include <cstddef>
#include <cstdint>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>
#include <glm/ext/vector_int4.hpp>

namespace sunlapse {

// Layers the indirect light may have: K basis images plus the mean image
// (which is just one more layer with a constant weight of 1). 128: the demo
// day's closed loop needs K = 73 (docs/import.md "The demo day"); the weights
// are then 1.5 KiB of the uniform block (GL guarantees 16 KiB) and the packed
// array 48 layers (GL guarantees 256).
inline constexpr int kMaxIndirectLayers = 128;
// The layers' RGB values are stored as packed halves: for a pixel, the 3 L
// values (layer l, channel c at slot j = 3 l + c) fill RGBA32UI texels of 8
// halves each, slot j in packed layer j / 8, component (j % 8) / 2, low half
// first. One fetch then brings 8 values (2.7 layers) instead of one layer.
inline constexpr int kHalvesPerTexel = 8;
inline constexpr int kMaxIndirectSlots = 3 * kMaxIndirectLayers;
inline constexpr int kMaxPackedLayers = kMaxIndirectSlots / kHalvesPerTexel;

// Uniform-buffer binding points and texture units; the GLSL uses the same numbers.
inline constexpr int kSceneFrameBinding = 0;
inline constexpr int kIndirectBinding = 1;
inline constexpr int kDrawBinding = 2;
inline constexpr int kIndirectArrayUnit = 0;
inline constexpr int kSkyUnit = 1;
inline constexpr int kShadowMapUnit = 2;
inline constexpr int kAlbedoUnit = 3;
inline constexpr int kLinearImageUnit = 4;
inline constexpr int kShadowDepthUnit = 5;
inline constexpr int kIndirectPackedUnit = 6;
inline constexpr int kSkyEnvironmentUnit = 7;  // atlas packs' background (atlas_background.frag)
// The renderer's own passes for the cubemap and atlas lookups (not the host
// include): where on screen a pixel's view ray goes (docs/runtime-modes.md).
inline constexpr int kViewRayLocation = 0;  // uniform mat3 in cubemap_light.frag

// How the indirect light of a fragment is looked up (one branch each in
// sunlapse_indirect.glsl; docs/runtime-modes.md has the formulas).
enum class IndirectLookup : std::int32_t {
    ScreenPca = 0,       // sum_k c_k(t) B_k(screen uv), clamped at 0 (ours)
    ScreenTwoFrame = 1,  // lerp of two full keyframe images (the paper's path)
    Cubemap = 2,         // the same sum at the view direction's texel of a 6-face strip
    Atlas = 3,           // the same sum at the fragment's TEXCOORD_1, times its albedo
};

// Which terms of L = L_direct + s(t) L_sky + max(0, sum c_k B_k) are drawn.
enum LayerBits : std::int32_t {
    kLayerDirect = 1,
    kLayerIndirect = 2,
    kLayerSky = 4,
    kLayerAll = 7,
};

struct SunlapseIndirectUniforms {
    // The weight of each packed slot j = 3 l + c (see kHalvesPerTexel): c_l(t)
    // of its layer l, the mean's weight for the mean layer; in slot_weights[j / 4][j % 4].
    glm::vec4 slot_weights[kMaxIndirectSlots / 4];
    // RGB layers (K, +1 with a mean; T in the two-frame path; 0: no indirect
    // light at this minute), the IndirectLookup, the two keyframes of the
    // two-frame path (-1: a dark sample of the sun table, black).
    std::int32_t layer_count = 0;
    std::int32_t lookup = 0;
    std::int32_t frame_a = 0;
    std::int32_t frame_b = 0;
    float sky_scale = 0;             // s(t)
    float frame_alpha = 0;           // two-frame path: weight of frame_b
    std::int32_t packed_layers = 0;  // ceil(3 L / 8)
    std::int32_t bilinear = 0;       // 1 when the frame is not the pack's size
};

struct SceneFrameUniforms {
    glm::mat4 view_projection{1.0f};        // world -> clip of the scene's camera
    glm::mat4 light_view_projection{1.0f};  // world -> clip of the sun's shadow map
    // World normals -> the shadow map's clip space: the inverse transpose of
    // light_view_projection's 3 x 3, once per frame (the PCSS receiver plane).
    glm::mat4 light_normal_matrix{1.0f};
    glm::vec4 sun_direction{0, 1, 0, 0};  // xyz: unit vector toward the sun, world
    glm::vec4 sun_irradiance{0};          // rgb: W/m^2 on a surface facing the sun
    glm::vec4 camera_position{0};         // xyz, world
    glm::vec4 viewport{1, 1, 1, 1};       // width, height, 1/width, 1/height in pixels
    // Shadow map: its size in texels, the world size of one texel, the depth
    // range in metres of the orthographic volume, tan of the sun's angular radius.
    float shadow_size_texels = 0;
    float shadow_texel_world_m = 0;
    float shadow_depth_range_m = 0;
    float sun_tan_half_angle = 0;
    std::int32_t shadow_filter = 0;  // ShadowFilter
    std::int32_t pcf_radius_texels = 0;
    std::int32_t terms = kLayerAll;  // LayerBits
    float shadow_bias_texels = 0;
    float exposure = 1;
    float specular_strength = 0;  // Blinn-Phong, off (0) by default as in the bake
    float specular_exponent = 32;
    float pad0 = 0;
};

// Per draw call: the material and whether this is a dynamic (--add) object.
struct DrawUniforms {
    glm::vec4 base_color{1.0f};  // linear RGBA factor (glTF baseColorFactor)
    std::int32_t has_albedo_texture = 0;
    std::int32_t dynamic_object = 0;
    std::int32_t pad0 = 0;
    std::int32_t pad1 = 0;
};

// Irradiance probes for added objects (docs/probes.md); mirrors block
// SunlapseProbes of shaders/sunlapse_probes.glsl. The probes' SH at the
// frame's minute sit in an RGBA32F texture of 2 x 9 texels per probe row:
// texel (i, p) the indirect coefficient i of probe p, (9 + i, p) its sky
// coefficient times s(t) (ProbeField, probe_field.h).
inline constexpr int kProbeBinding = 5;
inline constexpr int kProbeShUnit = 12;
struct SunlapseProbeUniforms {
    glm::vec4 origin{0.0f};     // xyz: probe (0, 0, 0), world metres; w: 1 when there are probes
    glm::vec4 spacing_m{1.0f};  // xyz
    glm::ivec4 counts{1};       // xyz
};

// std140 checks: offsets must equal what the GLSL compiler computes.
static_assert(sizeof(glm::vec4) == 16 && sizeof(glm::mat4) == 64);
static_assert(offsetof(SunlapseIndirectUniforms, layer_count) == 1536);
static_assert(offsetof(SunlapseIndirectUniforms, sky_scale) == 1552);
static_assert(sizeof(SunlapseIndirectUniforms) == 1568);
static_assert(sizeof(SunlapseIndirectUniforms) % 16 == 0);
static_assert(offsetof(SceneFrameUniforms, light_view_projection) == 64);
static_assert(offsetof(SceneFrameUniforms, light_normal_matrix) == 128);
static_assert(offsetof(SceneFrameUniforms, sun_direction) == 192);
static_assert(offsetof(SceneFrameUniforms, viewport) == 240);
static_assert(offsetof(SceneFrameUniforms, shadow_size_texels) == 256);
static_assert(offsetof(SceneFrameUniforms, shadow_filter) == 272);
static_assert(offsetof(SceneFrameUniforms, exposure) == 288);
static_assert(sizeof(SceneFrameUniforms) == 304);
static_assert(offsetof(DrawUniforms, has_albedo_texture) == 16);
static_assert(sizeof(DrawUniforms) == 32);
static_assert(offsetof(SunlapseProbeUniforms, counts) == 32);
static_assert(sizeof(SunlapseProbeUniforms) == 48);

}  // namespace sunlapse
