#version 450
// The skybox: one triangle covering the screen at the far plane (depth 1), drawn after opaque
// geometry with LESS_OR_EQUAL and no depth write, so only uncovered pixels are shaded.
#include "frame.glsl"

layout(location = 0) out vec3 v_ray;

void main() {
    // Vertices (-1,-1), (3,-1), (-1,3): the triangle that contains the whole of NDC.
    vec2 ndc = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2)) * 2.0 - 1.0;
    // The view ray is linear in NDC, and w is 1 at every vertex, so interpolating it is exact.
    v_ray = mat3(frame.sky) * vec3(ndc, 1.0);
    gl_Position = vec4(ndc, 1.0, 1.0);
}
