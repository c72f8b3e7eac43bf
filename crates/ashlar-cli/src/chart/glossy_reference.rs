//! The glossy series' independent reference: the environment convolved with the GGX lobe the
//! README states, by brute force in f64 over the equirectangular source's own texels, never
//! through ashlar's cube conversion or its importance sampling.
//!
//! For a direction n (= V = R, the split-sum assumption the prefilter makes), the value is
//! Σ L(l) D(h) (n·l)⁺ dω / Σ D(h) (n·l)⁺ dω over every texel l, h = normalize(n + l), D the
//! GGX distribution of α: what 64 or 6400 importance samples estimate. Summing 524k texels
//! for each of some 10k pixels is slow, so texels are summed in 8×8 blocks (each block's
//! radiance integral at its centre's weight) except where the weight changes across a block:
//! near the lobe's peak, where a block is not small against the lobe, and at the horizon.
//! [`Sky::convolve_exact`] sums every texel; the chart reports how far the two differ.

use glam::DVec3;

use ashlar::model::cubemap::{equirect_direction, RgbaF32};

/// Texels per block side.
const BLOCK: usize = 8;

/// One texel or block: its direction, solid angle and ∫L dω, and the direction its light
/// comes from (the luminance-weighted centroid: a sun inside a block is weighted where it is).
#[derive(Clone, Copy)]
struct Cell {
    dir: DVec3,
    omega: f64,
    light: DVec3,
    light_dir: DVec3,
}

/// An equirectangular image in linear light as cells on the sphere.
pub(super) struct Sky {
    w: usize,
    h: usize,
    texels: Vec<Cell>,
    blocks: Vec<Cell>,
    /// The angular height of a block, radians (its width is no more).
    block_angle: f64,
}

impl Sky {
    /// From linear RGB rows, top first, scaled by `scale` (the exposure).
    pub(super) fn new(w: usize, h: usize, rgb: &[[f32; 3]], scale: f64) -> Self {
        let mut texels = Vec::with_capacity(w * h);
        for y in 0..h {
            // The exact solid angle of a row's texels: 2π/w × (sin top − sin bottom).
            let lat = |v: f64| (0.5 - v) * std::f64::consts::PI;
            let band = lat(y as f64 / h as f64).sin() - lat((y + 1) as f64 / h as f64).sin();
            let omega = std::f64::consts::TAU / w as f64 * band;
            for x in 0..w {
                let dir = equirect_direction((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64);
                let c = rgb[y * w + x];
                let light = DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64) * scale * omega;
                texels.push(Cell { dir, omega, light, light_dir: dir });
            }
        }
        let (bw, bh) = (w.div_ceil(BLOCK), h.div_ceil(BLOCK));
        let mut blocks = Vec::with_capacity(bw * bh);
        for by in 0..bh {
            for bx in 0..bw {
                let mut b = Cell { dir: DVec3::ZERO, omega: 0.0, light: DVec3::ZERO, light_dir: DVec3::ZERO };
                for y in by * BLOCK..((by + 1) * BLOCK).min(h) {
                    for x in bx * BLOCK..((bx + 1) * BLOCK).min(w) {
                        let t = texels[y * w + x];
                        b.dir += t.dir * t.omega;
                        b.omega += t.omega;
                        b.light += t.light;
                        b.light_dir += t.dir * t.light.dot(DVec3::new(0.2126, 0.7152, 0.0722));
                    }
                }
                b.dir = b.dir.normalize_or(DVec3::Y);
                b.light_dir = b.light_dir.normalize_or(b.dir);
                blocks.push(b);
            }
        }
        Self { w, h, texels, blocks, block_angle: std::f64::consts::PI * BLOCK as f64 / h as f64 }
    }

    /// From an RGBA f32 image (linear), scaled by `scale`.
    pub(super) fn from_rgba(image: &RgbaF32, scale: f64) -> Self {
        let rgb: Vec<[f32; 3]> = image.texels.chunks_exact(4).map(|t| [t[0], t[1], t[2]]).collect();
        Self::new(image.width as usize, image.height as usize, &rgb, scale)
    }

