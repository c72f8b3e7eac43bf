#version 450
// The baseline of `ashlar bench noise` on the GPU: the same grid, buffer, workgroup size and
// dispatch shape as noise.comp, but each invocation only writes a trivial value (its index's
// low byte / 255) into the buffer, so a ratio against it isolates the cost of the noise itself.
// Driven by `render::noise::fill_on_gpu`.
layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

layout(set = 0, binding = 0, std430) buffer Values {
    float values[];
} result;

layout(push_constant) uniform Push {
    uvec4 grid; // W, H, D, invocations per dispatch row
} pc;

void main() {
    uint id = gl_GlobalInvocationID.y * pc.grid.w + gl_GlobalInvocationID.x;
    if (id >= pc.grid.x * pc.grid.y * pc.grid.z) {
        return;
    }
    result.values[id] = float(id & 255u) / 255.0;
}
