// Blocks shared by the scene shaders. C++ mirrors: sunlapse::SceneFrameUniforms
// and sunlapse::DrawUniforms in runtime/include/sunlapse/uniforms.h (std140).
#define TERM_DIRECT 1
#define TERM_INDIRECT 2
#define TERM_SKY 4

#define SHADOW_FILTER_HARDWARE 0
#define SHADOW_FILTER_PCF 1
#define SHADOW_FILTER_PCSS 2

const float PI = 3.14159265358979;

layout(std140, binding = 0) uniform SceneFrame {
    mat4 view_projection;
    mat4 light_view_projection;
    mat4 light_normal_matrix;  // inverse transpose of light_view_projection's 3 x 3
    vec4 sun_direction;     // xyz toward the sun
    vec4 sun_irradiance;    // rgb W/m^2 facing the sun
    vec4 camera_position;
    vec4 viewport;          // w, h, 1/w, 1/h
    float shadow_size_texels;
    float shadow_texel_world_m;
    float shadow_depth_range_m;
    float sun_tan_half_angle;
    int shadow_filter;
    int pcf_radius_texels;
    int terms;
    float shadow_bias_texels;
    float exposure;
    float specular_strength;
    float specular_exponent;
    float frame_pad0;
};

layout(std140, binding = 2) uniform Draw {
    vec4 base_color;
    int has_albedo_texture;
    int dynamic_object;
    int draw_pad0;
    int draw_pad1;
};
