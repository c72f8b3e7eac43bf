#version 450
// The fractal noise of a W x H grid into an R32_SFLOAT 2D storage image: texel
// (i, j) holds sample (i, j), the same bits noise.comp writes to its buffer (both
// call noise_grid.glsl's `noise_sample`). Driven by `render::noise::NoiseImagePass`; the image
// is in GENERAL layout while it runs. grid.z is 1. A dispatch fills a band of rows: lac.z is
// its first row and lac.w its rows, so a large texture can be made in several submits (with
// progress between them) and hold the same bits as one.
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

layout(set = 0, binding = 0, r32f) uniform writeonly image2D result;

#include "noise_grid.glsl"

void main() {
    uvec3 id = gl_GlobalInvocationID;
    if (id.x >= pc.grid.x || id.y >= pc.lac.w) {
        return;
    }
    id.y += pc.lac.z;
    imageStore(result, ivec2(int(id.x), int(id.y)), vec4(noise_sample(uvec3(id.x, id.y, 0u)), 0.0, 0.0, 1.0));
}
