// The seed's fractal value noise on a periodic lattice: the GPU twin of `src/model/noise.rs`,
// the f64 reference it is tested against (tests/noise.rs). Same hash, same rand, same four
// interpolations, same octave offsets, same normalised sum.
//
// Precision plan (why each step is done as it is):
// - The hash and rand are integer arithmetic mod 2^32, so they are the CPU's bits exactly.
// - A coordinate is carried as (q, fh, fl): q the lattice cell, an integer in [0, n), and the
//   position inside it as a 64-bit fixed-point fraction (fh / 2^32 + fl / 2^64). f32 has 24
//   bits in all, so a plain float at t = 1e7 has no fraction left (FastNoiseLite's failure);
//   here the integer part never meets a float.
// - With an integer lacunarity L, octave k reads L^k * t + offset_k, reduced mod n. In this
//   form that is exact integer arithmetic (noise_scale_fixed), so nothing is lost from octave
//   to octave; in f32, L^k * t loses log2(L) bits of fraction per octave.
// - Why 64 bits and not an f32 or 32-bit fraction: an error e in the fraction reaches octave k
//   as L^k * e, weighted by gain^k. With L * gain > 1 (L = 3, gain = 0.6) an f32 fraction's
//   2^-25 gave 2.4e-5 at 16 octaves against the f64 reference; 2^-64 leaves nothing visible.
// - Only the final fraction inside a cell becomes a float, for the interpolation weight, where
//   f32's 2^-24 relative error is all that is left.
// - For a non-integer lacunarity, L^k * t mod n has no such integer form (L^k * n is not a
//   multiple of n), so that case is plain f32 (noise_cell_f32), documented as approximate.
//
// Naga's GLSL front end is the lowest common denominator: scalar uint ops only (no vector
// shifts), no out parameters, no umulExtended.

// Splits a 32x32-bit product into (high word, low word), exact: four 16x16 products, each
// below 2^32, recombined with explicit carries.
uvec2 noise_mul64(uint a, uint b) {
    uint al = a & 0xffffu;
    uint ah = a >> 16u;
    uint bl = b & 0xffffu;
    uint bh = b >> 16u;
    uint ll = al * bl;
    uint lh = al * bh;
    uint hl = ah * bl;
    uint hh = ah * bh;
    uint mid = lh + hl;
    uint mid_carry = mid < lh ? 0x10000u : 0u; // a wrapped mid is worth 2^48: 2^16 in the high word
    uint lo = ll + (mid << 16u);
    uint lo_carry = lo < ll ? 1u : 0u;
    return uvec2(hh + (mid >> 16u) + mid_carry + lo_carry, lo);
}

// (a + b) mod n for a, b in [0, n): n <= 65536, so the sum cannot wrap.
uint noise_addmod(uint a, uint b, uint n) {
    uint s = a + b;
    return s >= n ? s - n : s;
}

// (a * b) mod n for a, b in [0, n): below 65536^2 = 2^32, so the product is exact in uint.
uint noise_mulmod(uint a, uint b, uint n) {
    return (a * b) % n;
}

// `model::noise::hash`: pcg3d (Jarzynski and Olano 2020) on (x, y, z ^ seed * phi), as the
// Rust computes it. GLSL uint multiply, add, shift and xor wrap mod 2^32 like Rust's wrapping_*.
uint noise_hash(uint x, uint y, uint z, uint seed) {
    uint vx = x * 1664525u + 1013904223u;
    uint vy = y * 1664525u + 1013904223u;
    uint vz = (z ^ (seed * 0x9e3779b9u)) * 1664525u + 1013904223u;
    vx += vy * vz;
    vy += vz * vx;
    vz += vx * vy;
    vx ^= vx >> 16u;
    vy ^= vy >> 16u;
    vz ^= vz >> 16u;
    vx += vy * vz;
    vy += vz * vx;
    return vx + vx * vy;
}

// `model::noise::rand`: the top 24 bits over 2^24, exact in f32 (24-bit significand).
float noise_rand(uint h) {
    return float(h >> 8u) / 16777216.0;
}

// `Interp::weight` (0 linear, 1 cosine, 2 smoothstep, 3 quintic) at fraction f in [0, 1].
// The three curves are symmetric, w(1 - f) = 1 - w(f), and each is evaluated on the half
// nearer 0 and mirrored: near f = 1 the quintic's 6f^2 - 15f + 10 cancels terms of 15 to leave
// 1, and f32 loses ~1e-6 there (measured 6.3e-7 against the f64 reference); on [0, 1/2] it
// stays in [4, 10] and is multiplied by f^3 <= 1/8. 1 - f is exact for f in [1/2, 1]
// (Sterbenz), and the mirror keeps w(0) = 0 and w(1) = 1 exact, so g = rand at lattice points
// holds bit for bit.
float noise_weight(uint interp, float f) {
    if (interp == 0u) {
        return f;
    }
    bool upper = f > 0.5;
    float u = upper ? 1.0 - f : f;
    float w;
    if (interp == 1u) {
        // (1 - cos(pi u)) / 2 = sin^2(pi u / 2). GLSL's cos may be off by 2^-11 (the Vulkan
        // spec's bound), far above the 1e-6 the CPU comparison allows, so sin is a Taylor
        // polynomial, to x^9: under 2e-9 on [0, pi/4].
        float x = u * 1.5707963267948966;
        float x2 = x * x;
        float s = x * (1.0 + x2 * (-1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0 + x2 * (1.0 / 362880.0)))));
        w = s * s;
    } else if (interp == 2u) {
        w = u * u * (3.0 - 2.0 * u);
    } else {
        w = u * u * u * (u * (u * 6.0 - 15.0) + 10.0);
    }
    return upper ? 1.0 - w : w;
}

