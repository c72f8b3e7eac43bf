#version 450
// Voxelises a solid texture's v (solid.glsl) into level 0 of a 3D image over the object's bounds,
// one invocation per voxel, driven by `render::solid`. Voxel centres span the bounds end to
// end (`model::solid::SolidFrame::voxel_center`), so sampling at the bounds reads them exactly.
// Terms finer than the voxel spacing fade to their mean, as per fragment they do below the
// pixel's footprint: the stored volume is band-limited to what it can hold.
//
// Permutations (build.rs): FORMAT_RGBA8 = 0 writes R8_UNORM (where the device can store to it),
// 1 writes R8G8B8A8_UNORM, whose storage every device has; both hold v in red.
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

// `render::solid::VoxelizeUniforms`, field for field.
layout(set = 0, binding = 0) uniform Voxelize {
    uvec4 mode;     // x: pattern
    uvec4 noise;    // period, octaves, seed, interp
    vec4 params;    // turbulence, ring_scale, noise scale, gain
    vec4 color0;    // a: lacunarity
    vec4 center;    // xyz: bounds centre, w: 1 / the longest half-extent
    vec4 lower;     // xyz: the bounds' lower corner
    vec4 extent;    // xyz: the bounds' extent, w: the voxel spacing in pattern units
    uvec4 voxels;   // xyz: voxels per axis
} voxelize;

#if FORMAT_RGBA8
layout(set = 0, binding = 1, rgba8) uniform writeonly image3D volume;
#else
layout(set = 0, binding = 1, r8) uniform writeonly image3D volume;
#endif

#include "noise.glsl"
#include "solid.glsl"

void main() {
    uvec3 i = gl_GlobalInvocationID;
    uvec3 n = voxelize.voxels.xyz;
    if (i.x >= n.x || i.y >= n.y || i.z >= n.z) {
        return;
    }
    vec3 t = vec3(0.5);
    if (n.x > 1u) { t.x = float(i.x) / float(n.x - 1u); }
    if (n.y > 1u) { t.y = float(i.y) / float(n.y - 1u); }
    if (n.z > 1u) { t.z = float(i.z) / float(n.z - 1u); }
    vec3 p = voxelize.lower.xyz + t * voxelize.extent.xyz;
    vec3 q = (p - voxelize.center.xyz) * voxelize.center.w;
    float v = solid_value(q, voxelize.extent.w, voxelize.mode.x, voxelize.noise, voxelize.params, voxelize.color0.a);
    imageStore(volume, ivec3(i), vec4(v, v, v, 1.0));
}
