#version 450 core
// s(t) L_sky + max(0, sum c_k B_k) for every pixel, added (blend ONE, ONE) to
// the direct light already drawn. In screen mode both depend only on where
// the pixel is, so this covers scene geometry, dynamic objects (which take
// the light of what is behind them, as in the paper: no colour bleeding of
// their own) and the sky seen where there is no geometry, once per pixel.
#include "scene_common.glsl"
#include "sunlapse_indirect.glsl"

layout(location = 0) out vec4 out_radiance;

void main() {
    vec2 screen_uv = gl_FragCoord.xy * viewport.zw;
    vec3 radiance = vec3(0.0);
    if ((terms & TERM_SKY) != 0) radiance += sunlapse_sky(screen_uv);
    if ((terms & TERM_INDIRECT) != 0) radiance += sunlapse_indirect(screen_uv);
    out_radiance = vec4(radiance, 0.0);
}
