#version 450
// Lit mesh. Permutations (build.rs): HAS_UV adds the texture-coordinate stream, which only
// textured materials use, so an untextured scene uploads and binds none.
#include "frame.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
#if HAS_UV
layout(location = 2) in vec2 in_uv;
layout(location = 2) out vec2 v_uv;
#endif

layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;

void main() {
    vec4 world = object.model * vec4(in_position, 1.0);
    v_world = world.xyz;
    v_normal = mat3(object.normal_matrix) * in_normal;
#if HAS_UV
    v_uv = in_uv;
#endif
    gl_Position = frame.view_proj * world;
}
