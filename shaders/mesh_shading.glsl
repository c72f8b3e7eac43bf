// The surface shading that mesh.frag, solid.frag and terrain.frag share; each is this body
// compiled with its own axes (shaders/permutations.rs names them).
// Permutations (shaders/permutations.rs): UNITS = 1 binds the eight unit slots and samples as
// many as the material has (map_Kd and the role maps map_Ka, map_Ks, map_Ns, map_Ke, map_d alike); ENV = 1
// adds the environment map (set 2) for reflective or refractive objects, so a scene without
// one binds no cube map; NORMAL_MAP = 1 (seed frame) or 2 (MikkTSpace) adds the normal map and
// the tangent streams, 3 a derivative bump map (also the shading of displaced surfaces), 4
// parallax occlusion, 5 the height field's normal over a displaced surface; ALPHA_TEST = 1 discards alpha below 0.5 (cut-outs), kept out of the
// other variants because a shader that can discard loses early depth testing on most GPUs.
// TERRAIN = 1 (field normals only), 2 (a height ramp) or 3 (layers), with DETAIL, shades a
// height-map terrain (terrain.glsl). SOLID = 1 evaluates a solid texture per fragment (solid.glsl, which alone brings noise.glsl
// in), 2 samples one stored in a 3D image; either scales Kd and Ka at the object-space position.
#include "frame.glsl"
#include "material.glsl"
#include "blinn_phong.glsl"
#include "units.glsl"
// Defaults first: every `#if` below may read them.
#ifndef SOLID
#define SOLID 0
#endif
#ifndef TERRAIN
#define TERRAIN 0
#endif
#if SOLID || TERRAIN
layout(location = 6) in vec3 v_object;
#endif
#if TERRAIN
#include "terrain.glsl"
#endif
#if SOLID == 1
#include "noise.glsl"
#include "solid.glsl"
#elif SOLID == 2
layout(set = SET_MATERIAL, binding = B_SOLID_TEX) uniform texture3D solid_tex;
layout(set = SET_MATERIAL, binding = B_SOLID_SAMP) uniform sampler solid_samp;
#endif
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
#elif NORMAL_MAP == 3 || NORMAL_MAP == 5
// The undisplaced surface, which the height's gradient is taken against.
layout(location = 5) in vec3 v_base;
#endif
#if NORMAL_MAP >= 4
#include "parallax.glsl"
#elif NORMAL_MAP
#include "normal_map.glsl"
#endif

layout(location = 0) out vec4 out_color;

void main() {
#if UNITS > 0 || NORMAL_MAP
    vec2 uv = v_uv;
#endif
#if NORMAL_MAP == 4
    vec3 normal = parallax(v_normal, uv);
#elif NORMAL_MAP == 5
    vec3 normal = displaced_normal(v_normal, uv);
#elif NORMAL_MAP
    vec3 normal = mapped_normal(v_normal, uv);
#elif TERRAIN
    // The field's own normal at this (x, z), whatever the patch's triangles are.
    TerrainUv terrain = terrain_coords(v_object, v_world, v_normal);
    vec4 field = terrain_field(terrain);
    vec3 normal = mat3(object.normal_matrix) * terrain_normal(field);
#else
    vec3 normal = v_normal;
#endif
#if UNITS > 0
    sample_units(uv);
    Surface surface = apply_roles(material_surface());
#else
    Surface surface = material_surface();
#endif
#if SOLID == 1
    vec3 q = (v_object - material.solid_center.xyz) * material.solid_center.w;
    // The pixel's footprint in pattern space, the square root of its area: terms finer than it
    // fade (solid.glsl).
    float footprint = material.solid_mode.z == 1u ? sqrt(length(cross(dFdx(q), dFdy(q)))) : 0.0;
    float v = solid_value(q, footprint, material.solid_mode.x, material.solid_noise, material.solid_params, material.solid_color0.a);
    vec3 solid = mix(material.solid_color0.rgb, material.solid_color1.rgb, v);
#elif SOLID == 2
    // Voxel centres span the bounds end to end (model::solid::SolidFrame::voxel_center).
    vec3 uvw = (v_object - material.solid_min.xyz) * material.solid_scale.xyz + material.solid_offset.xyz;
    vec4 texel = texture(sampler3D(solid_tex, solid_samp), uvw);
    vec3 solid = material.solid_mode.y == 1u ? texel.rgb : mix(material.solid_color0.rgb, material.solid_color1.rgb, texel.r);
#endif
#if SOLID
    surface.kd *= solid;
    surface.ka *= solid;
#endif
#if TERRAIN
    vec3 ground = terrain_color(terrain, field);
    surface.kd *= ground;
    surface.ka *= ground;
#endif
    vec4 color = material.flags.x == 1u
        ? vec4(surface.kd, surface.alpha)
        : vec4(blinn_phong(normal, v_world, surface), surface.alpha);
#if UNITS > 0
    color = apply_units(color);
#endif
#if ENV
    color.rgb = apply_environment(color.rgb, normal, v_world, surface.kd, surface.ka);
#endif
    color.rgb += surface.ke;
#if ALPHA_TEST
    if (color.a < 0.5) {
        discard;
    }
#endif
    // An opaque or cut-out surface covers its pixel: alpha is coverage, 1. A blended one's is
    // its opacity, which the blend accumulates over the background's.
    if (material.flags.y == 0u) {
        color.a = 1.0;
    }
    // The target is sRGB: write linear colour and let the hardware encode it.
    out_color = color;
}
