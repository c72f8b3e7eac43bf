//! The seed's "Procedural Noise": value noise on a periodic lattice and its fractal sum, in
//! f64 on the CPU. This is the reference the GPU's noise (a later part of the same issue) is
//! measured against.
//!
//! - Lattice point i holds rand(i), an integer hash of the index and the seed ([`hash`]), so
//!   the GPU can compute the same bits with `uint` arithmetic. A sine hash cannot promise that.
//! - g interpolates between the lattice points of one period [0, n) and wraps:
//!   g(t) = f(t mod n), so f(0) = f(n) by construction.
//! - The fractal sum is N(t) = Σₖ gainᵏ · g(lacunarityᵏ · t + offsetₖ) over `octaves` terms,
//!   divided by Σₖ gainᵏ so that it stays in [0, 1]. offset₀ = 0, so one octave is exactly g.
//!
//! Far from the origin a coordinate is reduced modulo the period in f64 before anything else,
//! so t = 1e9 + x gives the noise at (1e9 mod n) + x. With an integer lacunarity this is exact:
//! λᵏ·(t mod n) ≡ λᵏ·t (mod n).

/// How g blends the two lattice values around t, by the fraction f in [0, 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interp {
    /// The seed's: f.
    Linear,
    /// (1 − cos πf) / 2.
    Cosine,
    /// Cubic Hermite, 3f² − 2f³.
    Smoothstep,
    /// Perlin's quintic, 6f⁵ − 15f⁴ + 10f³ (zero first and second derivatives at the points).
    Quintic,
}

impl Interp {
    /// The blend weight of the upper lattice point at fraction `f`.
    pub fn weight(self, f: f64) -> f64 {
        match self {
            Self::Linear => f,
            Self::Cosine => (1.0 - (std::f64::consts::PI * f).cos()) * 0.5,
            Self::Smoothstep => f * f * (3.0 - 2.0 * f),
            Self::Quintic => f * f * f * (f * (f * 6.0 - 15.0) + 10.0),
        }
    }
}

impl Interp {
    /// The index the shaders switch on: 0 linear, 1 cosine, 2 smoothstep, 3 quintic.
    pub fn code(self) -> u32 {
        match self {
            Self::Linear => 0,
            Self::Cosine => 1,
            Self::Smoothstep => 2,
            Self::Quintic => 3,
        }
    }
}

impl std::str::FromStr for Interp {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "linear" => Ok(Self::Linear),
            "cosine" => Ok(Self::Cosine),
            "smoothstep" => Ok(Self::Smoothstep),
            "quintic" => Ok(Self::Quintic),
            _ => Err(format!("unknown interpolation `{s}`; expected linear, cosine, smoothstep or quintic")),
        }
    }
}

/// The most octaves a fractal sum may have.
pub const MAX_OCTAVES: u32 = 32;

/// The longest period: lattice index × lacunarity products stay within 32 bits on the GPU
/// (65,536² = 2³²), and offsets stay exact in f32.
pub const MAX_PERIOD: u32 = 65_536;

/// A fractal value noise: its lattice, interpolation and sum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Noise {
    /// 1, 2 or 3: how many coordinates of a position it reads.
    pub dims: u32,
    /// The lattice period n, in lattice units (points per period).
    pub period: u32,
    /// Terms of the fractal sum, 1..=32.
    pub octaves: u32,
    /// How g interpolates.
    pub interp: Interp,
    /// Seeds rand(i) and the octave offsets.
    pub seed: u32,
    /// Frequency ratio between octaves (default 2).
    pub lacunarity: f64,
    /// Amplitude ratio between octaves (default ½).
    pub gain: f64,
}

impl Noise {
    /// `dims`-dimensional noise of period `period`, one octave, `interp`, seed 0, lacunarity 2,
    /// gain ½.
    pub fn new(dims: u32, period: u32, interp: Interp) -> Self {
        Self { dims, period, octaves: 1, interp, seed: 0, lacunarity: 2.0, gain: 0.5 }
    }

