#version 450 core
// Cubemap packs: s(t) L_sky + max(0, sum c_k B_k) looked up by the view
// direction of every pixel, added (blend ONE, ONE) to the direct light already
// drawn. The light depends only on the direction, so, as in screen mode, one
// full-screen pass covers scene geometry, dynamic objects (the light of what
// is behind them) and the sky alike. The direction through a pixel is the
// fragment's normalize(world_position - camera_position), computed from the
// pixel instead of a rasterized position (docs/runtime-modes.md).
#include "scene_common.glsl"
#include "sunlapse_indirect.glsl"

// World ray through NDC (x, y): view_ray * vec3(x, y, 1) = x tan(fov_x/2) R +
// y tan(fov_y/2) U + F for the camera's right R, up U and forward F.
layout(location = 0) uniform mat3 view_ray;  // sunlapse::kViewRayLocation

layout(location = 0) out vec4 out_radiance;

void main() {
    vec2 ndc = gl_FragCoord.xy * viewport.zw * 2.0 - 1.0;
    vec3 d = normalize(view_ray * vec3(ndc, 1.0));
    vec3 radiance = vec3(0.0);
    if ((terms & TERM_SKY) != 0) radiance += sunlapse_sky_direction(d);
    if ((terms & TERM_INDIRECT) != 0) radiance += sunlapse_indirect_direction(d);
    out_radiance = vec4(radiance, 0.0);
}
