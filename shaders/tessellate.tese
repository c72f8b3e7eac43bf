#version 450
// Adaptive displacement, stage 3 of 3: each generated vertex is interpolated from the patch,
// moved along its displacement direction by the height field, and handed to mesh.frag with
// the same outputs as mesh.vert plus v_base, the undisplaced position.
// Compiled by glslang only (build.rs GLSLANG_ONLY); its layout is reflected from that SPIR-V.
//
// fractional_odd_spacing: a level that changes with the camera or the target size moves
// vertices a little instead of adding or removing whole rows, so renders a little apart (two
// sizes, two drivers' rounding) stay close, and level 1 (no cut) is allowed. ccw with the
// lower-left domain origin the pipeline sets (gpu/pipeline.rs) keeps the input's winding.
#include "frame.glsl"
#include "material.glsl"

layout(triangles, fractional_odd_spacing, ccw) in;

// The height field, in the normal map's bindings (B_NORMAL_TEX, B_NORMAL_SAMP): the declaration mesh.frag's
// normal_map.glsl uses, so both stages share one descriptor.
#include "map_bindings.glsl"

layout(location = 0) in vec3 e_position[];
layout(location = 1) in vec3 e_normal[];
layout(location = 2) in vec2 e_uv[];
layout(location = 3) in vec2 e_disp_uv[];
layout(location = 4) in vec3 e_disp_dir[];
layout(location = 6) patch in uint e_seams;

// TERRAIN (a height-map terrain's `method = "tessellation"`): the displaced object-space
// position instead of the UV and the undisplaced position, where mesh.frag's terrain variants
// look the field up.
#ifndef TERRAIN
#define TERRAIN 0
#endif
layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;
#if TERRAIN
layout(location = 6) out vec3 v_object;
#else
layout(location = 2) out vec2 v_uv;
layout(location = 5) out vec3 v_base;
#endif

// Two patches meet at an edge with its corners in different slots, and must compute the same
// bits for each vertex on it, or the displaced surface cracks. On an outer edge one tess
// coordinate is exactly 0 and the other two are the same values in both patches (Vulkan's
// tessellation invariance rules), so `a*x + b*y + c*z` summed left to right reduces to the
// same two-term sum, which is commutative. `precise` forbids fusing a product into an add
// (fma rounds differently depending on which term it fuses) and reordering the sum.
#define INTERPOLATE(v) (gl_TessCoord.x * v[0] + gl_TessCoord.y * v[1] + gl_TessCoord.z * v[2])

void main() {
    precise vec3 base = INTERPOLATE(e_position);
    precise vec3 normal = INTERPOLATE(e_normal);
    precise vec2 own_uv = INTERPOLATE(e_uv);
#if !TERRAIN
    v_uv = own_uv;
#endif
    // Points other patches share must move alike: on a seam edge (a UV seam or hard edge,
    // where the neighbour's vertices differ) and at corners, the welded UV and direction,
    // interpolated along the edge alone (a coordinate is exactly 0 there). Elsewhere, the
    // patch's own UV and normal, as CPU subdivision has them, so a flat face moves along its
    // normal and only its seams bend to meet the next face. Edge k runs from corner k to k+1;
    // the point on it has coordinate k + 2 (mod 3) equal to 0.
    vec3 c = gl_TessCoord;
    int zeros = int(c.x == 0.0) + int(c.y == 0.0) + int(c.z == 0.0);
    bool rim = zeros >= 2
        || (c.z == 0.0 && (e_seams & 1u) != 0u)
        || (c.x == 0.0 && (e_seams & 2u) != 0u)
        || (c.y == 0.0 && (e_seams & 4u) != 0u);
    precise vec2 disp_uv = rim ? INTERPOLATE(e_disp_uv) : own_uv;
    precise vec3 dir = rim ? INTERPOLATE(e_disp_dir) : normal;

    float amount = 0.0;
    if (material.displacement.w != 0.0) {
        float h = textureLod(sampler2D(normal_tex, normal_samp), disp_uv, material.displacement.z).r;
        amount = h * material.displacement.x + material.displacement.y;
    }
    // World units, as mesh.vert's `uv_disp` and the bump shading of v_base read the scale. A
    // zero direction (a degenerate weld) stays put rather than becoming NaN.
    precise vec4 world = object.model * vec4(base, 1.0);
#if !TERRAIN
    v_base = world.xyz;
#endif
    precise vec3 world_dir = mat3(object.normal_matrix) * dir;
    float len2 = dot(world_dir, world_dir);
    if (len2 > 0.0) {
        world.xyz += world_dir * (inversesqrt(len2) * amount);
    }
    v_world = world.xyz;
#if TERRAIN
    // normal_matrix is inverse(model) transposed: its transpose takes world points back.
    v_object = (transpose(object.normal_matrix) * vec4(world.xyz, 1.0)).xyz;
#endif
    v_normal = mat3(object.normal_matrix) * normal;
    gl_Position = frame.view_proj * world;
}
