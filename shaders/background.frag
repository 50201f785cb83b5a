#version 450 core
// Where the camera sees no geometry the bake still has light: the sky image
// (the sky itself, seen directly) and whatever indirect light the pack holds
// there. No direct term: the sun's disc is not drawn.
#include "scene_common.glsl"
#include "sunlapse_indirect.glsl"

layout(location = 0) out vec4 out_radiance;

void main() {
    vec2 screen_uv = gl_FragCoord.xy * viewport.zw;
    vec3 radiance = vec3(0.0);
    if ((terms & TERM_SKY) != 0) radiance += sunlapse_sky(screen_uv);
    if ((terms & TERM_INDIRECT) != 0) radiance += sunlapse_indirect(screen_uv);
    out_radiance = vec4(radiance, 1.0);
}
