#version 450 core
// Atlas packs' background: s(t) x the pack's sky_environment, the sky-only
// background at scale 1 as a cubemap strip (N x 6N, sunlapse/cubemap.h),
// looked up by the pixel's view direction where no surface was drawn
// (docs/atlas.md "The sky in atlas views"). Cycles shows the world there.
#include "scene_common.glsl"
#include "sunlapse_indirect.glsl"

// World ray through NDC (x, y): view_ray * vec3(x, y, 1), as cubemap_light.frag.
layout(location = 0) uniform mat3 view_ray;  // sunlapse::kViewRayLocation
// 2 / the bound framebuffer's size in pixels: the pass may draw supersampled,
// where SceneFrame's viewport is the output's.
layout(location = 1) uniform vec2 ndc_per_pixel;
layout(binding = 7) uniform sampler2D sky_environment;  // sunlapse::kSkyEnvironmentUnit

layout(location = 0) out vec4 out_radiance;

vec3 environment_texel(ivec2 p) { return texelFetch(sky_environment, p, 0).rgb; }

void main() {
    if ((terms & TERM_SKY) == 0) discard;
    vec2 ndc = gl_FragCoord.xy * ndc_per_pixel - 1.0;
    vec3 d = normalize(view_ray * vec3(ndc, 1.0));
    int n = textureSize(sky_environment, 0).x;
    vec3 p = sunlapse_cube_position(d, n);
    // Bilinear, clamped inside the face so that no face takes its neighbour's texels.
    int top = int(p.z) * n;
    ivec2 lo = ivec2(0, top), hi = ivec2(n - 1, top + n - 1);
    vec2 q = p.xy - 0.5;
    ivec2 i0 = ivec2(floor(q));
    vec2 f = q - vec2(i0);
    ivec2 a = clamp(i0, lo, hi), b = clamp(i0 + 1, lo, hi);
    vec3 upper = mix(environment_texel(a), environment_texel(ivec2(b.x, a.y)), f.x);
    vec3 lower = mix(environment_texel(ivec2(a.x, b.y)), environment_texel(b), f.x);
    out_radiance = vec4(sunlapse_sky_scale * mix(upper, lower, f.y), 0.0);
}
