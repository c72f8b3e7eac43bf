#version 450
// A solid texture over the Blinn-Phong surface, evaluated per fragment or sampled from a 3D
// image (mesh_shading.glsl with SOLID; the axes are SolidFrag in permutations.rs).
#include "mesh_shading.glsl"
