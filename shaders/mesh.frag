#version 450
#include "frame.glsl"
#include "material.glsl"
#include "blinn_phong.glsl"

layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_normal;

layout(location = 0) out vec4 out_color;

void main() {
    // The target is sRGB: write linear colour and let the hardware encode it.
    out_color = vec4(blinn_phong(v_normal, v_world), material.diffuse.a);
}
