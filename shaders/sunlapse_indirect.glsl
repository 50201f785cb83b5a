// sunlapse's indirect light and sky for one fragment: the one file a host
// engine needs. Self-contained; paste it (or #include it) after "#version 450".
//
// Bind, before drawing (sunlapse::IndirectLight::bind() does all three):
//   uniform buffer  SUNLAPSE_INDIRECT_BINDING  block SunlapseIndirect (std140; the
//                   C++ mirror is sunlapse::SunlapseIndirectUniforms in uniforms.h)
//   texture unit    SUNLAPSE_LAYERS_UNIT       sampler2DArray: the K basis images B_k,
//                   then the mean image (weight 1), linear RGB, half float
//   texture unit    SUNLAPSE_SKY_UNIT          sampler2D: the sky-only image at scale 1
// Override the three numbers by #defining them before this file.
//
// Screen mode: the images are renders of the pack's fixed camera, so a
// fragment looks them up where it lands on screen: screen_uv = gl_FragCoord.xy
// / viewport size, (0, 0) at the bottom left as in GL. Radiance units are the
// bake's (W/(m^2 sr) per channel); add the result to your direct light.
#ifndef SUNLAPSE_INDIRECT_GLSL
#define SUNLAPSE_INDIRECT_GLSL

#ifndef SUNLAPSE_INDIRECT_BINDING
#define SUNLAPSE_INDIRECT_BINDING 1
#endif
#ifndef SUNLAPSE_LAYERS_UNIT
#define SUNLAPSE_LAYERS_UNIT 0
#endif
#ifndef SUNLAPSE_SKY_UNIT
#define SUNLAPSE_SKY_UNIT 1
#endif

#define SUNLAPSE_LOOKUP_SCREEN_PCA 0
#define SUNLAPSE_LOOKUP_SCREEN_TWO_FRAME 1

layout(std140, binding = SUNLAPSE_INDIRECT_BINDING) uniform SunlapseIndirect {
    vec4 sunlapse_weights[16];  // c_k(t), layer k in [k / 4][k % 4]
    int sunlapse_layer_count;   // 0: no indirect light at this minute
    int sunlapse_lookup;        // SUNLAPSE_LOOKUP_*
    int sunlapse_frame_a;       // two-frame path: the keyframes around t
    int sunlapse_frame_b;
    float sunlapse_sky_scale;   // s(t)
    float sunlapse_frame_alpha; // two-frame path: weight of frame b
    float sunlapse_pad0;
    float sunlapse_pad1;
};

layout(binding = SUNLAPSE_LAYERS_UNIT) uniform sampler2DArray sunlapse_layers;
layout(binding = SUNLAPSE_SKY_UNIT) uniform sampler2D sunlapse_sky_image;

// Images are stored top row first; GL's screen has y up.
vec2 sunlapse_image_uv(vec2 screen_uv) { return vec2(screen_uv.x, 1.0 - screen_uv.y); }

// max(0, mean + sum_k c_k(t) B_k) at the fragment (paper eq. 2's indirect
// term, reconstructed from the PCA basis instead of two stored frames).
vec3 sunlapse_indirect(vec2 screen_uv) {
    if (sunlapse_layer_count == 0) return vec3(0.0);
    vec2 st = sunlapse_image_uv(screen_uv);
    vec3 sum = vec3(0.0);
    if (sunlapse_lookup == SUNLAPSE_LOOKUP_SCREEN_TWO_FRAME) {
        vec3 a = texture(sunlapse_layers, vec3(st, float(sunlapse_frame_a))).rgb;
        vec3 b = texture(sunlapse_layers, vec3(st, float(sunlapse_frame_b))).rgb;
        sum = mix(a, b, sunlapse_frame_alpha);
    } else {
        for (int k = 0; k < sunlapse_layer_count; ++k)
            sum += sunlapse_weights[k >> 2][k & 3] *
                   texture(sunlapse_layers, vec3(st, float(k))).rgb;
    }
    return max(sum, vec3(0.0));
}

// s(t) * L_sky at the fragment.
vec3 sunlapse_sky(vec2 screen_uv) {
    return sunlapse_sky_scale * texture(sunlapse_sky_image, sunlapse_image_uv(screen_uv)).rgb;
}

#endif  // SUNLAPSE_INDIRECT_GLSL
