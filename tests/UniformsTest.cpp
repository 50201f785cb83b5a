// The uniform structs' layout against the std140 rules, computed here from
// the GLSL declarations independently of the structs (pure: no GL). The GL
// tier (RendererGLTest.UniformBlocksMatchTheCppStructs) asks the driver too.
#include <gtest/gtest.h>

#include <cstddef>
#include <string>
#include <vector>

#include "sunlapse/uniforms.h"

namespace sunlapse {
namespace {

enum class Glsl { Float, Int, Vec4, Mat4 };

struct Member {
    Glsl type;
    int array = 0;  // 0: not an array
};

// std140 (GL 4.5 spec, 7.6.2.2): scalars align to 4; vec4 to 16; a mat4 is
// an array of 4 vec4 columns; arrays round each element's stride up to 16;
// the block's size rounds up to 16.
std::vector<std::size_t> std140_offsets(const std::vector<Member>& members, std::size_t& size) {
    std::vector<std::size_t> offsets;
    std::size_t offset = 0;
    for (const Member& m : members) {
        std::size_t align = 4, bytes = 4;
        if (m.type == Glsl::Vec4) align = bytes = 16;
        if (m.type == Glsl::Mat4) align = 16, bytes = 64;
        if (m.array > 0) {
            align = std::max<std::size_t>(align, 16);
            bytes = std::max<std::size_t>(bytes, 16) * std::size_t(m.array);
        }
        offset = (offset + align - 1) / align * align;
        offsets.push_back(offset);
        offset += bytes;
    }
    size = (offset + 15) / 16 * 16;
    return offsets;
}

TEST(UniformsTest, SunlapseIndirectIsStd140) {
    // shaders/sunlapse_indirect.glsl, block SunlapseIndirect, in order.
    std::size_t size = 0;
    const auto o = std140_offsets({{Glsl::Vec4, kMaxIndirectSlots / 4},
                                   {Glsl::Int},
                                   {Glsl::Int},
                                   {Glsl::Int},
                                   {Glsl::Int},
                                   {Glsl::Float},
                                   {Glsl::Float},
                                   {Glsl::Int},
                                   {Glsl::Int}},
                                  size);
    using U = SunlapseIndirectUniforms;
    EXPECT_EQ(o[0], offsetof(U, slot_weights));
    EXPECT_EQ(o[1], offsetof(U, layer_count));
    EXPECT_EQ(o[2], offsetof(U, lookup));
    EXPECT_EQ(o[3], offsetof(U, frame_a));
    EXPECT_EQ(o[4], offsetof(U, frame_b));
    EXPECT_EQ(o[5], offsetof(U, sky_scale));
    EXPECT_EQ(o[6], offsetof(U, frame_alpha));
    EXPECT_EQ(o[7], offsetof(U, packed_layers));
    EXPECT_EQ(o[8], offsetof(U, bilinear));
    EXPECT_EQ(size, sizeof(U));
}

TEST(UniformsTest, SceneFrameIsStd140) {
    // shaders/scene_common.glsl, block SceneFrame, in order.
    std::size_t size = 0;
    const auto o = std140_offsets({{Glsl::Mat4},
                                   {Glsl::Mat4},
                                   {Glsl::Mat4},
                                   {Glsl::Vec4},
                                   {Glsl::Vec4},
                                   {Glsl::Vec4},
                                   {Glsl::Vec4},
                                   {Glsl::Float},
                                   {Glsl::Float},
                                   {Glsl::Float},
                                   {Glsl::Float},
                                   {Glsl::Int},
                                   {Glsl::Int},
                                   {Glsl::Int},
                                   {Glsl::Float},
                                   {Glsl::Float},
                                   {Glsl::Float},
                                   {Glsl::Float},
                                   {Glsl::Float}},
                                  size);
    using U = SceneFrameUniforms;
    const std::vector<std::size_t> cpp = {offsetof(U, view_projection),
                                          offsetof(U, light_view_projection),
                                          offsetof(U, light_normal_matrix),
                                          offsetof(U, sun_direction),
                                          offsetof(U, sun_irradiance),
                                          offsetof(U, camera_position),
                                          offsetof(U, viewport),
                                          offsetof(U, shadow_size_texels),
                                          offsetof(U, shadow_texel_world_m),
                                          offsetof(U, shadow_depth_range_m),
                                          offsetof(U, sun_tan_half_angle),
                                          offsetof(U, shadow_filter),
                                          offsetof(U, pcf_radius_texels),
                                          offsetof(U, terms),
                                          offsetof(U, shadow_bias_texels),
                                          offsetof(U, exposure),
                                          offsetof(U, specular_strength),
                                          offsetof(U, specular_exponent),
                                          offsetof(U, pad0)};
    EXPECT_EQ(o, cpp);
    EXPECT_EQ(size, sizeof(U));
}

TEST(UniformsTest, DrawIsStd140) {
    std::size_t size = 0;
    const auto o =
        std140_offsets({{Glsl::Vec4}, {Glsl::Int}, {Glsl::Int}, {Glsl::Int}, {Glsl::Int}}, size);
    EXPECT_EQ(o[1], offsetof(DrawUniforms, has_albedo_texture));
    EXPECT_EQ(o[2], offsetof(DrawUniforms, dynamic_object));
    EXPECT_EQ(size, sizeof(DrawUniforms));
}

// The slot weights are packed four to a vec4 because a float[] would take
// 16 bytes per element in std140; they must reach every slot of every
// packed texel, and the packed texels every layer's three channels.
TEST(UniformsTest, WeightsReachEverySlot) {
    SunlapseIndirectUniforms u;
    EXPECT_EQ(sizeof(u.slot_weights),
              sizeof(float) * std::size_t(kMaxPackedLayers * kHalvesPerTexel));
    EXPECT_GE(kMaxPackedLayers * kHalvesPerTexel, 3 * kMaxIndirectLayers);
}

}  // namespace
}  // namespace sunlapse
