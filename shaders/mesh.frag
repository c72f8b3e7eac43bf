#version 450
// Permutations (build.rs): UNITS = 0..8 texture units, compiled for exactly the number a
// material uses; ENV = 1 adds the environment map (set 2) for reflective or refractive
// objects, so a scene without one binds no cube map; NORMAL_MAP = 1 (seed frame) or 2
// (MikkTSpace) adds the normal map and the tangent streams, 3 a derivative bump map.
#include "frame.glsl"
#include "material.glsl"
#include "blinn_phong.glsl"
#include "units.glsl"
#if ENV
#include "environment.glsl"
#include "reflection.glsl"
#endif

layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_normal;
#if UNITS > 0 || NORMAL_MAP
layout(location = 2) in vec2 v_uv;
#endif
#if NORMAL_MAP == 1
layout(location = 3) in vec3 v_tangent;
layout(location = 4) in vec3 v_bitangent;
#elif NORMAL_MAP == 2
layout(location = 3) in vec4 v_tangent;
#endif
#if NORMAL_MAP
#include "normal_map.glsl"
#endif

layout(location = 0) out vec4 out_color;

void main() {
#if NORMAL_MAP
    vec3 normal = mapped_normal(v_normal, v_uv);
#else
    vec3 normal = v_normal;
#endif
    vec4 color = material.flags.x == 1u
        ? material.diffuse
        : vec4(blinn_phong(normal, v_world), material.diffuse.a);
#if UNITS > 0
    color = apply_units(color, v_uv);
#endif
#if ENV
    color.rgb = apply_environment(color.rgb, normal, v_world);
#endif
    // The target is sRGB: write linear colour and let the hardware encode it.
    out_color = color;
}
