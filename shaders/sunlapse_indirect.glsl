// sunlapse's indirect light and sky for one fragment: the one file a host
// engine needs. Self-contained; paste it (or #include it) after "#version 450".
//
// Bind, before drawing (sunlapse::IndirectLight::bind() does all of them):
//   uniform buffer  SUNLAPSE_INDIRECT_BINDING  block SunlapseIndirect (std140; the
//                   C++ mirror is sunlapse::SunlapseIndirectUniforms in uniforms.h)
//   texture unit    SUNLAPSE_PACKED_UNIT       usampler2DArray, RGBA32UI: the K basis
//                   images B_k and the mean, as packed halves (see below)
//   texture unit    SUNLAPSE_LAYERS_UNIT       sampler2DArray, RGBA16F: the paper's
//                   path only, one full indirect image per keyframe
//   texture unit    SUNLAPSE_SKY_UNIT          sampler2D, RGBA16F: the sky-only image at scale 1
//   texture unit    SUNLAPSE_SKY_ENVIRONMENT_UNIT  sampler2D, RGBA32F: atlas packs' sky-only
//                   background at scale 1 as a cubemap strip (N x 6N); a black 1 x 6
//                   strip for packs without one
// Override the numbers by #defining them before this file.
//
// Packing: for a pixel, layer l's channel c is slot j = 3 l + c; slot j is in
// packed layer j / 8, uint component (j % 8) / 2, low half first. So one
// fetch brings 8 values, and the weight of every slot is in
// sunlapse_slot_weights[j / 4][j % 4].
//
// Three lookups, one per pack mode (sunlapse_lookup says which the bound pack is):
// - screen: the images are renders of the pack's fixed camera, so a fragment
//   looks them up where it lands on screen: sunlapse_indirect(screen_uv) with
//   screen_uv = gl_FragCoord.xy / viewport size, (0, 0) at the bottom left as in GL.
// - cubemap: six faces around the pack's camera position in a vertical strip
//   (N x 6N, face i in rows [iN, (i+1)N), row 0 at the top): looked up by the
//   view direction d = normalize(world_position - camera_position),
//   sunlapse_indirect_direction(d); the camera may turn, not move.
// - atlas: a lightmap over TEXCOORD_1 holding light per unit albedo:
//   sunlapse_indirect_atlas(uv1) and sunlapse_sky_atlas(uv1), which the
//   caller multiplies by the fragment's albedo; any camera. Where no surface
//   is drawn, sunlapse_sky_environment(d) is the sky the bake saw along the
//   world view direction d (the pack's sky_environment x s(t); 0 without one).
// Radiance units are the bake's (W/(m^2 sr) per channel); add the result to
// your direct light.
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
#ifndef SUNLAPSE_PACKED_UNIT
#define SUNLAPSE_PACKED_UNIT 6
#endif
#ifndef SUNLAPSE_SKY_ENVIRONMENT_UNIT
#define SUNLAPSE_SKY_ENVIRONMENT_UNIT 7
#endif

#define SUNLAPSE_LOOKUP_SCREEN_PCA 0
#define SUNLAPSE_LOOKUP_SCREEN_TWO_FRAME 1
#define SUNLAPSE_LOOKUP_CUBEMAP 2
#define SUNLAPSE_LOOKUP_ATLAS 3

layout(std140, binding = SUNLAPSE_INDIRECT_BINDING) uniform SunlapseIndirect {
    vec4 sunlapse_slot_weights[96];  // c_l(t) of slot j = 3 l + c, in [j / 4][j % 4]
    int sunlapse_layer_count;   // RGB layers; 0: no indirect light at this minute
    int sunlapse_lookup;        // SUNLAPSE_LOOKUP_*
    int sunlapse_frame_a;       // two-frame path: the keyframes around t (-1: dark)
    int sunlapse_frame_b;
    float sunlapse_sky_scale;   // s(t)
    float sunlapse_frame_alpha; // two-frame path: weight of frame b
    int sunlapse_packed_layers; // ceil(3 * layers / 8)
    int sunlapse_bilinear;      // 1: the frame is not the pack's size, interpolate
};

layout(binding = SUNLAPSE_LAYERS_UNIT) uniform sampler2DArray sunlapse_layers;
layout(binding = SUNLAPSE_PACKED_UNIT) uniform usampler2DArray sunlapse_packed;
layout(binding = SUNLAPSE_SKY_UNIT) uniform sampler2D sunlapse_sky_image;
layout(binding = SUNLAPSE_SKY_ENVIRONMENT_UNIT) uniform sampler2D sunlapse_sky_environment_image;

// Images are stored top row first; GL's screen has y up.
vec2 sunlapse_image_uv(vec2 screen_uv) { return vec2(screen_uv.x, 1.0 - screen_uv.y); }

