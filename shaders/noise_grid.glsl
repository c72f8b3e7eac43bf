// The fractal noise of one sample of a W x H x D grid, shared by the shaders that write it:
// noise.comp (a buffer of f32, x fastest) and noise_image2d.comp / noise_image3d.comp (an
// R32_SFLOAT storage image). Sample (i, j, k) is at origin + (i, j, k) * scale, and
// N = sum_k gain^k g(L^k p + offset_k) / sum_k gain^k; `model::noise::Noise::fractal` is its f64
// reference. Include it after the shader's own bindings; it declares the push constants.
//
// 128 bytes, the push-constant size every device has. See noise.rs `Push` for the host side.
layout(push_constant) uniform Push {
    uvec4 grid;      // W, H, D, invocations per dispatch row
    uvec4 params;    // period n, octaves, seed, flags: dims | interp << 2 | exact << 4
    uvec4 origin_i;  // xyz: the origin's lattice cell, reduced mod n in f64 on the host; w: floor(scale) mod n
    uvec4 origin_hi; // xyz: bits 2^-1 .. 2^-32 of the origin's fraction; w: the same of the scale's
    uvec4 origin_lo; // xyz: bits 2^-33 .. 2^-64 of the origin's fraction; w: the same of the scale's
    uvec4 lac;       // x: L, y: L mod n (exact mode); z, w: the band noise.comp and noise_image2d.comp fill (first row, rows)
    vec4 plain;      // xyz: the origin in f32, w: the scale in f32 (the non-exact fallback)
    vec4 plain2;     // x: gain, y: L in f32 (the fallback)
} pc;

#include "noise.glsl"

// origin + idx * scale on one axis as (cell mod n, 64-bit fraction), exact mode, from the
// origin (cell oi, fraction oh.ol) and the scale (si = floor(scale) mod n, fraction sh.sl).
// Every product is exact: idx * floor(scale) is reduced mod n first ((idx mod n) * si < 2^32),
// and idx * (sh.sl) is two 32x32 -> 64-bit products whose words land on the fraction's words
// and the cell. Why not idx * scale in f32: it is off by up to idx * scale * 2^-24, and each
// octave multiplies that by L.
uvec3 noise_axis(uint idx, uint oi, uint oh, uint ol) {
    uint n = pc.params.x;
    uvec2 lo = noise_mul64(idx, pc.origin_lo.w); // high word at 2^-32, low word at 2^-64
    uvec2 hi = noise_mul64(idx, pc.origin_hi.w); // high word: whole steps, low word at 2^-32
    uint fl = ol + lo.y;
    uint carry_fl = fl < ol ? 1u : 0u;
    uint fh = oh + hi.y;
    uint carry = fh < oh ? 1u : 0u;
    uint fh2 = fh + lo.x;
    carry += fh2 < fh ? 1u : 0u;
    uint fh3 = fh2 + carry_fl;
    carry += fh3 < fh2 ? 1u : 0u;
    uint q = noise_addmod(oi, noise_mulmod(idx % n, pc.origin_i.w, n), n);
    q = noise_addmod(q, hi.x % n, n);
    q = noise_addmod(q, carry % n, n);
    return uvec3(q, fh3, fl);
}

// The fractal sum at grid index `idx` (i, j, k): every writer calls this one function, so the
// buffer and the image hold the same bits.
float noise_sample(uvec3 idx) {
    uint n = pc.params.x;
    uint octaves = pc.params.y;
    uint seed = pc.params.z;
    uint dims = pc.params.w & 3u;
    uint interp = (pc.params.w >> 2u) & 3u;
    bool exact = ((pc.params.w >> 4u) & 1u) != 0u;
    float gain = pc.plain2.x;

    float sum = 0.0;
    float total = 0.0;
    float amplitude = 1.0;
    if (exact) {
        uint lac = pc.lac.x;
        uint lac_mod = pc.lac.y;
        // L^k * p mod n per axis, advanced exactly from octave to octave.
        uvec3 px = noise_axis(idx.x, pc.origin_i.x, pc.origin_hi.x, pc.origin_lo.x);
        uvec3 py = noise_axis(idx.y, pc.origin_i.y, pc.origin_hi.y, pc.origin_lo.y);
        uvec3 pz = noise_axis(idx.z, pc.origin_i.z, pc.origin_hi.z, pc.origin_lo.z);
        for (uint k = 0u; k < octaves; k++) {
            uvec3 qx = noise_add_offset(px, noise_offset(k, 0u, n, seed), n);
            uvec3 qy = noise_add_offset(py, noise_offset(k, 1u, n, seed), n);
            uvec3 qz = noise_add_offset(pz, noise_offset(k, 2u, n, seed), n);
            // Only now, inside one cell, does the position become a float.
            uvec3 cell = uvec3(qx.x, dims > 1u ? qy.x : 0u, dims > 2u ? qz.x : 0u);
            vec3 f = vec3(noise_fraction(qx.y), noise_fraction(qy.y), noise_fraction(qz.y));
            sum += amplitude * noise_g(cell, f, dims, n, seed, interp);
            total += amplitude;
            amplitude *= gain;
            px = noise_scale_fixed(px, lac, lac_mod, n);
            py = noise_scale_fixed(py, lac, lac_mod, n);
            pz = noise_scale_fixed(pz, lac, lac_mod, n);
        }
    } else {
        // Non-integer lacunarity: plain f32 (see noise.glsl), approximate far from the origin.
        vec3 p = pc.plain.xyz + vec3(idx) * pc.plain.w;
        float frequency = 1.0;
        for (uint k = 0u; k < octaves; k++) {
            vec3 off = vec3(0.0);
            if (k > 0u) {
                uvec2 ox = noise_offset(k, 0u, n, seed);
                uvec2 oy = noise_offset(k, 1u, n, seed);
                uvec2 oz = noise_offset(k, 2u, n, seed);
                // Whole steps plus 1/256ths: exact in f32 for n <= 65536.
                off = vec3(float(ox.x), float(oy.x), float(oz.x)) + vec3(float(ox.y >> 24u), float(oy.y >> 24u), float(oz.y >> 24u)) / 256.0;
            }
            vec3 x = p * frequency + off;
            vec2 cx = noise_cell_f32(x.x, n);
            vec2 cy = noise_cell_f32(x.y, n);
            vec2 cz = noise_cell_f32(x.z, n);
            uvec3 cell = uvec3(uint(cx.x), dims > 1u ? uint(cy.x) : 0u, dims > 2u ? uint(cz.x) : 0u);
            sum += amplitude * noise_g(cell, vec3(cx.y, cy.y, cz.y), dims, n, seed, interp);
            total += amplitude;
            amplitude *= gain;
            frequency *= pc.plain2.y;
        }
    }
    return sum / total;
}
