//! Issue 12 §4, the noise part: where fractal value noise is known to break down, on the CPU
//! (the f64 reference) and on the GPU (the storage-buffer path and the R32_SFLOAT image path),
//! under validation: the period's wrap-around at every face of the period cube, far and
//! negative coordinates, 16 octaves, and what happens to octaves above the samples' Nyquist
//! limit. (Split from tests/stability.rs to keep each file short.)

use crate::common;

use ashlar::gpu::Context;
use ashlar::model::noise::{Interp, Noise};
use ashlar::{noise_image_on_gpu, noise_on_cpu, noise_on_gpu};

const ALL: [Interp; 4] = [Interp::Linear, Interp::Cosine, Interp::Smoothstep, Interp::Quintic];

/// The three ways to make a grid.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Path {
    Cpu,
    Buffer,
    Image,
}

const PATHS: [Path; 3] = [Path::Cpu, Path::Buffer, Path::Image];

fn grid(ctx: &Context, path: Path, noise: &Noise, size: [u32; 3], origin: [f64; 3], scale: f64) -> Vec<f32> {
    match path {
        Path::Cpu => noise_on_cpu(noise, size, origin, scale),
        Path::Buffer => noise_on_gpu(ctx, noise, size, origin, scale),
        Path::Image => noise_image_on_gpu(ctx, noise, size, origin, scale),
    }
    .unwrap()
}

fn max_diff(a: &[f32], b: &[f32]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (*x as f64 - *y as f64).abs()).fold(0.0, f64::max)
}

/// The steepest a fractal sum can change per lattice unit along one axis: each octave's weight
/// has slope at most 1.875 (quintic; π/2 cosine, 1.5 smoothstep, 1 linear) per octave lattice
/// unit, times |Δrand| < 1, and octave k runs Lᵏ times faster with amplitude gainᵏ.
fn lipschitz(noise: &Noise) -> f64 {
    let (mut slope, mut total) = (0.0, 0.0);
    for k in 0..noise.octaves as i32 {
        slope += noise.gain.powi(k) * noise.lacunarity.powi(k) * 1.875;
        total += noise.gain.powi(k);
    }
    slope / total
}