// mean + sum_k c_k(t) B_k at one texel of the packed images, unclamped.
vec3 sunlapse_packed_sum(ivec2 texel) {
    vec3 sum = vec3(0.0);
    // The channel of each texel's first slot, (8 p) % 3, counted along
    // (integer modulo is slow on CPU rasterizers).
    int first = 0;
    for (int p = 0; p < sunlapse_packed_layers; ++p) {
        uvec4 t = texelFetch(sunlapse_packed, ivec3(texel, p), 0);
        vec4 lo = vec4(unpackHalf2x16(t.x), unpackHalf2x16(t.y));
        vec4 hi = vec4(unpackHalf2x16(t.z), unpackHalf2x16(t.w));
        vec4 a = lo * sunlapse_slot_weights[2 * p];
        vec4 b = hi * sunlapse_slot_weights[2 * p + 1];
        // Slots 8p .. 8p+7 cycle through the channels starting at (8p) % 3.
        vec3 s = vec3(a.x + a.w + b.z, a.y + b.x + b.w, a.z + b.y);
        sum += first == 0 ? s : (first == 1 ? s.zxy : s.yzx);
        first = first == 0 ? 2 : first - 1;  // +8 slots = +2 channels, mod 3
    }
    return sum;
}

// max(0, mean + sum_k c_k(t) B_k) at the fragment (paper eq. 2's indirect
// term, reconstructed from the PCA basis instead of two stored frames).
vec3 sunlapse_indirect(vec2 screen_uv) {
    if (sunlapse_layer_count == 0) return vec3(0.0);
    vec2 st = sunlapse_image_uv(screen_uv);
    if (sunlapse_lookup == SUNLAPSE_LOOKUP_SCREEN_TWO_FRAME) {
        // Frame -1 is a dark sample of the sun table: no light.
        vec3 a = sunlapse_frame_a < 0 ? vec3(0.0)
                                      : texture(sunlapse_layers, vec3(st, float(sunlapse_frame_a))).rgb;
        vec3 b = sunlapse_frame_b < 0 ? vec3(0.0)
                                      : texture(sunlapse_layers, vec3(st, float(sunlapse_frame_b))).rgb;
        return max(mix(a, b, sunlapse_frame_alpha), vec3(0.0));
    }
    ivec2 size = textureSize(sunlapse_packed, 0).xy;
    if (sunlapse_bilinear == 0)
        return max(sunlapse_packed_sum(min(ivec2(st * vec2(size)), size - 1)), vec3(0.0));
    // Integer textures do not filter: interpolate the four sums around st.
    vec2 pos = st * vec2(size) - 0.5;
    ivec2 i0 = ivec2(floor(pos));
    vec2 f = pos - vec2(i0);
    ivec2 lo = clamp(i0, ivec2(0), size - 1), hi = clamp(i0 + 1, ivec2(0), size - 1);
    vec3 bottom = mix(sunlapse_packed_sum(lo), sunlapse_packed_sum(ivec2(hi.x, lo.y)), f.x);
    vec3 top = mix(sunlapse_packed_sum(ivec2(lo.x, hi.y)), sunlapse_packed_sum(hi), f.x);
    return max(mix(bottom, top, f.y), vec3(0.0));
}

// s(t) * L_sky at the fragment.
vec3 sunlapse_sky(vec2 screen_uv) {
    return sunlapse_sky_scale * texture(sunlapse_sky_image, sunlapse_image_uv(screen_uv)).rgb;
}

// ---- Cubemap and atlas: bilinear at a computed position ----
// `pos` is in texels of the stored image (texel centres at +0.5, row 0 = the
// image's top row, as uploaded); the four texels are clamped into [lo, hi],
// so a cubemap face never takes light from its neighbour in the strip.

vec3 sunlapse_packed_bilinear(vec2 pos, ivec2 lo, ivec2 hi) {
    vec2 p = pos - 0.5;
    ivec2 i0 = ivec2(floor(p));
    vec2 f = p - vec2(i0);
    ivec2 a = clamp(i0, lo, hi), b = clamp(i0 + 1, lo, hi);
    vec3 top = mix(sunlapse_packed_sum(a), sunlapse_packed_sum(ivec2(b.x, a.y)), f.x);
    vec3 bottom = mix(sunlapse_packed_sum(ivec2(a.x, b.y)), sunlapse_packed_sum(b), f.x);
    return mix(top, bottom, f.y);
}

// The sky images by hand too (texelFetch), so that they clamp at a face's
// edge and weigh the texels in full float precision, as the CPU reference does.
vec3 sunlapse_image_bilinear(sampler2D image, vec2 pos, ivec2 lo, ivec2 hi) {
    vec2 p = pos - 0.5;
    ivec2 i0 = ivec2(floor(p));
    vec2 f = p - vec2(i0);
    ivec2 a = clamp(i0, lo, hi), b = clamp(i0 + 1, lo, hi);
    vec3 top = mix(texelFetch(image, a, 0).rgb, texelFetch(image, ivec2(b.x, a.y), 0).rgb, f.x);
    vec3 bottom = mix(texelFetch(image, ivec2(a.x, b.y), 0).rgb, texelFetch(image, b, 0).rgb, f.x);
    return mix(top, bottom, f.y);
}

