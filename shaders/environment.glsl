// The environment cube map: set 2, shared by the skybox and every mesh permutation that
// looks it up (ENV = 1). Mirrors `render::uniforms::EnvironmentUniforms`.
layout(set = 2, binding = 0) uniform textureCube env_map;
layout(set = 2, binding = 1) uniform sampler env_sampler;
layout(set = 2, binding = 2) uniform Environment {
    mat4 rotation;   // world direction to map direction: the inverse of rotate_y
    vec4 params;     // x: exposure scale (2^stops), y: the last mip level
} env;

vec3 env_direction(vec3 world) {
    return mat3(env.rotation) * world;
}

// The map along a world-space direction, the level chosen from the direction's derivatives.
vec3 env_sample(vec3 world) {
    return texture(samplerCube(env_map, env_sampler), env_direction(world)).rgb * env.params.x;
}

// The map along a world-space direction at an explicit level.
vec3 env_sample_lod(vec3 world, float lod) {
    return textureLod(samplerCube(env_map, env_sampler), env_direction(world), lod).rgb * env.params.x;
}