/// No seam where the period wraps, in 1D at t = n and in 2D/3D at every face (and so every edge
/// and corner) of the period cube, on the CPU and both GPU paths:
///
/// - a grid of spacing h = 1/4 covering [−h/2, n + h/2] in every axis: along every line of
///   every axis the samples just outside each face equal, bit for bit, those just inside the
///   opposite face (N(−h/2) = N(n − h/2), N(n + h/2) = N(h/2)), and the steps across the faces
///   are ordinary steps at that spacing: their largest within 1.5× the largest inside the
///   period, their mean (2D, 3D: over every line) within 1.5× the mean inside;
/// - 2-sample straddles ε = 2⁻¹² wide around the corner (n, n, n) and around points of each
///   face: across the face the noise moves no more than its Lipschitz bound allows at that
///   spacing (a seam, f(n) ≠ f(0), would jump by a lattice difference, ~0.1).
#[test]
fn the_period_wraps_without_a_seam_at_every_face() {
    let ctx = common::context(None);
    // n = 16 cells per axis: the pairs across one face cover n (2D) or n² (3D) independent
    // cells of the first octave, enough for their mean to be compared with the inside's.
    let n = 16u32;
    let h = 0.25;
    let per = (n as f64 / h) as u32 + 2; // samples per axis: −h/2 .. n + h/2
    let (mut worst_face, mut worst_inside, mut worst_fine, mut fine_bound, mut worst_ratio) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for dims in 1..=3u32 {
        for (i, interp) in ALL.into_iter().enumerate() {
            let (lacunarity, gain) = if i % 2 == 0 { (2.0, 0.5) } else { (3.0, 0.6) };
            let noise = Noise { octaves: 4, seed: 40 + dims * 4 + i as u32, lacunarity, gain, ..Noise::new(dims, n, interp) };
            let size = [0, 1, 2].map(|a| if a < dims { per } else { 1 });
            for path in PATHS {
                let v = grid(&ctx, path, &noise, size, [-h / 2.0; 3], h);
                let at = |idx: [u32; 3]| v[(idx[0] + size[0] * (idx[1] + size[1] * idx[2])) as usize];
                let what = format!("{path:?} {dims}D {interp:?} L={lacunarity}");
                let (mut face, mut inside) = (0.0f64, 0.0f64);
                let (mut face_sum, mut face_count, mut inside_sum, mut inside_count) = (0.0f64, 0usize, 0.0f64, 0usize);
                for a in 0..dims as usize {
                    // Every line along axis a: the other two indices run over their whole range.
                    let (b, c) = ((a + 1) % 3, (a + 2) % 3);
                    for j in 0..size[b] {
                        for k in 0..size[c] {
                            let line: Vec<f32> = (0..per)
                                .map(|i| {
                                    let mut idx = [0; 3];
                                    idx[a] = i;
                                    idx[b] = j;
                                    idx[c] = k;
                                    at(idx)
                                })
                                .collect();
                            let last = per as usize - 1;
                            assert_eq!(line[0].to_bits(), line[last - 1].to_bits(), "{what}: N(-h/2) = N(n - h/2) on axis {a}");
                            assert_eq!(line[1].to_bits(), line[last].to_bits(), "{what}: N(n + h/2) = N(h/2) on axis {a}");
                            let step = (line[last] - line[last - 1]).abs() as f64;
                            face = face.max(step);
                            face_sum += step;
                            face_count += 1;
                            for w in line[1..last].windows(2) {
                                inside = inside.max((w[1] - w[0]).abs() as f64);
                                inside_sum += (w[1] - w[0]).abs() as f64;
                                inside_count += 1;
                            }
                        }
                    }
                }
                let (face_mean, inside_mean) = (face_sum / face_count as f64, inside_sum / inside_count as f64);
                // The pair across a face is one more ordinary pair of a periodic function, so
                // its steps follow the inside's distribution (the largest of one line's 33 pairs
                // may fall on it); a seam would move their mean by a lattice difference, ~0.18
                // against the inside's ~0.05.
                assert!(face <= 1.5 * inside, "{what}: largest step across the faces {face} against {inside} inside");
                if dims > 1 {
                    assert!(face_mean <= 1.5 * inside_mean, "{what}: mean step across the faces {face_mean} against {inside_mean} inside");
                    worst_ratio = worst_ratio.max(face_mean / inside_mean);
                }
                worst_face = worst_face.max(face);
                worst_inside = worst_inside.max(inside);

                // Fine straddles: the corner, then points on each face (the other axes at
                // ordinary positions).
                let eps = 1.0 / 4096.0;
                let bound = lipschitz(&noise) * eps * dims as f64 + 2e-6;
                fine_bound = fine_bound.max(bound);
                let nf = n as f64;
                let mut centres = vec![[nf; 3]];
                for a in 0..dims as usize {
                    for p in [[0.37, 2.61], [1.5, 3.05], [2.0, 0.0]] {
                        let mut c = [0.0; 3];
                        c[a] = nf;
                        c[(a + 1) % 3] = p[0];
                        c[(a + 2) % 3] = p[1];
                        centres.push(c);
                    }
                }
                let size2 = [0, 1, 2].map(|a| if a < dims { 2 } else { 1 });
                for c in centres {
                    let v = grid(&ctx, path, &noise, size2, c.map(|x| x - eps / 2.0), eps);
                    let at = |idx: [u32; 3]| v[(idx[0] + size2[0] * (idx[1] + size2[1] * idx[2])) as usize];
                    for a in 0..dims as usize {
                        for rest in 0..(1u32 << dims) {
                            let mut lo = [0, 1, 2].map(|b| (rest >> b) & 1);
                            lo[a] = 0;
                            let mut hi = lo;
                            hi[a] = 1;
                            let jump = (at(hi) - at(lo)).abs() as f64;
                            worst_fine = worst_fine.max(jump);
                            assert!(jump <= bound, "{what}: across {c:?} on axis {a}: {jump} > {bound}");
                        }
                    }
                }
            }
        }
    }
    eprintln!(
        "seams: h = 1/4: largest step across a face {worst_face:.4}, inside the period {worst_inside:.4}, \
         2D/3D mean across a face / mean inside at most {worst_ratio:.2}; \
         eps = 2^-12: largest step across a face {worst_fine:.3e} (bound {fine_bound:.3e})"
    );
    common::finish(ctx);
}

