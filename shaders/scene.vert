#version 450 core
#include "scene_common.glsl"

layout(location = 0) in vec3 a_position;  // world space, metres
layout(location = 1) in vec3 a_normal;    // world space, unit
layout(location = 2) in vec2 a_uv;

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;

void main() {
    v_world = a_position;
    v_normal = a_normal;
    v_uv = a_uv;
    gl_Position = view_projection * vec4(a_position, 1.0);
}
