// Sun visibility from the orthographic shadow map. The same depth texture is
// bound twice: with depth comparison (hardware 2x2 bilinear PCF per tap) and
// raw (for the blocker search of PCSS).
layout(binding = 2) uniform sampler2DShadow shadow_compare;
layout(binding = 5) uniform sampler2D shadow_depth;

// Percentage-closer filter: a (2r+1)^2 grid of bilinear compares spaced
// step_texels apart, so the kernel's width follows the penumbra.
float shadow_pcf(vec2 uv, float depth, float step_texels, int r) {
    float texel = 1.0 / shadow_size_texels;
    float lit = 0.0;
    for (int y = -r; y <= r; ++y)
        for (int x = -r; x <= r; ++x)
            lit += texture(shadow_compare, vec3(uv + vec2(x, y) * step_texels * texel, depth));
    float n = float(2 * r + 1);
    return lit / (n * n);
}

// world: the shaded point, n: its normal, ndl: cos of the sun's incidence.
float sun_visibility(vec3 world, vec3 n, float ndl) {
    // Normal offset (in shadow texels) keeps a surface from shadowing itself,
    // more so at grazing sun where one texel spans more depth.
    float slope = sqrt(max(1.0 - ndl * ndl, 0.0)) / max(ndl, 0.05);
    vec3 p = world + n * shadow_texel_world_m * shadow_bias_texels;
    vec4 clip = light_view_projection * vec4(p, 1.0);
    vec3 s = clip.xyz / clip.w * 0.5 + 0.5;
    if (any(lessThan(s.xy, vec2(0.0))) || any(greaterThan(s.xy, vec2(1.0)))) return 1.0;
    float depth = s.z - min(slope, 4.0) * shadow_texel_world_m / shadow_depth_range_m * 0.5;
    if (shadow_filter == SHADOW_FILTER_HARDWARE) return texture(shadow_compare, vec3(s.xy, depth));
    int r = max(pcf_radius_texels, 1);
    if (shadow_filter == SHADOW_FILTER_PCF) return shadow_pcf(s.xy, depth, 1.0, r);

    // PCSS for a distant disc light: the penumbra is (receiver - blocker)
    // distance times the sun's angular diameter. Search for blockers over the
    // widest penumbra the depth range allows, capped at 16 texels.
    float texel = 1.0 / shadow_size_texels;
    float max_penumbra_texels =
        2.0 * sun_tan_half_angle * shadow_depth_range_m * s.z / shadow_texel_world_m;
    float search = clamp(max_penumbra_texels * 0.5, 1.0, 16.0) / 3.0;
    float blocker_sum = 0.0;
    float blockers = 0.0;
    for (int y = -3; y <= 3; ++y)
        for (int x = -3; x <= 3; ++x) {
            float d = texture(shadow_depth, s.xy + vec2(x, y) * search * texel).r;
            if (d < depth) {
                blocker_sum += d;
                blockers += 1.0;
            }
        }
    if (blockers == 0.0) return 1.0;
    float blocker = blocker_sum / blockers;
    float penumbra_m = 2.0 * sun_tan_half_angle * (depth - blocker) * shadow_depth_range_m;
    // The kernel spans the penumbra; at least one texel step so that the
    // shadow map's own staircase is always filtered.
    float step_texels = max(penumbra_m / shadow_texel_world_m / float(2 * r), 1.0 / float(r));
    return shadow_pcf(s.xy, depth, step_texels, r);
}
