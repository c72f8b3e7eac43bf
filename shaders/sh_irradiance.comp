#version 450
// Irradiance as 9 spherical-harmonic coefficients (Ramamoorthi and Hanrahan 2001): the source
// cube projected onto the first three SH bands, each texel weighted by its solid angle, then
// convolved with the cosine lobe (A0 = pi, A1 = 2pi/3, A2 = pi/4) and divided by pi, so that
// evaluating the sum at a normal gives E(n) / pi: the radiance a white Lambertian surface
// reflects. One workgroup reads one small level of the source; 64 invocations share it.
layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

layout(set = 0, binding = 0) uniform textureCube source;
layout(set = 0, binding = 1) uniform sampler source_sampler;
layout(set = 0, binding = 2, std430) buffer Irradiance {
    vec4 sh[9];
} result;

layout(push_constant) uniform Push {
    uvec4 size; // x: the face size of the level read, y: that level
} pc;

const float PI = 3.14159265358979;

#include "cube_faces.glsl"

shared vec3 partial[576]; // 64 invocations x 9 coefficients

void main() {
    uint tid = gl_LocalInvocationID.x;
    uint n = pc.size.x;
    vec3 c[9];
    for (uint k = 0u; k < 9u; k++) {
        c[k] = vec3(0.0);
    }
    uint texels = 6u * n * n;
    for (uint i = tid; i < texels; i += 64u) {
        uint face = i / (n * n);
        uint x = i % n;
        uint y = (i / n) % n;
        vec3 d = face_direction(face, (float(x) + 0.5) / float(n), (float(y) + 0.5) / float(n));
        float len = length(d);
        float w = (2.0 / float(n)) * (2.0 / float(n)) / (len * len * len);
        d /= len;
        vec3 L = textureLod(samplerCube(source, source_sampler), d, float(pc.size.y)).rgb * w;
        c[0] += L * 0.282095;
        c[1] += L * 0.488603 * d.y;
        c[2] += L * 0.488603 * d.z;
        c[3] += L * 0.488603 * d.x;
        c[4] += L * 1.092548 * d.x * d.y;
        c[5] += L * 1.092548 * d.y * d.z;
        c[6] += L * 0.315392 * (3.0 * d.z * d.z - 1.0);
        c[7] += L * 1.092548 * d.x * d.z;
        c[8] += L * 0.546274 * (d.x * d.x - d.y * d.y);
    }
    for (uint k = 0u; k < 9u; k++) {
        partial[tid * 9u + k] = c[k];
    }
    barrier();
    if (tid == 0u) {
        for (uint k = 0u; k < 9u; k++) {
            vec3 sum = vec3(0.0);
            for (uint t = 0u; t < 64u; t++) {
                sum += partial[t * 9u + k];
            }
            // Band l's cosine-lobe factor over pi: 1, 2/3, 1/4.
            float a = k == 0u ? 1.0 : (k < 4u ? 2.0 / 3.0 : 0.25);
            result.sh[k] = vec4(sum * a, 0.0);
        }
    }
}