    /// Why these parameters cannot make noise, naming the parameter.
    pub fn check(&self) -> Result<(), String> {
        if !(1..=3).contains(&self.dims) {
            return Err(format!("`dims` must be 1, 2 or 3, got {}", self.dims));
        }
        if self.period == 0 || self.period > MAX_PERIOD {
            return Err(format!("`period` must be 1..={MAX_PERIOD}, got {}", self.period));
        }
        if !(1..=MAX_OCTAVES).contains(&self.octaves) {
            return Err(format!("`octaves` must be 1..={MAX_OCTAVES}, got {}", self.octaves));
        }
        if !(self.lacunarity.is_finite() && self.lacunarity > 0.0) {
            return Err(format!("`lacunarity` must be a finite number above 0, got {}", self.lacunarity));
        }
        if !(self.gain.is_finite() && self.gain > 0.0) {
            return Err(format!("`gain` must be a finite number above 0, got {}", self.gain));
        }
        // An integer lacunarity reduces positions into one period first, so the largest
        // coordinate any octave sees is about period × lacunarity^(octaves − 1).
        self.check_reach(self.period as f64)
    }

    /// Checks that positions up to `reach` from the origin stay finite through every octave:
    /// reach × lacunarity^(octaves − 1) (× 2 for the octave offsets) must be a finite f64,
    /// else the last octave's coordinate overflows and the sum is NaN. The sum of amplitudes
    /// (gainᵏ) must be finite too.
    pub fn check_reach(&self, reach: f64) -> Result<(), String> {
        let last = self.octaves.saturating_sub(1) as i32;
        let reach = if self.lacunarity.fract() == 0.0 { reach.min(self.period as f64) } else { reach };
        let top = (reach.abs().max(self.period as f64) + self.period as f64) * 2.0 * self.lacunarity.max(1.0).powi(last);
        if !top.is_finite() {
            return Err(format!(
                "`lacunarity` {:e} over {} octaves takes coordinates up to {:e} × {:e}^{last}, past f64's range (the noise would be NaN); use a smaller lacunarity or fewer octaves",
                self.lacunarity, self.octaves, reach.abs().max(self.period as f64), self.lacunarity
            ));
        }
        let amplitudes: f64 = (0..self.octaves as i32).map(|k| self.gain.powi(k)).sum();
        if !amplitudes.is_finite() {
            return Err(format!("`gain` {:e} over {} octaves sums to more than f64 holds; use a smaller gain or fewer octaves", self.gain, self.octaves));
        }
        Ok(())
    }

    /// rand(i) at lattice point `i` (each coordinate already reduced into 0..period).
    pub fn lattice(&self, i: [u32; 3]) -> f64 {
        rand(hash(i[0], i[1], i[2], self.seed))
    }

    /// g at `p`: the interpolated lattice, periodic with the period in each of the first
    /// `dims` coordinates (the others are ignored).
    pub fn g(&self, p: [f64; 3]) -> f64 {
        let n = self.period as f64;
        let d = self.dims as usize;
        let mut base = [0u32; 3];
        let mut w = [0.0f64; 3];
        for a in 0..d {
            // Reduce first: the fraction of 1e9 + x survives in f64, not in f32. A tiny negative
            // coordinate reduces to n itself by rounding (rem_euclid's documented edge), which
            // is the lattice point 0 again, not cell n − 1 at fraction 0: a seam of
            // |rand(n − 1) − rand(0)| at the origin otherwise (found by a flat solid texture).
            let t = p[a].rem_euclid(n);
            let t = if t >= n { 0.0 } else { t };
            let i = t.floor();
            base[a] = (i as u32).min(self.period - 1);
            w[a] = self.interp.weight(t - i);
        }
        let mut sum = 0.0;
        for corner in 0..(1u32 << d) {
            let mut weight = 1.0;
            let mut at = [0u32; 3];
            for a in 0..d {
                let up = corner >> a & 1 == 1;
                at[a] = if up { (base[a] + 1) % self.period } else { base[a] };
                weight *= if up { w[a] } else { 1.0 - w[a] };
            }
            sum += weight * self.lattice(at);
        }
        sum
    }

