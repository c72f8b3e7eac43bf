//! `noise.comp`'s push constants (shared by the image variants): the grid, the noise's
//! parameters and the origin split into an exact integer cell and a 64-bit fixed-point fraction,
//! so the GPU's samples keep the bits the CPU's f64 has, and when that is possible.

use bytemuck::{Pod, Zeroable};

use crate::model::noise::{Interp, Noise};

/// Invocations per workgroup (the shader's `local_size_x`).
pub(super) const LOCAL: u32 = 64;

/// Whether [`noise_on_gpu`](super::noise_on_gpu) computes `noise` exactly as the CPU does, to f32 rounding at any
/// coordinate: true for an integer lacunarity from 1 to 2³² − 1 (the shader multiplies the
/// 32-bit fixed-point fraction by it). Otherwise the GPU evaluates in plain f32: close to the
/// CPU near the origin (within ~1e-4 for small grids), increasingly wrong far from it, and a
/// caller that needs far coordinates should use [`noise_on_cpu`](crate::model::noise_on_cpu).
pub fn noise_gpu_exact(noise: &Noise) -> bool {
    let l = noise.lacunarity;
    l.fract() == 0.0 && (1.0..=u32::MAX as f64).contains(&l)
}

/// `noise.comp`'s push-constant block, field for field (each a 16-byte vector).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(super) struct Push {
    pub(super) grid: [u32; 4],
    params: [u32; 4],
    origin_i: [u32; 4],
    origin_hi: [u32; 4],
    origin_lo: [u32; 4],
    pub(super) lac: [u32; 4],
    plain: [f32; 4],
    plain2: [f32; 4],
}

/// `x` as (floor(x) mod n, the fraction x − floor(x) as 64-bit fixed point). floor and fmod of
/// an integer are exact in f64, and so is x − floor(x) but for a tiny negative x, where it
/// rounds to 1, which carries into the cell. `as u64` truncates below 2^-64 (the f64 fraction of
/// a value below 2^53 has no bits there unless it is below 2^-11) and saturates at 2^64 − 1.
fn split(x: f64, n: u32) -> (u32, u64) {
    let fl = x.floor();
    let cell = fl.rem_euclid(n as f64) as u32;
    let f = x - fl;
    let (cell, f) = if f >= 1.0 { ((cell + 1) % n, f - 1.0) } else { (cell, f) };
    (cell, (f * 18_446_744_073_709_551_616.0) as u64)
}

pub(super) fn push(noise: &Noise, size: [u32; 3], origin: [f64; 3], scale: f64, row: u32) -> Push {
    let n = noise.period;
    let interp = match noise.interp {
        Interp::Linear => 0,
        Interp::Cosine => 1,
        Interp::Smoothstep => 2,
        Interp::Quintic => 3,
    };
    let exact = noise_gpu_exact(noise);
    let mut p = Push {
        grid: [size[0], size[1], size[2], row],
        params: [n, noise.octaves, noise.seed, noise.dims | interp << 2 | (exact as u32) << 4],
        // The fallback reads the whole origin in f32: reducing it mod n would change the noise,
        // as the octaves' periods n / Lᵏ do not divide n.
        plain: [origin[0] as f32, origin[1] as f32, origin[2] as f32, scale as f32],
        plain2: [noise.gain as f32, noise.lacunarity as f32, 0.0, 0.0],
        ..Push::zeroed()
    };
    if !exact {
        return p;
    }
    let lac = noise.lacunarity as u32;
    p.lac = [lac, lac % n, 0, 0];
    // The origin's cell is reduced mod n in f64, before any f32 could lose it, and its fraction
    // travels in 64-bit fixed point (see shaders/noise.glsl for why not f32). The scale likewise:
    // idx · scale ≡ idx · (scale mod n) (mod n) for an integer idx, so its integer part travels
    // mod n, in the w components.
    for (a, &o) in origin.iter().chain([&scale]).enumerate() {
        let (cell, fixed) = split(o, n);
        p.origin_i[a] = cell;
        p.origin_hi[a] = (fixed >> 32) as u32;
        p.origin_lo[a] = fixed as u32;
    }
    p
}


#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_reduces_exactly_and_carries() {
        const HALF: u64 = 1 << 63;
        assert_eq!(split(1e9 + 0.25, 16), ((1_000_000_000u64 % 16) as u32, HALF / 2));
        assert_eq!(split(-0.25, 16), (15, HALF + HALF / 2));
        assert_eq!(split(-1e-20, 16), (0, 0), "a fraction rounding to 1 carries");
        assert_eq!(split(-33.5, 16), (14, HALF));
        assert_eq!(split(0.1, 16).1, (0.1f64 * 2f64.powi(64)) as u64);
        assert!(noise_gpu_exact(&Noise::new(2, 8, Interp::Linear)));
        assert!(!noise_gpu_exact(&Noise { lacunarity: 1.9, ..Noise::new(2, 8, Interp::Linear) }));
    }
}