    /// The convolution at `n` for GGX `alpha`, blocks refined where the weight varies.
    pub(super) fn convolve(&self, n: DVec3, alpha: f64) -> DVec3 {
        let a2 = alpha * alpha;
        // The lobe's angular scale in l (about twice the half-vector's, which is ~α).
        let lobe = 2.0 * alpha.atan();
        let (bw, bh) = (self.w.div_ceil(BLOCK), self.h.div_ceil(BLOCK));
        let (mut acc, mut total) = (DVec3::ZERO, 0.0);
        for by in 0..bh {
            for bx in 0..bw {
                let b = self.blocks[by * bw + bx];
                let c = n.dot(b.dir);
                let theta = c.clamp(-1.0, 1.0).acos();
                // Past about a quarter of θ the GGX tail (∝ 1/θ⁴) changes by e; at the
                // horizon n·l bends. The midpoint rule's relative error grows as the square of
                // (block / scale), so blocks at most a third of the scale are kept whole.
                let scale = lobe.max(theta / 4.0);
                let refine = self.block_angle > scale / 3.0 || c.abs() < self.block_angle;
                if !refine {
                    acc += b.light * weight(n, b.light_dir, a2);
                    total += weight(n, b.dir, a2) * b.omega;
                    continue;
                }
                for y in by * BLOCK..((by + 1) * BLOCK).min(self.h) {
                    for x in bx * BLOCK..((bx + 1) * BLOCK).min(self.w) {
                        let t = self.texels[y * self.w + x];
                        let wgt = weight(n, t.dir, a2) * t.omega;
                        acc += t.light / t.omega * wgt;
                        total += wgt;
                    }
                }
            }
        }
        if total > 0.0 { acc / total } else { DVec3::ZERO }
    }

    /// The convolution at `n` summed over every texel: what [`Sky::convolve`] approximates.
    pub(super) fn convolve_exact(&self, n: DVec3, alpha: f64) -> DVec3 {
        let a2 = alpha * alpha;
        let (mut acc, mut total) = (DVec3::ZERO, 0.0);
        for t in &self.texels {
            let wgt = weight(n, t.dir, a2) * t.omega;
            acc += t.light / t.omega * wgt;
            total += wgt;
        }
        if total > 0.0 { acc / total } else { DVec3::ZERO }
    }
}

/// D(h)·(n·l)⁺ without D's constant α²/π, which the normalisation cancels.
fn weight(n: DVec3, l: DVec3, a2: f64) -> f64 {
    let ndl = n.dot(l);
    if ndl <= 0.0 {
        return 0.0;
    }
    let c = n.dot((n + l).normalize());
    let d = c * c * (a2 - 1.0) + 1.0;
    ndl / (d * d)
}

/// A generated sky with a small bright sun: a blue gradient above a dim ground, and a disc
/// of 1.25° radius at 30° elevation, 200 times the zenith's radiance. The hardest case for a
/// prefilter: nearly all of a sharp lobe's light can come from a few texels.
pub(super) fn sun_sky(w: u32, h: u32) -> RgbaF32 {
    let sun = equirect_direction(0.38, 0.5 - 30.0 / 180.0);
    let radius = 1.25f64.to_radians().cos();
    let mut texels = Vec::with_capacity((w * h * 4) as usize);
    for y in 0..h {
        for x in 0..w {
            let d = equirect_direction((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64);
            let c = if d.dot(sun) > radius {
                DVec3::new(1.0, 0.95, 0.85) * 100.0
            } else if d.y < 0.0 {
                DVec3::new(0.09, 0.08, 0.06)
            } else {
                let t = d.y.sqrt();
                DVec3::new(0.8, 0.85, 0.95) * (1.0 - t) + DVec3::new(0.2, 0.35, 0.8) * t
            };
            texels.extend([c.x as f32, c.y as f32, c.z as f32, 1.0]);
        }
    }
    RgbaF32 { width: w, height: h, texels }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_uniform_sky_convolves_to_itself_at_every_alpha() {
        let sky = Sky::new(64, 32, &vec![[0.5, 0.25, 1.0]; 64 * 32], 2.0);
        for alpha in [0.02, 0.3, 1.0] {
            for n in [DVec3::X, DVec3::new(0.3, 0.9, -0.2).normalize(), DVec3::NEG_Y] {
                let v = sky.convolve(n, alpha);
                assert!((v - DVec3::new(1.0, 0.5, 2.0)).abs().max_element() < 1e-9, "α {alpha} at {n}: {v}");
            }
        }
    }

    #[test]
    fn the_blocked_sum_agrees_with_every_texel_summed() {
        let sky = Sky::from_rgba(&sun_sky(256, 128), 1.0);
        for alpha in [0.045, 0.3, 0.82] {
            for n in [DVec3::new(0.2, 0.5, -0.8).normalize(), DVec3::new(-0.7, 0.1, 0.7).normalize(), DVec3::new(0.0, -0.9, 0.4).normalize()] {
                let (a, b) = (sky.convolve(n, alpha), sky.convolve_exact(n, alpha));
                let rel = ((a - b).abs() / (b + 0.002)).max_element();
                assert!(rel < 0.005, "α {alpha} at {n}: blocked {a}, exact {b}");
            }
        }
    }

    #[test]
    fn a_narrow_lobe_on_the_sun_sees_the_sun_and_a_wide_one_sees_the_sky_too() {
        let sky = Sky::from_rgba(&sun_sky(512, 256), 1.0);
        let sun = equirect_direction(0.38, 0.5 - 30.0 / 180.0);
        let (narrow, wide) = (sky.convolve(sun, 0.01).x, sky.convolve(sun, 0.8).x);
        assert!(narrow > 50.0 && wide < 5.0, "narrow {narrow}, wide {wide}");
    }
}
