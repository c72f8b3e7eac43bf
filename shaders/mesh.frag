#version 450
// The Blinn-Phong surface with the seed's texture units, normal perturbations, environment
// and cut-outs (mesh_shading.glsl; the axes are MeshFrag in permutations.rs).
#include "mesh_shading.glsl"