/// t = 1e7, 1e9, −1e7, −1e9 (each + a fraction) and t = −0.25: the noise equals the noise at
/// the remainder mod n (computed in integers) within 1e-5, on the CPU and both GPU paths, for
/// 1 to 3 dims and both lacunarity sets (measured: 6.6e-7 at worst, the f32 rounding of the
/// values).
#[test]
fn far_and_negative_coordinates_equal_the_noise_at_their_remainder() {
    let ctx = common::context(None);
    let mut worst = [0.0f64; 3];
    for (lacunarity, gain, n) in [(2.0, 0.5, 16i64), (3.0, 0.6, 13)] {
        for dims in 1..=3u32 {
            let interp = ALL[(dims as usize + n as usize) % 4];
            let noise = Noise { octaves: 6, seed: 7 * dims + n as u32, lacunarity, gain, ..Noise::new(dims, n as u32, interp) };
            let size = [[48, 1, 1], [8, 6, 1], [5, 4, 3]][dims as usize - 1];
            // (whole part, fraction) per case; −0.25 is (−1, 0.75).
            for (whole, frac) in [(10_000_000i64, 0.25), (1_000_000_000, 0.731), (-10_000_000, 0.5), (-1_000_000_000, 0.125), (-1, 0.75)] {
                let axes = [whole, -whole - 3, whole / 2 + 1];
                let far = axes.map(|w| w as f64 + frac);
                let near = axes.map(|w| w.rem_euclid(n) as f64 + frac);
                let reference = noise_on_cpu(&noise, size, near, 0.29).unwrap();
                for (p, path) in PATHS.into_iter().enumerate() {
                    let v = grid(&ctx, path, &noise, size, far, 0.29);
                    let d = max_diff(&v, &reference);
                    assert!(d < 1e-5, "{path:?} {dims}D L={lacunarity} at {whole} + {frac}: {d}");
                    worst[p] = worst[p].max(d);
                }
            }
        }
    }
    eprintln!("far/negative t against the remainder: max |diff| cpu {:.3e}, buffer {:.3e}, image {:.3e}", worst[0], worst[1], worst[2]);
    common::finish(ctx);
}

/// Octaves up to 16: on the CPU every count from 1 to 16 stays in [0, 1] and equals the direct
/// f64 sum Σ gainᵏ g(Lᵏ p + offₖ) / Σ gainᵏ (nothing reduced); on the GPU (buffer and image) 16
/// octaves match the CPU within 1e-6 with L = 2, gain = ½ and with L = 3, gain = 0.6, where
/// octave 15 runs 3¹⁵ ≈ 1.4e7 times faster than the first.
#[test]
fn sixteen_octaves_stay_in_0_1_are_the_direct_sum_and_match_on_the_gpu() {
    let ctx = common::context(None);
    let mut worst_direct = 0.0f64;
    let mut worst_gpu = 0.0f64;
    for (lacunarity, gain, period) in [(2.0, 0.5, 8), (3.0, 0.6, 13)] {
        for interp in ALL {
            for dims in 2..=3u32 {
                for octaves in 1..=16 {
                    let noise = Noise { octaves, seed: octaves * 13 + dims, lacunarity, gain, ..Noise::new(dims, period, interp) };
                    for s in 0..40 {
                        let p = [s as f64 * 0.377 - 3.1, s as f64 * 0.123 + 2.0, 5.5 - s as f64 * 0.219];
                        let (mut sum, mut total) = (0.0, 0.0);
                        for k in 0..octaves {
                            let off = noise.offset(k);
                            let f = lacunarity.powi(k as i32);
                            sum += gain.powi(k as i32) * noise.g([0, 1, 2].map(|a| p[a] * f + off[a]));
                            total += gain.powi(k as i32);
                        }
                        let v = noise.fractal(p);
                        assert!((0.0..=1.0).contains(&v), "{v}");
                        let d = (v - sum / total).abs();
                        worst_direct = worst_direct.max(d);
                        assert!(d < 1e-9, "{interp:?} {dims}D L={lacunarity} octaves {octaves}: {v} vs {}", sum / total);
                    }
                }
                let noise = Noise { octaves: 16, seed: 99 + dims, lacunarity, gain, ..Noise::new(dims, period, interp) };
                let size = if dims == 2 { [16, 16, 1] } else { [8, 8, 8] };
                let origin = [-2.3, 1e9 + 0.6, 7.7];
                let cpu = noise_on_cpu(&noise, size, origin, 0.173).unwrap();
                assert!(cpu.iter().all(|v| (0.0..=1.0).contains(v)));
                for path in [Path::Buffer, Path::Image] {
                    let v = grid(&ctx, path, &noise, size, origin, 0.173);
                    assert!(v.iter().all(|v| (0.0..=1.0).contains(v)), "{path:?}: values in [0, 1]");
                    let d = max_diff(&v, &cpu);
                    assert!(d < 1e-6, "{path:?} {interp:?} {dims}D L={lacunarity} 16 octaves: {d}");
                    worst_gpu = worst_gpu.max(d);
                }
            }
        }
    }
    eprintln!("16 octaves: max |fractal - direct sum| {worst_direct:.3e}; max |gpu - cpu| {worst_gpu:.3e}");
    common::finish(ctx);
}