    /// The offset octave `k` adds to its coordinates: 0 for the first, else a hash of the seed
    /// and k: a whole number of lattice steps below the period plus 1/256ths of a step, so it
    /// is exact in f32 (periods up to 65,536) and the GPU can add it bit for bit.
    pub fn offset(&self, k: u32) -> [f64; 3] {
        if k == 0 {
            return [0.0; 3];
        }
        [0u32, 1, 2].map(|a| {
            let h = hash(k, a, 0x6f63_7461, self.seed ^ 0x9e37_79b9);
            (h % self.period) as f64 + (h >> 24) as f64 / 256.0
        })
    }

    /// N at `p`: the fractal sum, normalised to [0, 1].
    pub fn fractal(&self, p: [f64; 3]) -> f64 {
        let n = self.period as f64;
        // With an integer lacunarity every octave's period divides n's multiples exactly, so
        // reducing p first changes nothing but precision.
        let integral = self.lacunarity.fract() == 0.0;
        let p = if integral { p.map(|x| x.rem_euclid(n)) } else { p };
        let (mut sum, mut total, mut amplitude, mut frequency) = (0.0, 0.0, 1.0, 1.0);
        for k in 0..self.octaves {
            let off = self.offset(k);
            let q = [0, 1, 2].map(|a| {
                let x = p[a] * frequency + off[a];
                if integral { x.rem_euclid(n) } else { x }
            });
            sum += amplitude * self.g(q);
            total += amplitude;
            amplitude *= self.gain;
            frequency *= self.lacunarity;
        }
        sum / total
    }
}

/// A 32-bit hash of a lattice point and a seed: Jarzynski and Olano's `pcg3d` ("Hash Functions
/// for GPU Rendering", JCGT 2020) on (x, y, z ^ seed·φ), its x component. Integer multiplies,
/// adds, shifts and xors only, all mod 2³², so GLSL's `uint` arithmetic gives the same bits.
pub fn hash(x: u32, y: u32, z: u32, seed: u32) -> u32 {
    let mut v = [x, y, z ^ seed.wrapping_mul(0x9e37_79b9)];
    for c in &mut v {
        *c = c.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
    }
    v[0] = v[0].wrapping_add(v[1].wrapping_mul(v[2]));
    v[1] = v[1].wrapping_add(v[2].wrapping_mul(v[0]));
    v[2] = v[2].wrapping_add(v[0].wrapping_mul(v[1]));
    for c in &mut v {
        *c ^= *c >> 16;
    }
    v[0] = v[0].wrapping_add(v[1].wrapping_mul(v[2]));
    v[1] = v[1].wrapping_add(v[2].wrapping_mul(v[0]));
    v[0].wrapping_add(v[0].wrapping_mul(v[1]))
}

