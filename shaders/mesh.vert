#version 450
// Lit mesh: positions and normals only. UVs are a separate vertex stream that only textured
// permutations read, so an untextured scene uploads none.
#include "frame.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;

void main() {
    vec4 world = object.model * vec4(in_position, 1.0);
    v_world = world.xyz;
    v_normal = mat3(object.normal_matrix) * in_normal;
    gl_Position = frame.view_proj * world;
}
