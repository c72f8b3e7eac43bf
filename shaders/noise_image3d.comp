#version 450
// The fractal noise of a W x H x D grid into an R32_SFLOAT 3D storage image: texel
// (i, j, k) holds sample (i, j, k), the same bits noise.comp writes to its buffer (both
// call noise_grid.glsl's `noise_sample`). Driven by `render::noise::NoiseImagePass`; the image
// is in GENERAL layout while it runs.
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

layout(set = 0, binding = 0, r32f) uniform writeonly image3D result;

#include "noise_grid.glsl"

void main() {
    uvec3 id = gl_GlobalInvocationID;
    if (id.x >= pc.grid.x || id.y >= pc.grid.y || id.z >= pc.grid.z) {
        return;
    }
    imageStore(result, ivec3(int(id.x), int(id.y), int(id.z)), vec4(noise_sample(id), 0.0, 0.0, 1.0));
}
