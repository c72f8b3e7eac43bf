// The seed's solid textures: wood, marble and noise as a scalar v in [0, 1] at pattern-space q,
// the GPU twin of `model::solid::SolidTexture::value` (the f64 reference). Included by mesh.frag
// (SOLID 1, per fragment, with the pixel's footprint) and solid_voxelize.comp (with the voxel's).
// Needs noise.glsl.
//
// Positions here are small (pattern space is the object's bounds scaled to [-1, 1]), so the
// lattice coordinate is a plain f32 (noise_cell_f32); the exact fixed-point path of noise.comp
// is for coordinates far from the origin, which an object's own space never reaches.
//
// Band limiting: each octave, and the rings, fade to their mean (1/2) as the footprint grows
// from one of their periods to two. A term finer than that cannot be shown and aliases instead
// (see model/solid.rs, and tests/stability_solid.rs for the measurement that chose the band).

// The fade weight of a term when the footprint spans `spacing` of its periods (lattice cells).
float solid_fade(float spacing) {
    return clamp(2.0 - spacing, 0.0, 1.0);
}

// The fractal sum at t (lattice units) with octave 0's lattice spacing `spacing0` in
// footprints. nz: period, octaves, seed, interp; gain and lacunarity as floats.
float solid_fractal(vec3 t, float spacing0, uvec4 nz, float gain, float lacunarity) {
    uint n = nz.x;
    float sum = 0.0;
    float total = 0.0;
    float amplitude = 1.0;
    float frequency = 1.0;
    for (uint k = 0u; k < nz.y; k++) {
        float w = solid_fade(spacing0 * frequency);
        float g = 0.5;
        if (w > 0.0) {
            vec3 off = vec3(0.0);
            if (k > 0u) {
                uvec2 ox = noise_offset(k, 0u, n, nz.z);
                uvec2 oy = noise_offset(k, 1u, n, nz.z);
                uvec2 oz = noise_offset(k, 2u, n, nz.z);
                off = vec3(float(ox.x), float(oy.x), float(oz.x)) + vec3(float(ox.y >> 24u), float(oy.y >> 24u), float(oz.y >> 24u)) / 256.0;
            }
            vec3 x = t * frequency + off;
            vec2 cx = noise_cell_f32(x.x, n);
            vec2 cy = noise_cell_f32(x.y, n);
            vec2 cz = noise_cell_f32(x.z, n);
            g = noise_g(uvec3(uint(cx.x), uint(cy.x), uint(cz.x)), vec3(cx.y, cy.y, cz.y), 3u, n, nz.z, nz.w);
        }
        sum += amplitude * (w * g + (1.0 - w) * 0.5);
        total += amplitude;
        amplitude *= gain;
        frequency *= lacunarity;
    }
    return sum / total;
}

// v at pattern-space q, `footprint` pattern units wide. pattern: 0 wood, 1 marble, 2 noise;
// params: turbulence, ring_scale, noise scale, gain.
float solid_value(vec3 q, float footprint, uint pattern, uvec4 nz, vec4 params, float lacunarity) {
    float n = solid_fractal(q * params.z, footprint * params.z, nz, params.w, lacunarity);
    if (pattern == 2u) {
        return n;
    }
    float ring = pattern == 0u ? length(q.xz) : q.x;
    float phase = params.y * ring + params.x * n;
    float profile = pattern == 0u ? 0.5 - 0.5 * cos(6.283185307179586 * phase) : 0.5 + 0.5 * sin(6.283185307179586 * phase);
    return 0.5 + (profile - 0.5) * solid_fade(params.y * footprint);
}
