#version 450
// Adaptive displacement, stage 2 of 3: how finely to cut each triangle. Each edge's level is
// its length on screen over the target edge length (frame.viewport.z pixels), clamped to
// [1, frame.viewport.w], as in Sascha Willems' terraintessellation. A level depends on the
// edge's two endpoints alone, symmetrically, so the two patches sharing an edge give it the
// same level and the tessellator puts the same vertices on it: no cracks. Patches that cannot
// reach the view even when displaced are dropped.
// Compiled by glslang only (build.rs GLSLANG_ONLY); its layout is reflected from that SPIR-V.
#include "frame.glsl"
#include "material.glsl"

layout(vertices = 3) out;

layout(location = 0) in vec3 c_position[];
layout(location = 1) in vec3 c_normal[];
layout(location = 2) in vec2 c_uv[];
layout(location = 3) in vec2 c_disp_uv[];
layout(location = 4) in vec3 c_disp_dir[];
layout(location = 5) in uint c_first[];

layout(location = 0) out vec3 e_position[];
layout(location = 1) out vec3 e_normal[];
layout(location = 2) out vec2 e_uv[];
layout(location = 3) out vec2 e_disp_uv[];
layout(location = 4) out vec3 e_disp_dir[];
// Which of the patch's edges are seams (model::displacement::seam_edges), for the evaluation
// stage: bit k is the edge from corner k to corner k + 1.
layout(location = 6) patch out uint e_seams;

layout(set = SET_MATERIAL, binding = B_SEAMS) readonly buffer Seams {
    uint seams[];
} seam_flags;

// The level of the edge between clip-space points a and b. Swapping a and b only negates the
// difference below, which squaring undoes exactly; `precise` keeps the compiler from fusing
// the two halves differently.
float edge_level(vec4 a, vec4 b) {
    // At or behind the eye plane the perspective divide folds over; such an edge is as near
    // as it gets, so it gets the largest level.
    if (a.w <= 0.0 || b.w <= 0.0) {
        return frame.viewport.w;
    }
    precise vec2 pa = a.xy / a.w * (0.5 * frame.viewport.xy);
    precise vec2 pb = b.xy / b.w * (0.5 * frame.viewport.xy);
    precise vec2 d = pa - pb;
    precise float pixels = sqrt(d.x * d.x + d.y * d.y);
    return clamp(pixels / frame.viewport.z, 1.0, frame.viewport.w);
}

// Whether the patch lies wholly outside one clip plane even after displacement. A plane's
// distance is linear in the position, so the corners bound the undisplaced triangle; a point
// moves at most `reach` along a unit world-space direction, which changes its distance from
// plane P (in world space: a row sum of view_proj) by at most |P.xyz| * reach.
bool culled(float reach) {
    mat4 m = frame.view_proj;
    vec4 r0 = vec4(m[0][0], m[1][0], m[2][0], m[3][0]);
    vec4 r1 = vec4(m[0][1], m[1][1], m[2][1], m[3][1]);
    vec4 r2 = vec4(m[0][2], m[1][2], m[2][2], m[3][2]);
    vec4 r3 = vec4(m[0][3], m[1][3], m[2][3], m[3][3]);
    // Vulkan's clip volume: -w <= x, y <= w and 0 <= z <= w.
    vec3 normals[6] = vec3[6]((r3 + r0).xyz, (r3 - r0).xyz, (r3 + r1).xyz, (r3 - r1).xyz, r2.xyz, (r3 - r2).xyz);
    for (int k = 0; k < 6; ++k) {
        float margin = length(normals[k]) * reach;
        bool out_all = true;
        for (int i = 0; i < 3; ++i) {
            vec4 c = gl_in[i].gl_Position;
            float dist[6] = float[6](c.w + c.x, c.w - c.x, c.w + c.y, c.w - c.y, c.z, c.w - c.z);
            out_all = out_all && dist[k] < -margin;
        }
        if (out_all) {
            return true;
        }
    }
    return false;
}

void main() {
    e_position[gl_InvocationID] = c_position[gl_InvocationID];
    e_normal[gl_InvocationID] = c_normal[gl_InvocationID];
    e_uv[gl_InvocationID] = c_uv[gl_InvocationID];
    e_disp_uv[gl_InvocationID] = c_disp_uv[gl_InvocationID];
    e_disp_dir[gl_InvocationID] = c_disp_dir[gl_InvocationID];
    if (gl_InvocationID != 0) {
        return;
    }
    e_seams = seam_flags.seams[c_first[0] + uint(gl_PrimitiveID)];
    // Heights are UNORM, so in [0, 1]: the surface moves at most |scale| + |bias|.
    float reach = material.displacement.w != 0.0 ? abs(material.displacement.x) + abs(material.displacement.y) : 0.0;
    if (culled(reach)) {
        // A zero outer level discards the patch.
        gl_TessLevelOuter[0] = 0.0;
        gl_TessLevelOuter[1] = 0.0;
        gl_TessLevelOuter[2] = 0.0;
        gl_TessLevelInner[0] = 0.0;
        return;
    }
    // Outer level i belongs to the edge opposite corner i (where tess coordinate i is 0).
    float e0 = edge_level(gl_in[1].gl_Position, gl_in[2].gl_Position);
    float e1 = edge_level(gl_in[2].gl_Position, gl_in[0].gl_Position);
    float e2 = edge_level(gl_in[0].gl_Position, gl_in[1].gl_Position);
    gl_TessLevelOuter[0] = e0;
    gl_TessLevelOuter[1] = e1;
    gl_TessLevelOuter[2] = e2;
    // The interior as fine as the finest edge, so no part is sampled coarser than its border.
    gl_TessLevelInner[0] = max(e0, max(e1, e2));
}
