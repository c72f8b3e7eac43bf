// Material: set 1. Binding 0 is this block (mirrors `render::uniforms::MaterialUniforms`);
// texture unit i uses B_UNITi_TEX and B_UNITi_SAMP (shaders/permutations.rs), declared in units.glsl.

layout(set = SET_MATERIAL, binding = B_MATERIAL) uniform Material {
    vec4 ambient;           // rgb: Ka
    vec4 diffuse;           // rgb: Kd, a: d (dissolve)
    vec4 specular;          // rgb: Ks, a: Ns (shininess)
    vec4 uv[MAX_UNITS];     // per unit: xy scale, zw offset (MTL -s / -o)
    uvec4 combine[2];       // per unit: 0 modulate, 1 decal, 2 add
    uvec4 flags;            // x: 1 = unlit (colour = Kd, then the units); y: 1 = blended (alpha
                            // is opacity; otherwise 1, coverage); z: the texture units sampled
    uvec4 env_mode;         // x: 0 none, 1 reflect, 2 refract, 3 fresnel, 4 position; y: 1 = glossy;
                            // z: 1 = irradiance lights the diffuse term; w: the glossy lobe's slot
    vec4 env_params;        // x: ior, y: mix (1 = environment only, 0 = Blinn-Phong only)
    vec4 normal;            // normal map: x strength, y green sign, z 1 = object space
    vec4 displacement;      // x: world height of a stored 1.0 (scale), y: bias, z: the level
                            // textureLod reads, w: 1 = displaced
    vec4 emission;          // rgb: Ke
    uvec4 role[2];          // per unit: 0 the colour (combine), 1 Ka, 2 Ks, 3 Ns, 4 Ke, 5 d
    uvec4 channel[2];       // per unit, for scalar roles (Ns, d): 0 r, 1 g, 2 b, 3 a, 4 luminance
    // The solid texture (solid.glsl; `render::uniforms::SolidUniforms` documents each field).
    uvec4 solid_mode;       // x: pattern (0 wood, 1 marble, 2 noise), y: 1 = the volume holds colours,
                            // z: 1 = band-limited
    uvec4 solid_noise;      // x: period, y: octaves, z: seed, w: interp
    vec4 solid_params;      // x: turbulence, y: ring_scale, z: noise scale, w: gain
    vec4 solid_color0;      // rgb: the colour at v = 0, a: lacunarity
    vec4 solid_color1;      // rgb: the colour at v = 1
    vec4 solid_center;      // xyz: the bounds' centre (object space), w: 1 / the longest half-extent
    vec4 solid_min;         // xyz: the bounds' lower corner, object space
    vec4 solid_scale;       // xyz: per axis, (voxels - 1) / (extent * voxels), 0 on a flat axis
    vec4 solid_offset;      // xyz: per axis, 0.5 / voxels
    // A terrain (`render::terrain::TerrainUniforms`).
    vec4 terrain_frame;     // xy: 1 / size (X, Z), zw: size / 2: uv = (xz + zw) * xy
    vec4 terrain_detail;    // xy: the detail's tiles across the terrain
    uvec4 terrain_mode;     // x: layer count
    vec4 terrain_bands[4];  // per layer: min, max normalised height; min, max slope (degrees)
    vec4 terrain_uv[4];     // per layer: xy tiles across the terrain
} material;
