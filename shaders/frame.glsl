// Per-frame data shared by every mesh pipeline: set 0, binding 0.
// Mirrors `render::uniforms::FrameUniforms`; build.rs reflects its size and the renderer checks it.
#define MAX_LIGHTS 4

struct Light {
    vec4 direction; // xyz: direction the light travels, world space
    vec4 color;     // rgb: radiance scale
};

layout(set = SET_FRAME, binding = B_FRAME) uniform Frame {
    mat4 view_proj;
    vec4 eye;        // xyz: camera position, world space
    vec4 ambient;    // rgb: ambient light, multiplied by the material's Ka
    Light lights[MAX_LIGHTS];
    uvec4 counts;    // x: number of lights in use
    mat4 sky;        // columns 0..2: NDC (x, y, 1) to the world-space view ray (skybox)
    vec4 viewport;   // xy: target size in pixels; z: adaptive tessellation's target edge
                     // length in pixels; w: its largest level (the device's limit)
} frame;

// Per-draw transform, as push constants (128 bytes, the guaranteed minimum).
layout(push_constant) uniform Object {
    mat4 model;
    mat4 normal_matrix; // inverse-transpose of model, upper 3x3 used
} object;