/// In-place radix-2 FFT of a power-of-two length (forward, unnormalised).
fn fft(x: &mut [(f64, f64)]) {
    let n = x.len();
    assert!(n.is_power_of_two());
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            x.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let angle = -2.0 * std::f64::consts::PI / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (s, c) = (angle * k as f64).sin_cos();
                let (ar, ai) = x[start + k];
                let (br, bi) = x[start + k + len / 2];
                let (tr, ti) = (br * c - bi * s, br * s + bi * c);
                x[start + k] = (ar + tr, ai + ti);
                x[start + k + len / 2] = (ar - tr, ai - ti);
            }
        }
        len <<= 1;
    }
}

/// The variance of one period of `v` per harmonic m = 0..=N/2 (|m| and −|m| together; m = 0,
/// the mean, dropped): Parseval, so the entries sum to the variance.
fn spectrum(v: &[f64]) -> Vec<f64> {
    let n = v.len();
    let mut x: Vec<(f64, f64)> = v.iter().map(|&r| (r, 0.0)).collect();
    fft(&mut x);
    let e = |m: usize| (x[m].0 * x[m].0 + x[m].1 * x[m].1) / (n as f64 * n as f64);
    (0..=n / 2).map(|m| if m == 0 { 0.0 } else if m == n / 2 { e(m) } else { 2.0 * e(m) }).collect()
}

