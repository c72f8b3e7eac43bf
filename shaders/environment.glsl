// The environment cube map: set 2, shared by the skybox and every mesh permutation that
// looks it up (ENV = 1). Mirrors `render::uniforms::EnvironmentUniforms`.
layout(set = SET_ENV, binding = B_ENV_MAP) uniform textureCube env_map;
layout(set = SET_ENV, binding = B_ENV_SAMP) uniform sampler env_sampler;
layout(set = SET_ENV, binding = B_ENV) uniform Environment {
    vec4 sh[9];      // irradiance / pi as SH coefficients (sh_irradiance.comp); zero if not made
    mat4 rotation;   // world direction to map direction: the inverse of rotate_y
    vec4 params;     // x: exposure scale (2^stops), y: unused, z: 1 = sh made
} env;
// The prefiltered glossy lobes, one cube per distinct Ns (render::ibl::GlossyLobes); the
// environment itself in slots no material reads. Separate bindings, not an array: an index
// that is not a constant would need shaderSampledImageArrayDynamicIndexing.
layout(set = SET_ENV, binding = B_ENV_GLOSSY0) uniform textureCube env_glossy0;
layout(set = SET_ENV, binding = B_ENV_GLOSSY1) uniform textureCube env_glossy1;
layout(set = SET_ENV, binding = B_ENV_GLOSSY2) uniform textureCube env_glossy2;
layout(set = SET_ENV, binding = B_ENV_GLOSSY3) uniform textureCube env_glossy3;
layout(set = SET_ENV, binding = B_ENV_GLOSSY4) uniform textureCube env_glossy4;
layout(set = SET_ENV, binding = B_ENV_GLOSSY5) uniform textureCube env_glossy5;
layout(set = SET_ENV, binding = B_ENV_GLOSSY6) uniform textureCube env_glossy6;
layout(set = SET_ENV, binding = B_ENV_GLOSSY7) uniform textureCube env_glossy7;

vec3 env_direction(vec3 world) {
    return mat3(env.rotation) * world;
}

// The map along a world-space direction, the level chosen from the direction's derivatives.
vec3 env_sample(vec3 world) {
    return texture(samplerCube(env_map, env_sampler), env_direction(world)).rgb * env.params.x;
}

// Glossy lobe `slot` along a world-space direction. Level 0 only: each lobe is one level at
// the face size its width needs.
vec3 env_sample_glossy(vec3 world, uint slot) {
    vec3 d = env_direction(world);
    vec3 c;
    switch (slot) {
        case 0u: c = textureLod(samplerCube(env_glossy0, env_sampler), d, 0.0).rgb; break;
        case 1u: c = textureLod(samplerCube(env_glossy1, env_sampler), d, 0.0).rgb; break;
        case 2u: c = textureLod(samplerCube(env_glossy2, env_sampler), d, 0.0).rgb; break;
        case 3u: c = textureLod(samplerCube(env_glossy3, env_sampler), d, 0.0).rgb; break;
        case 4u: c = textureLod(samplerCube(env_glossy4, env_sampler), d, 0.0).rgb; break;
        case 5u: c = textureLod(samplerCube(env_glossy5, env_sampler), d, 0.0).rgb; break;
        case 6u: c = textureLod(samplerCube(env_glossy6, env_sampler), d, 0.0).rgb; break;
        default: c = textureLod(samplerCube(env_glossy7, env_sampler), d, 0.0).rgb; break;
    }
    return c * env.params.x;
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
