#version 450
// A height-map terrain's field normals and colour (mesh_shading.glsl with TERRAIN; the axes
// are TerrainFrag in permutations.rs).
#include "mesh_shading.glsl"
