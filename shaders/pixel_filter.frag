#version 450 core
// One axis of Cycles' pixel filter, applied to a supersampled image
// (runtime/src/gl/pixel_filter.h): Blackman-Harris, 3 output pixels across
// (Cycles' filter_width 1.5, which its filter table doubles for this
// filter), separable. The source has `factor` samples per output pixel along
// `axis` (and is already at the output's size along the other axis). Weights
// are normalized over the samples that exist, so the image's border keeps
// its level.
layout(binding = 4) uniform sampler2D supersampled;  // texelFetch only
layout(location = 0) uniform int factor;
layout(location = 1) uniform ivec2 axis;  // (1, 0) or (0, 1)
// The pass's geometry was drawn shifted by `shift` source samples along
// `axis` (a jittered pass, RendererSettings::jitter_passes): sample k lies at
// k + 0.5 - shift. The result is scaled by `weight` (1 / passes).
layout(location = 2) uniform float shift;
layout(location = 3) uniform float weight;

layout(location = 0) out vec4 out_filtered;

const float PI = 3.14159265358979;
const float kWidthPixels = 3.0;

float blackman_harris(float offset_pixels) {
    float u = offset_pixels / kWidthPixels + 0.5;
    if (u <= 0.0 || u >= 1.0) return 0.0;
    float a = 2.0 * PI * u;
    return 0.35875 - 0.48829 * cos(a) + 0.14128 * cos(2.0 * a) - 0.01168 * cos(3.0 * a);
}

void main() {
    ivec2 out_pixel = ivec2(gl_FragCoord.xy);
    int along = axis.x != 0 ? out_pixel.x : out_pixel.y;
    int size = axis.x != 0 ? textureSize(supersampled, 0).x : textureSize(supersampled, 0).y;
    // The output pixel's centre, in source samples.
    float centre = (float(along) + 0.5) * float(factor);
    float reach = 0.5 * kWidthPixels * float(factor);
    int first = max(int(ceil(centre - reach - 0.5 + shift)), 0);
    int last = min(int(floor(centre + reach - 0.5 + shift)), size - 1);
    vec4 sum = vec4(0.0);
    float total = 0.0;
    for (int k = first; k <= last; ++k) {
        float w = blackman_harris((float(k) + 0.5 - shift - centre) / float(factor));
        ivec2 source = axis.x != 0 ? ivec2(k, out_pixel.y) : ivec2(out_pixel.x, k);
        sum += w * texelFetch(supersampled, source, 0);
        total += w;
    }
    out_filtered = total > 0.0 ? weight * sum / total : vec4(0.0);
}
