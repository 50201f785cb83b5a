#version 450 core
// Atlas packs' background: s(t) x the pack's sky_environment, the sky-only
// background at scale 1 as a cubemap strip (N x 6N, sunlapse/cubemap.h),
// looked up by the pixel's view direction where no surface was drawn
// (docs/atlas.md "The sky in atlas views"). Cycles shows the world there.
// The lookup is the host include's sunlapse_sky_environment(), so a host
// engine draws the same background; IndirectLight binds the strip.
#include "scene_common.glsl"
#include "sunlapse_indirect.glsl"

// World ray through NDC (x, y): view_ray * vec3(x, y, 1), as cubemap_light.frag.
layout(location = 0) uniform mat3 view_ray;  // sunlapse::kViewRayLocation
// 2 / the bound framebuffer's size in pixels: the pass may draw supersampled,
// where SceneFrame's viewport is the output's.
layout(location = 1) uniform vec2 ndc_per_pixel;
// How far a jittered pass moved the geometry, in NDC: the pixel shows the
// ray through ndc - ndc_shift.
layout(location = 2) uniform vec2 ndc_shift;

layout(location = 0) out vec4 out_radiance;

void main() {
    if ((terms & TERM_SKY) == 0) discard;
    vec2 ndc = gl_FragCoord.xy * ndc_per_pixel - 1.0 - ndc_shift;
    out_radiance = vec4(sunlapse_sky_environment(normalize(view_ray * vec3(ndc, 1.0))), 0.0);
}
