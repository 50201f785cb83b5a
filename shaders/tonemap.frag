#version 450 core
// Display values from linear radiance: exactly sunlapse::display_from_linear()
// (core/include/sunlapse/tonemap.h): exposure, the ACES fit of Narkowicz
// 2015 per channel, clamp to [0, 1], then a plain 1/2.2 power.
layout(binding = 4) uniform sampler2D linear_image;
layout(location = 0) uniform float exposure;
// Linear-image texels per output pixel (1 for `render`; the viewer's window may differ).
layout(location = 1) uniform vec2 texels_per_pixel;

layout(location = 0) out vec4 out_display;

float aces_tone(float x) { return x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14); }

float display_value(float c) {
    float x = exposure * c;
    if (!(x > 0.0)) x = 0.0;  // negatives and NaN count as 0
    if (isinf(x)) return 1.0;
    return pow(clamp(aces_tone(x), 0.0, 1.0), 1.0 / 2.2);
}

void main() {
    vec3 c = texelFetch(linear_image, ivec2(gl_FragCoord.xy * texels_per_pixel), 0).rgb;
    out_display = vec4(display_value(c.r), display_value(c.g), display_value(c.b), 1.0);
}