// `Noise::g` from a cell already reduced into [0, n) per axis and the fraction inside it: the
// 2^dims corners around the cell, each rand(hash(corner, seed)) weighted by the product of its
// axes' weights, in the CPU's corner and axis order. Axes at or above `dims` are 0, as there.
float noise_g(uvec3 cell, vec3 f, uint dims, uint n, uint seed, uint interp) {
    float wx = noise_weight(interp, f.x);
    float wy = dims > 1u ? noise_weight(interp, f.y) : 0.0;
    float wz = dims > 2u ? noise_weight(interp, f.z) : 0.0;
    // The upper neighbour wraps: f(n) = f(0).
    uint ux = cell.x + 1u == n ? 0u : cell.x + 1u;
    uint uy = cell.y + 1u == n ? 0u : cell.y + 1u;
    uint uz = cell.z + 1u == n ? 0u : cell.z + 1u;
    float sum = 0.0;
    uint corners = 1u << dims;
    for (uint c = 0u; c < corners; c++) {
        bool up_x = (c & 1u) != 0u;
        bool up_y = (c & 2u) != 0u;
        bool up_z = (c & 4u) != 0u;
        float weight = up_x ? wx : 1.0 - wx;
        uint x = up_x ? ux : cell.x;
        uint y = 0u;
        uint z = 0u;
        if (dims > 1u) {
            weight *= up_y ? wy : 1.0 - wy;
            y = up_y ? uy : cell.y;
        }
        if (dims > 2u) {
            weight *= up_z ? wz : 1.0 - wz;
            z = up_z ? uz : cell.z;
        }
        sum += weight * noise_rand(noise_hash(x, y, z, seed));
    }
    return sum;
}

// `Noise::offset(k)` on axis a, as (whole lattice steps below n, fraction as 32-bit fixed
// point): h % n plus (h >> 24) / 256, whose fixed-point form is (h >> 24) << 24, exact.
uvec2 noise_offset(uint k, uint a, uint n, uint seed) {
    if (k == 0u) {
        return uvec2(0u);
    }
    uint h = noise_hash(k, a, 0x6f637461u, seed ^ 0x9e3779b9u);
    return uvec2(h % n, (h >> 24u) << 24u);
}

// (q, fh, fl) + (oq, ofh) mod n, a coordinate plus an octave offset (whose fraction has no
// low word): the fraction's overflow carries one step into the cell.
uvec3 noise_add_offset(uvec3 p, uvec2 o, uint n) {
    uint fh = p.y + o.y;
    uint carry = fh < p.y ? 1u : 0u;
    return uvec3(noise_addmod(noise_addmod(p.x, o.x, n), carry % n, n), fh, p.z);
}

// L * (q, fh, fl) mod n for an integer lacunarity L (`lac_mod` = L mod n), exact: the fraction
// is multiplied word by word (two 32x32 -> 64-bit products), each high word carrying upwards,
// and the cell is (L mod n) * q plus the whole steps the fraction grew into.
uvec3 noise_scale_fixed(uvec3 p, uint lac, uint lac_mod, uint n) {
    uvec2 lo = noise_mul64(lac, p.z);
    uvec2 hi = noise_mul64(lac, p.y);
    uint fh = hi.y + lo.x;
    uint carry = fh < hi.y ? 1u : 0u;
    uint q = noise_addmod(noise_mulmod(p.x, lac_mod, n), hi.x % n, n);
    return uvec3(noise_addmod(q, carry % n, n), fh, lo.y);
}

// A fixed-point fraction's high word as the f32 interpolation fraction, rounded to nearest
// (the low word is below f32's resolution except right at 0, where it is below 2^-32).
// Rounding up to exactly 1.0 (within 2^-25 of the next cell) gives the upper corner's full
// weight, the continuous limit, so it needs no special case.
float noise_fraction(uint fh) {
    return float(fh) * 2.3283064365386963e-10; // 2^-32
}

// The plain-f32 fallback for a non-integer lacunarity (and solid textures' small positions):
// x reduced mod n in f32, as the CPU's `g` does in f64. A tiny negative x reduces to n itself
// by rounding, which is lattice point 0 again (cell n - 1 at fraction 0 would be a seam).
vec2 noise_cell_f32(float x, uint n) {
    float fn = float(n);
    float t = max(x - fn * floor(x / fn), 0.0);
    if (t >= fn) {
        t = 0.0;
    }
    float i = floor(t);
    return vec2(float(min(uint(i), n - 1u)), t - i);
}
