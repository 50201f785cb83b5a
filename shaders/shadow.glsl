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

// d(shadow depth)/d(shadow uv) along the receiver's plane (normal n, world
// space), clamped where the plane is nearly parallel to the sun.
vec2 receiver_depth_slope(vec3 n) {
    vec3 ns = mat3(light_normal_matrix) * n;
    return clamp(-ns.xy / max(abs(ns.z), 1e-4) * sign(ns.z), vec2(-4.0), vec2(4.0));
}

// A distant disc light's visibility: the bilinear compares of a disc of
// diameter_texels (the penumbra), on a 7 x 7 grid masked to the disc (37
// taps), each against the receiver's plane there.
float shadow_pcf_disc(vec2 uv, float depth, vec2 slope_uv, float diameter_texels) {
    const int r = 3;
    float step_uv = diameter_texels / float(2 * r + 1) / shadow_size_texels;
    float lit = 0.0;
    float n = 0.0;
    for (int y = -r; y <= r; ++y)
        for (int x = -r; x <= r; ++x) {
            if (x * x + y * y > r * r + r) continue;  // inside radius r + 1/2
            vec2 offset = vec2(x, y) * step_uv;
            lit += texture(shadow_compare, vec3(uv + offset, depth + dot(slope_uv, offset)));
            n += 1.0;
        }
    return lit / n;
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
    // widest penumbra the depth range allows, capped at 16 texels. Every tap,
    // of the search and of the filter, compares against the receiver's plane
    // at the tap (receiver plane depth bias), not its depth at the centre: a
    // sloped receiver then neither shadows itself nor counts as its own blocker.
    vec2 slope_uv = receiver_depth_slope(n);
    float texel = 1.0 / shadow_size_texels;
    float max_penumbra_texels =
        2.0 * sun_tan_half_angle * shadow_depth_range_m * s.z / shadow_texel_world_m;
    float search = clamp(max_penumbra_texels * 0.5, 1.0, 16.0) / 3.0;
    float blocker_sum = 0.0;
    float blockers = 0.0;
    for (int y = -3; y <= 3; ++y)
        for (int x = -3; x <= 3; ++x) {
            vec2 offset = vec2(x, y) * search * texel;
            float d = texture(shadow_depth, s.xy + offset).r;
            if (d < depth + dot(slope_uv, offset)) {
                blocker_sum += d;
                blockers += 1.0;
            }
        }
    if (blockers == 0.0) return 1.0;
    float blocker = blocker_sum / blockers;
    float penumbra_m = 2.0 * sun_tan_half_angle * (depth - blocker) * shadow_depth_range_m;
    // The disc spans the penumbra; at least two texels, so that the shadow
    // map's own staircase is always filtered.
    return shadow_pcf_disc(s.xy, depth, slope_uv, max(penumbra_m / shadow_texel_world_m, 2.0));
}