/// The top 24 bits of `h` as a value in [0, 1): exact in f32 as in f64.
pub fn rand(h: u32) -> f64 {
    (h >> 8) as f64 / (1u32 << 24) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: [Interp; 4] = [Interp::Linear, Interp::Cosine, Interp::Smoothstep, Interp::Quintic];

    #[test]
    fn a_tiny_negative_coordinate_is_the_origin_not_a_seam() {
        for dims in 1..=3 {
            let noise = Noise { seed: 3, ..Noise::new(dims, 16, Interp::Linear) };
            let o = noise.g([0.0; 3]);
            for eps in [1e-17, 1e-12, 3e-8] {
                let near = noise.g([-eps; 3]);
                assert!((near - o).abs() < 1e-6, "{dims}D at -{eps}: {near} against {o}");
            }
        }
    }

    #[test]
    fn g_is_rand_at_lattice_points_periodic_and_continuous() {
        for interp in ALL {
            for dims in 1..=3 {
                let noise = Noise { seed: 7, ..Noise::new(dims, 8, interp) };
                let at = |i: u32| if dims == 1 { [i, 0, 0] } else { [i, (i * 3) % 8, (i * 5) % 8] };
                for i in 0..8 {
                    let l = at(i);
                    let p = [0, 1, 2].map(|a| if a < dims as usize { l[a] as f64 } else { 0.0 });
                    let want = noise.lattice([0, 1, 2].map(|a| if a < dims as usize { l[a] } else { 0 }));
                    assert_eq!(noise.g(p), want, "{interp:?} {dims}D at {l:?}");
                }
                let mut worst = 0.0f64;
                for s in 0..2000 {
                    let t = s as f64 * 0.0123 - 5.0;
                    let p = [t, t * 0.7 + 1.3, t * 1.9 - 0.4];
                    let shifted = [0, 1, 2].map(|a| p[a] + if a < dims as usize { 8.0 * (a as f64 + 1.0) } else { 0.0 });
                    assert!((noise.g(p) - noise.g(shifted)).abs() < 1e-12, "{interp:?} {dims}D: g(t + n) = g(t)");
                    let eps = p.map(|x| x + 1e-4);
                    worst = worst.max((noise.g(eps) - noise.g(p)).abs());
                }
                // A lattice step of 1 changes g by at most 1, so 1e-4 moves it at most ~1e-4
                // times the steepest weight's slope (π/2 for cosine, 1.875 for quintic) per axis.
                assert!(worst < 1e-4 * 1.875 * dims as f64 + 1e-12, "{interp:?} {dims}D: jump {worst}");
            }
        }
    }

    #[test]
    fn the_fractal_sum_is_the_stated_definition_and_stays_in_0_1() {
        let noise = Noise { octaves: 5, seed: 3, lacunarity: 2.0, gain: 0.5, ..Noise::new(2, 16, Interp::Smoothstep) };
        for s in 0..500 {
            let p = [s as f64 * 0.377, s as f64 * 0.123 + 2.0, 0.0];
            // Direct: Σ gainᵏ g(λᵏ p + offₖ) / Σ gainᵏ, with nothing reduced.
            let (mut sum, mut total) = (0.0, 0.0);
            for k in 0..5 {
                let off = noise.offset(k);
                let a = 0.5f64.powi(k as i32);
                sum += a * noise.g([p[0] * 2f64.powi(k as i32) + off[0], p[1] * 2f64.powi(k as i32) + off[1], 0.0]);
                total += a;
            }
            let n = noise.fractal(p);
            assert!((n - sum / total).abs() < 1e-12, "{n} vs {}", sum / total);
            assert!((0.0..=1.0).contains(&n));
        }
        assert_eq!(noise.offset(0), [0.0; 3]);
        let one = Noise { octaves: 1, ..noise };
        assert_eq!(one.fractal([3.3, 4.4, 0.0]), one.g([3.3, 4.4, 0.0]), "one octave is g");
    }

    #[test]
    fn far_coordinates_give_the_noise_of_their_remainder() {
        let noise = Noise { octaves: 8, seed: 11, ..Noise::new(3, 16, Interp::Quintic) };
        // The remainders by integer arithmetic, independently of the f64 reduction.
        for far in [10_000_000i64, 1_000_000_000, -1_000_000_000, 123_456_789] {
            for x in [0.0, 0.25, 0.731, 5.5] {
                let axes = [far, far / 2 + 3, -far];
                let p = axes.map(|a| a as f64 + x);
                let near = axes.map(|a| a.rem_euclid(16) as f64 + x);
                assert!((noise.fractal(p) - noise.fractal(near)).abs() < 1e-5, "at {far} + {x}");
            }
        }
    }

    #[test]
    fn bad_parameters_are_named() {
        let ok = Noise::new(2, 8, Interp::Linear);
        assert!(Noise { period: 0, ..ok }.check().unwrap_err().contains("period"));
        assert!(Noise { octaves: 0, ..ok }.check().unwrap_err().contains("octaves"));
        assert!(Noise { octaves: 33, ..ok }.check().unwrap_err().contains("octaves"));
        assert!(Noise { dims: 4, ..ok }.check().unwrap_err().contains("dims"));
        assert!(ok.check().is_ok());
        // The hash spreads neighbours: 1000 consecutive lattice points, no repeated value.
        let mut v: Vec<u32> = (0..1000).map(|i| hash(i, 0, 0, 1)).collect();
        v.sort_unstable();
        v.dedup();
        assert_eq!(v.len(), 1000);
    }
}
