#version 450 core
// Atlas packs' background: one triangle over the viewport at the far plane
// (NDC z = 1, depth 1.0, the depth buffer's clear value), so with the depth
// test LEQUAL it lands only where no surface was drawn.
void main() {
    vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
    gl_Position = vec4(p * 2.0 - 1.0, 1.0, 1.0);
}
