//! A naive f32 fractal value noise, **for the `noise` chart only**: the comparison its
//! large-coordinate panel draws, not a path any renderer or CLI uses.
//!
//! It has `model::noise`'s definitions, bit for bit where they are integers: the same lattice
//! hash and rand ([`hash`], [`rand`]), the same four interpolation weights, the same octave
//! offsets ([`Noise::offset`]) and the same normalised sum. What it does not have is the care
//! about precision: the position is a plain f32 from the start (`t as f32`), each octave's
//! λᵏ·t + offₖ is computed in f32, and the cell is `floor` of that f32, as a shader that just
//! writes `floor(p)` and `fract(p)` would. Far from the origin f32's 24 bits hold the integer
//! part and little else: at 1e7 the spacing of f32 values is 1, so every fraction is 0 and the
//! noise is the lattice values alone (FastNoiseLite's and webgl-noise's known failure). The
//! chart shows that error growing with the magnitude next to the real CPU and GPU paths, which
//! reduce the position modulo the period before anything becomes f32.

use ashlar::model::noise::{hash, rand, Interp, Noise};

/// The blend weight of the upper lattice point at fraction `f`, in f32.
fn weight(interp: Interp, f: f32) -> f32 {
    match interp {
        Interp::Linear => f,
        Interp::Cosine => (1.0 - (std::f32::consts::PI * f).cos()) * 0.5,
        Interp::Smoothstep => f * f * (3.0 - 2.0 * f),
        Interp::Quintic => f * f * f * (f * (f * 6.0 - 15.0) + 10.0),
    }
}

/// g at `q`, all in f32: the cell is floor(q) (wrapped into the period as an integer), the
/// fraction q − floor(q).
fn g(noise: &Noise, q: [f32; 3]) -> f32 {
    let d = noise.dims as usize;
    let n = noise.period as i64;
    let mut base = [0u32; 3];
    let mut w = [0.0f32; 3];
    for a in 0..d {
        let fl = q[a].floor();
        base[a] = (fl as i64).rem_euclid(n) as u32;
        w[a] = weight(noise.interp, q[a] - fl);
    }
    let mut sum = 0.0f32;
    for corner in 0..(1u32 << d) {
        let mut wt = 1.0f32;
        let mut at = [0u32; 3];
        for a in 0..d {
            let up = corner >> a & 1 == 1;
            at[a] = if up { (base[a] + 1) % noise.period } else { base[a] };
            wt *= if up { w[a] } else { 1.0 - w[a] };
        }
        sum += wt * rand(hash(at[0], at[1], at[2], noise.seed)) as f32;
    }
    sum
}

/// The fractal sum at `p`, the position given as f32 (the caller's `t as f32`): Σₖ gainᵏ ·
/// g(λᵏ·p + offₖ) / Σₖ gainᵏ with every product and sum in f32.
pub(super) fn fractal(noise: &Noise, p: [f32; 3]) -> f32 {
    let (gain, lacunarity) = (noise.gain as f32, noise.lacunarity as f32);
    let (mut sum, mut total, mut amplitude, mut frequency) = (0.0f32, 0.0f32, 1.0f32, 1.0f32);
    for k in 0..noise.octaves {
        let off = noise.offset(k).map(|o| o as f32);
        let q = [0, 1, 2].map(|a| p[a] * frequency + off[a]);
        sum += amplitude * g(noise, q);
        total += amplitude;
        amplitude *= gain;
        frequency *= lacunarity;
    }
    sum / total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn near_the_origin_it_is_the_reference_and_far_from_it_it_is_not() {
        for interp in [Interp::Linear, Interp::Cosine, Interp::Smoothstep, Interp::Quintic] {
            let noise = Noise { octaves: 6, seed: 5, ..Noise::new(2, 32, interp) };
            let mut worst = 0.0f64;
            for s in 0..200 {
                let p = [s as f64 * 0.137, s as f64 * 0.071 + 1.0, 0.0];
                let naive = fractal(&noise, p.map(|x| x as f32)) as f64;
                worst = worst.max((naive - noise.fractal(p)).abs());
            }
            assert!(worst < 1e-4, "{interp:?}: {worst}");
        }
        // At 1e7 the f32 position has no fraction left: the same value at +0 and +0.4.
        let noise = Noise::new(1, 32, Interp::Linear);
        assert_eq!(fractal(&noise, [(1e7 + 0.4f64) as f32, 0.0, 0.0]), fractal(&noise, [1e7, 0.0, 0.0]));
    }
}
