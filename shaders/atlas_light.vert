#version 450 core
// Atlas packs: the geometry again after the direct-light pass, for its
// lightmap UVs (TEXCOORD_1). gl_Position is computed exactly as scene.vert
// does, so the depth test (LEQUAL against the first pass's depth) keeps
// only the visible surface: each pixel is lit once.
#include "scene_common.glsl"

layout(location = 0) in vec3 a_position;  // world space, metres
layout(location = 2) in vec2 a_uv;        // the albedo texture's UVs (its glTF texCoord set)
layout(location = 3) in vec2 a_uv1;       // TEXCOORD_1: the atlas

out vec2 v_uv;
out vec2 v_uv1;

void main() {
    v_uv = a_uv;
    v_uv1 = a_uv1;
    gl_Position = view_projection * vec4(a_position, 1.0);
}
