// sunlapse's irradiance probes for objects added at run time (docs/probes.md):
// a self-contained include, like sunlapse_indirect.glsl. C++ mirror of the
// block: sunlapse::SunlapseProbeUniforms (runtime/include/sunlapse/uniforms.h);
// CPU twin of sunlapse_probe_light(): sunlapse::probe_radiance (probe_field.h).
//
//   sunlapse_probe_light(world_m, n, terms) = max(0, indirect(x) . Y(n)) [terms & 2]
//                                           + max(0, sky(x) . Y(n))      [terms & 4]
// with indirect and sky the order-2 SH (of E/pi) trilinearly interpolated
// between the 8 probes around x (clamped to the grid), probes inside geometry
// (alpha 0 in texel (0, p)) left out and the others' weights renormalised.
// Radiance per unit albedo, the bake's units: multiply by the surface's albedo.

layout(std140, binding = 5) uniform SunlapseProbes {
    vec4 sunlapse_probe_origin;   // xyz metres; w: 1 when the pack has probes
    vec4 sunlapse_probe_spacing;  // xyz metres
    ivec4 sunlapse_probe_counts;  // xyz
};
// RGBA32F, 18 x P: texel (i, p) indirect SH coefficient i of probe p, (9 + i, p) sky x s(t);
// alpha of (0, p): 1 for a probe that light reaches, 0 for one inside geometry.
layout(binding = 12) uniform sampler2D sunlapse_probe_sh;

bool sunlapse_probes_present() {
    return sunlapse_probe_origin.w > 0.5;
}

// The real SH basis, polar axis +Y (sunlapse::sh_basis).
void sunlapse_sh_basis(vec3 d, out float y[9]) {
    y[0] = 0.282095;
    y[1] = 0.488603 * d.z;
    y[2] = 0.488603 * d.y;
    y[3] = 0.488603 * d.x;
    y[4] = 1.092548 * d.x * d.z;
    y[5] = 1.092548 * d.z * d.y;
    y[6] = 0.315392 * (3.0 * d.y * d.y - 1.0);
    y[7] = 1.092548 * d.x * d.y;
    y[8] = 0.546274 * (d.x * d.x - d.z * d.z);
}

vec3 sunlapse_probe_light(vec3 world_m, vec3 n, int terms) {
    ivec3 counts = sunlapse_probe_counts.xyz;
    vec3 g = clamp((world_m - sunlapse_probe_origin.xyz) / sunlapse_probe_spacing.xyz, vec3(0.0),
                   vec3(counts - 1));
    ivec3 base = min(ivec3(floor(g)), max(counts - 2, ivec3(0)));
    vec3 f = vec3(greaterThan(counts, ivec3(1))) * (g - vec3(base));
    float y[9];
    sunlapse_sh_basis(n, y);
    vec3 indirect = vec3(0.0), sky = vec3(0.0);
    float total = 0.0;
    for (int corner = 0; corner < 8; ++corner) {
        ivec3 step = ivec3(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
        vec3 w3 = mix(1.0 - f, f, vec3(step));
        ivec3 c = min(base + step, counts - 1);
        int p = c.x + counts.x * (c.y + counts.y * c.z);
        float w = w3.x * w3.y * w3.z * texelFetch(sunlapse_probe_sh, ivec2(0, p), 0).a;
        if (w == 0.0) continue;
        total += w;
        // Evaluating each probe at n and then blending equals blending the
        // coefficients (both are linear), and needs no coefficient array.
        for (int i = 0; i < 9; ++i) {
            indirect += w * y[i] * texelFetch(sunlapse_probe_sh, ivec2(i, p), 0).rgb;
            sky += w * y[i] * texelFetch(sunlapse_probe_sh, ivec2(9 + i, p), 0).rgb;
        }
    }
    vec3 radiance = vec3(0.0);
    if (total == 0.0) return radiance;  // every probe around is inside geometry
    indirect /= total;
    sky /= total;
    if ((terms & 2) != 0) radiance += max(indirect, vec3(0.0));
    if ((terms & 4) != 0) radiance += max(sky, vec3(0.0));
    return radiance;
}
