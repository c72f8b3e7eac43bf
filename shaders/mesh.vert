#version 450
// Lit mesh. Permutations (build.rs): HAS_UV adds the texture-coordinate stream, which only
// textured materials use, so an untextured scene uploads and binds none. TANGENTS adds the
// tangent frame for normal maps: 1 the seed's tangent and bitangent as two streams, 2 a
// MikkTSpace tangent with its handedness sign in w. DISPLACE 1 passes the position on as the
// surface derivative bumps differentiate; 2 also moves it along a welded direction by a height
// texture (displacement mapping on a subdivided mesh), sampled at a welded UV so that vertices
// at one position, split by UV seams or hard edges, move identically and open no cracks.
// SOLID passes the object-space position on, where solid textures are looked up.
#include "frame.glsl"
#if DISPLACE == 2
#include "material.glsl"
#include "map_bindings.glsl"
layout(location = 3) in vec2 in_disp_uv;
layout(location = 4) in vec3 in_disp_dir;
#endif
#if DISPLACE
layout(location = 5) out vec3 v_base;
#endif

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

#ifndef SOLID
#define SOLID 0
#endif
#if SOLID
layout(location = 6) out vec3 v_object;
#endif

layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;

void main() {
    vec4 world = object.model * vec4(in_position, 1.0);
#if DISPLACE
    v_base = world.xyz;
#endif
#if DISPLACE == 2
    // World units, like a bump map's scale: the shading (derivative bumps on v_base) agrees.
    float h = textureLod(sampler2D(normal_tex, normal_samp), in_disp_uv, material.displacement.z).r;
    vec3 dir = normalize(mat3(object.normal_matrix) * in_disp_dir);
    world.xyz += dir * (h * material.displacement.x + material.displacement.y);
#endif
    v_world = world.xyz;
#if SOLID
    v_object = in_position;
#endif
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
