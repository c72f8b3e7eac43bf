#version 450
// Equirectangular image to cube faces, one invocation per cube texel of every face (z is the
// layer, +X, -X, +Y, -Y, +Z, -Z). Each texel averages the source over its footprint with n x n
// stratified samples, n from the texel's solid angle against a source texel's at that
// latitude (Filament's equirectangularToCubemap idea), so poles neither pinch nor alias.
// Mirrors `model::cubemap::equirect_to_cube`, the CPU reference the tests compare it with.
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

layout(set = 0, binding = 0) uniform texture2D source;
layout(set = 0, binding = 1) uniform sampler source_sampler; // linear, repeat in u, clamp in v
layout(set = 0, binding = 2, rgba16f) uniform writeonly image2DArray faces;

layout(push_constant) uniform Push {
    uvec4 size; // x: face size, y, z: source width and height, w: most samples per axis
} pc;

const float PI = 3.14159265358979;

#include "cube_faces.glsl"

// u = 0.5 + atan2(x, -z) / 2pi, v (from the top) = 0.5 - asin(y) / pi.
vec2 equirect_uv(vec3 d) {
    d = normalize(d);
    return vec2(0.5 + atan(d.x, -d.z) / (2.0 * PI), 0.5 - asin(clamp(d.y, -1.0, 1.0)) / PI);
}

void main() {
    uvec3 id = gl_GlobalInvocationID;
    uint n = pc.size.x;
    if (id.x >= n || id.y >= n || id.z >= 6u) {
        return;
    }
    float size = float(n);
    vec3 d = face_direction(id.z, (float(id.x) + 0.5) / size, (float(id.y) + 0.5) / size);
    float texel = (2.0 / size) * (2.0 / size) / pow(length(d), 3.0);
    float lat_cos = max(cos(asin(clamp(normalize(d).y, -1.0, 1.0))), 1e-6);
    float source_texel = (2.0 * PI / float(pc.size.y)) * (PI / float(pc.size.z)) * lat_cos;
    uint k = uint(clamp(ceil(sqrt(texel / source_texel)), 1.0, float(pc.size.w)));
    vec4 acc = vec4(0.0);
    for (uint j = 0u; j < k; j++) {
        for (uint i = 0u; i < k; i++) {
            float s = (float(id.x) + (float(i) + 0.5) / float(k)) / size;
            float t = (float(id.y) + (float(j) + 0.5) / float(k)) / size;
            acc += textureLod(sampler2D(source, source_sampler), equirect_uv(face_direction(id.z, s, t)), 0.0);
        }
    }
    imageStore(faces, ivec3(id), acc / float(k * k));
}
