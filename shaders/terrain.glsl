// A height-map terrain's shading (terrain.frag's variants; `render::terrain` documents the
// textures). Everything is looked up at the fragment's object-space (x, z), so a coarse
// level-of-detail patch is lit and coloured exactly like the full grid beneath it.
// TERRAIN: 1 field normals and Kd, 2 a ramp by normalised height, 3 up to four layers blended
// by height and slope. DETAIL 1 multiplies by 2 x a tiled detail texture.

layout(set = SET_MATERIAL, binding = B_TERRAIN_FIELD_TEX) uniform texture2D terrain_field_tex;
layout(set = SET_MATERIAL, binding = B_TERRAIN_FIELD_SAMP) uniform sampler terrain_field_samp;
#if TERRAIN == 2
layout(set = SET_MATERIAL, binding = B_TERRAIN_COLOR_TEX) uniform texture2D terrain_ramp_tex;
layout(set = SET_MATERIAL, binding = B_TERRAIN_COLOR_SAMP) uniform sampler terrain_ramp_samp;
#elif TERRAIN == 3
layout(set = SET_MATERIAL, binding = B_TERRAIN_COLOR_TEX) uniform texture2DArray terrain_layers_tex;
layout(set = SET_MATERIAL, binding = B_TERRAIN_COLOR_SAMP) uniform sampler terrain_layers_samp;
#endif
#if DETAIL
layout(set = SET_MATERIAL, binding = B_TERRAIN_DETAIL_TEX) uniform texture2D terrain_detail_tex;
layout(set = SET_MATERIAL, binding = B_TERRAIN_DETAIL_SAMP) uniform sampler terrain_detail_samp;
#endif

// The terrain's texture coordinate at object-space p: texel centres are grid points, so the
// field's first and last texels sit on the terrain's edges.
vec2 terrain_uv(vec3 p) {
    return (p.xz + material.terrain_frame.zw) * material.terrain_frame.xy;
}

// A fragment's terrain coordinate and its screen derivatives, which every terrain look-up
// takes explicitly (textureGrad).
struct TerrainUv {
    vec2 uv;
    vec2 dx;
    vec2 dy;
};

// On the surface the derivatives are the fragment's own. A skirt (a vertical strip hung under
// an LOD patch's border, model::terrain_lod) shows where the surface beside it sits lower, and
// is meant to pass for that surface: its (x, z) barely moves down the screen, so its own
// derivatives would pick a finer mip than the surface's (a line of different shade). There
// they are those of the surface's tangent plane (the edge vertex's normal, which the skirt
// carries) along the same view rays. Skirts are exactly vertical in object space; the height
// field's triangles never are (a finite height over a positive spacing).
TerrainUv terrain_coords(vec3 p, vec3 world, vec3 world_normal) {
    vec3 dpx = dFdx(p);
    vec3 dpy = dFdy(p);
    vec3 g = cross(dpx, dpy);
    if (abs(g.y) <= 1e-4 * length(g)) {
        // Object space: M^-1 = transpose(normal_matrix), and normals go back by transpose(M).
        vec3 v = transpose(mat3(object.normal_matrix)) * (world - frame.eye.xyz);
        vec3 n = transpose(mat3(object.model)) * world_normal;
        float vn = dot(v, n);
        // Edge-on, the plane's footprint is unbounded: cap it (and keep its sign).
        float floor_vn = 1e-3 * length(v) * length(n);
        vn = abs(vn) < floor_vn ? (vn < 0.0 ? -floor_vn : floor_vn) : vn;
        dpx -= v * (dot(dpx, n) / vn);
        dpy -= v * (dot(dpy, n) / vn);
    }
    vec2 s = material.terrain_frame.xy;
    return TerrainUv(terrain_uv(p), dpx.xz * s, dpy.xz * s);
}

// rgb: the field's normal, (n + 1) / 2; a: the normalised height. The field texture is
// W x H with texel centres at (i + 0.5) / W: the grid's 0..1 maps onto the centres.
vec4 terrain_field(TerrainUv t) {
    vec2 size = vec2(textureSize(sampler2D(terrain_field_tex, terrain_field_samp), 0));
    vec2 k = (size - 1.0) / size;
    return textureGrad(sampler2D(terrain_field_tex, terrain_field_samp), t.uv * k + 0.5 / size, t.dx * k, t.dy * k);
}

vec3 terrain_normal(vec4 field) {
    return normalize(field.rgb * 2.0 - 1.0);
}

// 1 inside [lo, hi], falling to 0 over `band` outside it.
float terrain_band(float x, float lo, float hi, float band) {
    return smoothstep(lo - band, lo, x) * (1.0 - smoothstep(hi, hi + band, x));
}

vec3 terrain_color(TerrainUv t, vec4 field) {
    vec3 c = vec3(1.0);
#if TERRAIN == 2
    c = texture(sampler2D(terrain_ramp_tex, terrain_ramp_samp), vec2(field.a, 0.5)).rgb;
#elif TERRAIN == 3
    float h = field.a;
    float slope = degrees(acos(clamp(terrain_normal(field).y, -1.0, 1.0)));
    vec3 sum = vec3(0.0);
    float total = 0.0;
    for (uint i = 0u; i < material.terrain_mode.x; i++) {
        vec4 b = material.terrain_bands[i];
        // Blended over 0.05 of the height range and 5 degrees of slope at each end.
        float w = terrain_band(h, b.x, b.y, 0.05) * terrain_band(slope, b.z, b.w, 5.0);
        vec2 r = material.terrain_uv[i].xy;
        sum += w * textureGrad(sampler2DArray(terrain_layers_tex, terrain_layers_samp), vec3(t.uv * r, float(i)), t.dx * r, t.dy * r).rgb;
        total += w;
    }
    // Where no layer claims the ground, layer 0 shows rather than black.
    vec2 r0 = material.terrain_uv[0].xy;
    vec3 first = textureGrad(sampler2DArray(terrain_layers_tex, terrain_layers_samp), vec3(t.uv * r0, 0.0), t.dx * r0, t.dy * r0).rgb;
    c = (sum + 1e-3 * first) / (total + 1e-3);
#endif
#if DETAIL
    vec2 d = material.terrain_detail.xy;
    c *= 2.0 * textureGrad(sampler2D(terrain_detail_tex, terrain_detail_samp), t.uv * d, t.dx * d, t.dy * d).rgb;
#endif
    return c;
}
