// The environment cube map: set 2, shared by the skybox and every mesh permutation that
// looks it up (ENV = 1). Mirrors `render::uniforms::EnvironmentUniforms`.
layout(set = 2, binding = 0) uniform textureCube env_map;
layout(set = 2, binding = 1) uniform sampler env_sampler;
layout(set = 2, binding = 2) uniform Environment {
    vec4 sh[9];      // irradiance / pi as SH coefficients (sh_irradiance.comp); zero if not made
    mat4 rotation;   // world direction to map direction: the inverse of rotate_y
    vec4 params;     // x: exposure scale (2^stops), y: the glossy chain's last level, z: 1 = sh made
} env;
// The prefiltered (glossy) chain; the environment itself where no material is glossy.
layout(set = 2, binding = 3) uniform textureCube env_glossy;

vec3 env_direction(vec3 world) {
    return mat3(env.rotation) * world;
}

// The map along a world-space direction, the level chosen from the direction's derivatives.
vec3 env_sample(vec3 world) {
    return texture(samplerCube(env_map, env_sampler), env_direction(world)).rgb * env.params.x;
}

// The glossy chain along a world-space direction at an explicit level.
vec3 env_sample_glossy(vec3 world, float lod) {
    return textureLod(samplerCube(env_glossy, env_sampler), env_direction(world), lod).rgb * env.params.x;
}

// E(n) / pi from the SH coefficients: the diffuse light a white Lambertian surface reflects.
vec3 env_irradiance(vec3 world_normal) {
    vec3 d = normalize(env_direction(world_normal));
    vec3 e = env.sh[0].rgb * 0.282095
        + env.sh[1].rgb * 0.488603 * d.y
        + env.sh[2].rgb * 0.488603 * d.z
        + env.sh[3].rgb * 0.488603 * d.x
        + env.sh[4].rgb * 1.092548 * d.x * d.y
        + env.sh[5].rgb * 1.092548 * d.y * d.z
        + env.sh[6].rgb * 0.315392 * (3.0 * d.z * d.z - 1.0)
        + env.sh[7].rgb * 1.092548 * d.x * d.z
        + env.sh[8].rgb * 0.546274 * (d.x * d.x - d.y * d.y);
    return max(e, vec3(0.0)) * env.params.x;
}
