#version 450
// Lit mesh. Permutations (build.rs): HAS_UV adds the texture-coordinate stream, which only
// textured materials use, so an untextured scene uploads and binds none. TANGENTS adds the
// tangent frame for normal maps: 1 the seed's tangent and bitangent as two streams, 2 a
// MikkTSpace tangent with its handedness sign in w.
#include "frame.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
#if HAS_UV
layout(location = 2) in vec2 in_uv;
layout(location = 2) out vec2 v_uv;
#endif
#if TANGENTS == 1
layout(location = 3) in vec3 in_tangent;
layout(location = 4) in vec3 in_bitangent;
layout(location = 3) out vec3 v_tangent;
layout(location = 4) out vec3 v_bitangent;
#elif TANGENTS == 2
layout(location = 3) in vec4 in_tangent;
layout(location = 3) out vec4 v_tangent;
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
    // Tangents lie in the surface: they move with the model matrix, not the normal matrix.
#if TANGENTS == 1
    v_tangent = mat3(object.model) * in_tangent;
    v_bitangent = mat3(object.model) * in_bitangent;
#elif TANGENTS == 2
    v_tangent = vec4(mat3(object.model) * in_tangent.xyz, in_tangent.w);
#endif
    gl_Position = frame.view_proj * world;
}