vec3 sunlapse_sky_bilinear(vec2 pos, ivec2 lo, ivec2 hi) {
    return sunlapse_image_bilinear(sunlapse_sky_image, pos, lo, hi);
}

// Face i looks along F_i with up U_i, right R_i = cross(F_i, U_i) (glTF axes):
// 0: +X/+Y, 1: -X/+Y, 2: +Y/+Z, 3: -Y/-Z, 4: +Z/+Y, 5: -Z/+Y.
const vec3 sunlapse_face_forward[6] = vec3[6](vec3(1, 0, 0), vec3(-1, 0, 0), vec3(0, 1, 0),
                                              vec3(0, -1, 0), vec3(0, 0, 1), vec3(0, 0, -1));
const vec3 sunlapse_face_up[6] = vec3[6](vec3(0, 1, 0), vec3(0, 1, 0), vec3(0, 0, 1),
                                         vec3(0, 0, -1), vec3(0, 1, 0), vec3(0, 1, 0));
const vec3 sunlapse_face_right[6] = vec3[6](vec3(0, 0, 1), vec3(0, 0, -1), vec3(1, 0, 0),
                                            vec3(1, 0, 0), vec3(-1, 0, 0), vec3(1, 0, 0));

// Where direction d lands in the strip: xy the position in texels of the
// whole strip, z the face. Inverts pixel (x, y) of face i seeing
// d = normalize(F + u R + v U), u = 2(x+0.5)/N - 1, v = 1 - 2(y+0.5)/N.
vec3 sunlapse_cube_position(vec3 d, int n) {
    vec3 a = abs(d);
    int face = a.x >= a.y && a.x >= a.z ? (d.x >= 0.0 ? 0 : 1)
                                        : (a.y >= a.z ? (d.y >= 0.0 ? 2 : 3) : (d.z >= 0.0 ? 4 : 5));
    float along = dot(d, sunlapse_face_forward[face]);
    float u = dot(d, sunlapse_face_right[face]) / along;
    float v = dot(d, sunlapse_face_up[face]) / along;
    return vec3(0.5 * (u + 1.0) * float(n), 0.5 * (1.0 - v) * float(n) + float(face * n),
                float(face));
}

// max(0, mean + sum_k c_k(t) B_k) seen along world direction d (cubemap packs).
vec3 sunlapse_indirect_direction(vec3 d) {
    if (sunlapse_layer_count == 0) return vec3(0.0);
    int n = textureSize(sunlapse_packed, 0).x;
    vec3 p = sunlapse_cube_position(d, n);
    int top = int(p.z) * n;
    return max(sunlapse_packed_bilinear(p.xy, ivec2(0, top), ivec2(n - 1, top + n - 1)), vec3(0.0));
}

// s(t) * L_sky seen along world direction d (cubemap packs).
vec3 sunlapse_sky_direction(vec3 d) {
    int n = textureSize(sunlapse_sky_image, 0).x;
    vec3 p = sunlapse_cube_position(d, n);
    int top = int(p.z) * n;
    return sunlapse_sky_scale *
           sunlapse_sky_bilinear(p.xy, ivec2(0, top), ivec2(n - 1, top + n - 1));
}

// s(t) x the sky-only background along world direction d, for the pixels
// where no surface is drawn (atlas packs with a sky_environment; 0 without).
vec3 sunlapse_sky_environment(vec3 d) {
    int n = textureSize(sunlapse_sky_environment_image, 0).x;
    vec3 p = sunlapse_cube_position(d, n);
    int top = int(p.z) * n;
    return sunlapse_sky_scale * sunlapse_image_bilinear(sunlapse_sky_environment_image, p.xy,
                                                        ivec2(0, top), ivec2(n - 1, top + n - 1));
}

// max(0, mean + sum_k c_k(t) B_k) at TEXCOORD_1 uv1, per unit albedo (atlas
// packs): multiply by the fragment's albedo. Texel (x, y) sits at
// uv1 = ((x+0.5)/W, (y+0.5)/H), row 0 at the top as glTF's uv origin.
vec3 sunlapse_indirect_atlas(vec2 uv1) {
    if (sunlapse_layer_count == 0) return vec3(0.0);
    ivec2 size = textureSize(sunlapse_packed, 0).xy;
    return max(sunlapse_packed_bilinear(uv1 * vec2(size), ivec2(0), size - 1), vec3(0.0));
}

// s(t) * Sky(uv1), per unit albedo (atlas packs).
vec3 sunlapse_sky_atlas(vec2 uv1) {
    ivec2 size = textureSize(sunlapse_sky_image, 0);
    return sunlapse_sky_scale * sunlapse_sky_bilinear(uv1 * vec2(size), ivec2(0), size - 1);
}

#endif  // SUNLAPSE_INDIRECT_GLSL
