#version 450 core
#include "scene_common.glsl"

layout(location = 0) in vec3 a_position;

void main() { gl_Position = light_view_projection * vec4(a_position, 1.0); }
