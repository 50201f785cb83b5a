#version 450 core
// Atlas packs: L_sky + L_indirect = albedo (s(t) Sky(uv1) + max(0, mean +
// sum c_k B_k(uv1))), added (blend ONE, ONE) to the direct light. The atlas
// holds light per unit albedo (what a white Lambert surface reflects there),
// so the albedo is this fragment's own, exactly as the direct light's.
#include "scene_common.glsl"
#include "sunlapse_indirect.glsl"

layout(binding = 3) uniform sampler2D albedo_texture;  // sRGB8: decoded to linear

in vec2 v_uv;
in vec2 v_uv1;

layout(location = 0) out vec4 out_radiance;

void main() {
    // Objects added at run time have no place in the atlas: no baked light.
    if (dynamic_object != 0) {
        out_radiance = vec4(0.0);
        return;
    }
    vec3 albedo = base_color.rgb;
    if (has_albedo_texture != 0) albedo *= texture(albedo_texture, v_uv).rgb;
    vec3 light = vec3(0.0);
    if ((terms & TERM_SKY) != 0) light += sunlapse_sky_atlas(v_uv1);
    if ((terms & TERM_INDIRECT) != 0) light += sunlapse_indirect_atlas(v_uv1);
    out_radiance = vec4(albedo * light, 0.0);
}
