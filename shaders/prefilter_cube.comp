#version 450
// One glossy lobe: each texel, as a surface normal N with V = R = N (the split-sum
// assumption), is the source cube convolved with the GGX lobe of roughness alpha, weighted by
// n.l, by importance sampling. Each sample reads the source at the level whose texel matches
// the sample's solid angle (filtered importance sampling, Krivanek and Colbert), so a few
// hundred samples do not alias. One cube per distinct Ns (render::ibl::GlossyLobes).
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

layout(set = 0, binding = 0) uniform textureCube source;
layout(set = 0, binding = 1) uniform sampler source_sampler;
layout(set = 0, binding = 2, rgba16f) uniform writeonly image2DArray level;

layout(push_constant) uniform Push {
    uvec4 size;    // x: this level's face size, y: samples, z: the source's face size
    vec4 params;   // x: alpha (GGX), y: the source's last level, z: bias added to each sample's level
} pc;

const float PI = 3.14159265358979;

#include "cube_faces.glsl"

// The van der Corput radical inverse by bit reversal (shifts and masks only).
float radical_inverse(uint bits) {
    bits = (bits << 16u) | (bits >> 16u);
    bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
    bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
    bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
    bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
    return float(bits) * 2.3283064365386963e-10;
}

void main() {
    uvec3 id = gl_GlobalInvocationID;
    uint n = pc.size.x;
    if (id.x >= n || id.y >= n || id.z >= 6u) {
        return;
    }
    vec3 N = normalize(face_direction(id.z, (float(id.x) + 0.5) / float(n), (float(id.y) + 0.5) / float(n)));
    float alpha = pc.params.x;
    if (alpha <= 0.0) {
        imageStore(level, ivec3(id), vec4(textureLod(samplerCube(source, source_sampler), N, 0.0).rgb, 1.0));
        return;
    }
    vec3 up = abs(N.z) < 0.999 ? vec3(0.0, 0.0, 1.0) : vec3(1.0, 0.0, 0.0);
    vec3 tx = normalize(cross(up, N));
    vec3 ty = cross(N, tx);
    float a2 = alpha * alpha;
    float texel = 4.0 * PI / (6.0 * float(pc.size.z) * float(pc.size.z));
    vec3 acc = vec3(0.0);
    float total = 0.0;
    uint count = pc.size.y;
    for (uint i = 0u; i < count; i++) {
        vec2 xi = vec2((float(i) + 0.5) / float(count), radical_inverse(i));
        float phi = 2.0 * PI * xi.x;
        float cos_t = sqrt((1.0 - xi.y) / (1.0 + (a2 - 1.0) * xi.y));
        float sin_t = sqrt(1.0 - cos_t * cos_t);
        vec3 H = normalize(tx * (sin_t * cos(phi)) + ty * (sin_t * sin(phi)) + N * cos_t);
        vec3 L = 2.0 * dot(N, H) * H - N;
        float ndl = dot(N, L);
        if (ndl > 0.0) {
            // pdf of L with V = N: D(h) / 4.
            float ndh = max(dot(N, H), 0.0);
            float d = a2 / (PI * pow(ndh * ndh * (a2 - 1.0) + 1.0, 2.0));
            float sample_angle = 1.0 / (float(count) * d * 0.25 + 1e-6);
            float lod = clamp(0.5 * log2(sample_angle / texel) + pc.params.z, 0.0, pc.params.y);
            acc += textureLod(samplerCube(source, source_sampler), L, lod).rgb * ndl;
            total += ndl;
        }
    }
    imageStore(level, ivec3(id), vec4(acc / max(total, 1e-6), 1.0));
}
