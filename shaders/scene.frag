#version 450 core
#include "scene_common.glsl"
#include "shadow.glsl"
#include "sunlapse_probes.glsl"

layout(binding = 3) uniform sampler2D albedo_texture;  // sRGB8: the GPU decodes to linear

in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;

// Direct light only: sky and indirect light depend on the pixel alone in
// screen mode, so screen_light.frag adds them once per pixel afterwards,
// not once per (possibly hidden) fragment.
layout(location = 0) out vec4 out_radiance;  // linear RGB, the bake's units

void main() {
    vec3 albedo = base_color.rgb;
    if (has_albedo_texture != 0) albedo *= texture(albedo_texture, v_uv).rgb;

    // Two-sided shading as in Cycles: the normal faces the viewer.
    vec3 n = normalize(v_normal);
    vec3 to_eye = normalize(camera_position.xyz - v_world);
    if (dot(n, to_eye) < 0.0) n = -n;

    vec3 radiance = vec3(0.0);
    if ((terms & TERM_DIRECT) != 0) {
        vec3 l = sun_direction.xyz;
        float ndl = dot(n, l);
        if (ndl > 0.0) {
            float visible = sun_visibility(v_world, n, ndl);
            // Lambert: a white surface facing a sun of irradiance E has radiance E / pi.
            vec3 brdf = albedo / PI;
            if (specular_strength > 0.0) {
                vec3 h = normalize(l + to_eye);
                // Normalized Blinn-Phong, so the lobe integrates to specular_strength.
                brdf += vec3(specular_strength * (specular_exponent + 8.0) / (8.0 * PI) *
                             pow(max(dot(n, h), 0.0), specular_exponent));
            }
            radiance += brdf * sun_irradiance.rgb * ndl * visible;
        }
    }
    // Added objects in a pack with probes take their sky and indirect light
    // from the probes here; alpha 0 keeps the light passes off them.
    bool probe_lit = dynamic_object != 0 && sunlapse_probes_present();
    if (probe_lit) radiance += albedo * sunlapse_probe_light(v_world, n, terms);
    out_radiance = vec4(radiance, probe_lit ? 0.0 : 1.0);
}
