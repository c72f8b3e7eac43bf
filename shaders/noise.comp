#version 450
// The fractal noise of a W x H x D grid into a buffer of f32, x fastest (noise_grid.glsl has the
// sample itself). Driven by `render::noise::noise_on_gpu`.
//
// One invocation per sample over a linear index: a 1D grid may have far more samples than one
// dispatch dimension allows (maxComputeWorkGroupCount), so the host spreads the groups over
// x and y and passes the row length in grid.w. A dispatch computes a band of the grid's rows
// (a row is W samples): rows lac.z .. lac.z + lac.w, into the buffer from index 0, so a grid
// can stream through a band-sized buffer with the same bits as in one dispatch.
layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

layout(set = 0, binding = 0, std430) buffer Values {
    float values[];
} result;

#include "noise_grid.glsl"

void main() {
    uint id = gl_GlobalInvocationID.y * pc.grid.w + gl_GlobalInvocationID.x;
    uint w = pc.grid.x;
    uint h = pc.grid.y;
    // W * band rows is below 2^32: the host limits the buffer to maxStorageBufferRange bytes.
    if (id >= w * pc.lac.w) {
        return;
    }
    uint row = pc.lac.z + id / w;
    result.values[id] = noise_sample(uvec3(id % w, row % h, row / h));
}