/// Octaves above the samples' Nyquist limit alias. Measured on one period (n = 16) of 1D noise
/// with 16 octaves, L = 2, gain ½, sampled at spacing s = 1/16 lattice unit (a 256-texel
/// texture of period 16, the example scene), against a dense evaluation 64× finer
/// (16,384 points, whose spectrum over the exact period has no leakage):
///
/// Octave k is a lattice of spacing L⁻ᵏ: its band reaches Lᵏ/2 cycles per unit, above the
/// samples' Nyquist limit 1/(2s) = 8 once Lᵏ > 1/s, i.e. for k ≥ 5 here. Those octaves carry
/// little of the variance (gain²ᵏ falls by 4 per octave: measured 9.1e-4 to 9.3e-4 of it), but
/// it is not zero, and sampling cannot represent it: the part of their energy above 8 cycles
/// per unit (66-73% of it) folds back (aliases) into frequencies the samples can hold, spread
/// over the whole band down to the lowest (the lowest quarter of the band gets 0.33-0.42 of
/// their sampled variance, 4-5× what they really have there), where it cannot be told from the
/// pattern and reads as grain that crawls as the footprint moves. Value noise is not
/// band-limited, so the lower octaves leak some energy above Nyquist too (the interpolation's
/// sidelobes: 1.7e-4 to 2.7e-4 of the variance), but dropping the sub-sample octaves removes
/// most of the aliased energy (6.1e-4 to 6.8e-4 of 8.1e-4 to 9.8e-4) while giving up only their
/// below-Nyquist share (2.5e-4 to 3.1e-4). So fading each octave out as its band crosses the
/// Nyquist limit of the pixel footprint (rather than summing every octave at every distance)
/// is the better choice for rendering; the renderer's solid-texture shader does that fading,
/// and this test measures why.
#[test]
fn octaves_above_the_nyquist_limit_alias_a_small_nonzero_variance() {
    let period = 16u32;
    let per_unit = 16usize; // samples per lattice unit: s = 1/16
    let dense = 64usize;
    let samples = period as usize * per_unit; // 256
    let points = samples * dense; // 16,384
    let nyquist_harmonic = samples / 2; // 8 cycles/unit over a period of 16 units
    for interp in ALL {
        let noise = Noise { octaves: 16, seed: 1, ..Noise::new(1, period, interp) };
        // The first octave whose lattice outruns the samples: Lᵏ > 1/s.
        let first_high = (0..16).find(|&k| noise.lacunarity.powi(k) > per_unit as f64).unwrap() as u32;
        assert_eq!(first_high, 5);
        let total: f64 = (0..16).map(|k| noise.gain.powi(k)).sum();
        let (mut low, mut high, mut full) = (vec![0.0; points], vec![0.0; points], vec![0.0; points]);
        for i in 0..points {
            let t = i as f64 / (per_unit * dense) as f64;
            for k in 0..16u32 {
                let off = noise.offset(k);
                let c = noise.gain.powi(k as i32) / total * noise.g([t * noise.lacunarity.powi(k as i32) + off[0], 0.0, 0.0]);
                if k < first_high { low[i] += c } else { high[i] += c }
            }
            full[i] = low[i] + high[i];
            assert!((full[i] - noise.fractal([t, 0.0, 0.0])).abs() < 1e-12);
        }
        let (sl, sh, sf) = (spectrum(&low), spectrum(&high), spectrum(&full));
        let sum = |s: &[f64], r: std::ops::Range<usize>| s[r].iter().sum::<f64>();
        let var_full: f64 = sf.iter().sum();
        let var_high: f64 = sh.iter().sum();
        let above = |s: &[f64]| sum(s, nyquist_harmonic + 1..s.len());
        // What the samples hold: every dense-th point.
        let sampled_high: Vec<f64> = high.iter().step_by(dense).copied().collect();
        let ssh = spectrum(&sampled_high);
        let quarter = 1..nyquist_harmonic / 4 + 1;
        let (folded_low_band, true_low_band) = (sum(&ssh, quarter.clone()) / var_full, sum(&sh, quarter) / var_full);
        let flat = sum(&ssh, 1..nyquist_harmonic / 4 + 1) / ssh.iter().sum::<f64>();
        let share_high = var_high / var_full;
        let aliased_full = above(&sf) / var_full;
        let aliased_high = above(&sh) / var_full;
        let aliased_low = above(&sl) / var_full;
        let high_above = above(&sh) / var_high;
        let given_up = sum(&sh, 1..nyquist_harmonic + 1) / var_full;
        eprintln!(
            "{interp:?}: octaves >= {first_high} hold {share_high:.2e} of the variance, {high_above:.0}% of it above Nyquist; \
             aliased energy / variance: all octaves {aliased_full:.2e}, sub-sample octaves {aliased_high:.2e}, the rest {aliased_low:.2e}; \
             fading gives up {given_up:.2e}; sub-sample octaves in the lowest quarter band: true {true_low_band:.2e}, sampled {folded_low_band:.2e} \
             ({flat:.2} of their sampled variance)",
            high_above = high_above * 100.0
        );
        assert!(share_high > 1e-5 && share_high < 1e-2, "{interp:?}: sub-sample octaves hold {share_high} of the variance");
        assert!(aliased_high > 1e-5 && aliased_high < 1e-2, "{interp:?}: aliased {aliased_high}");
        assert!(high_above > 0.3, "{interp:?}: most of the sub-sample octaves' energy is above Nyquist ({high_above})");
        // Folding: sampled, the sub-sample octaves put far more energy into the lowest quarter
        // of the band than they have there.
        assert!(folded_low_band > 1.5 * true_low_band, "{interp:?}: {folded_low_band} vs {true_low_band}");
        // ... spread about evenly: a flat spectrum puts 1/4 of the variance there.
        assert!((0.1..0.5).contains(&flat), "{interp:?}: {flat} of the sampled sub-sample variance in the lowest quarter");
        // Fading them out removes more aliased energy than it gives up of real content.
        assert!(aliased_low < aliased_full, "{interp:?}: {aliased_low} vs {aliased_full}");
        assert!(given_up < aliased_high, "{interp:?}: gives up {given_up}, removes {aliased_high}");
    }
}
