//! The seed's "Solid (3d) Textures": a colour at every point of space, looked up at the
//! object-space position, so the pattern follows the object under its transform and shows
//! inside it wherever the surface cuts it (no UVs, no seams).
//!
//! Three patterns, each a scalar v in [0, 1] that blends the two `colors`:
//! - **wood**, the seed's: rings around the object's Y axis in each horizontal cross-section,
//!   ring = ring_scale · √(x² + z²) + turbulence · N(q), v = ½ − ½ cos 2π·ring;
//! - **marble**: v = ½ + ½ sin 2π(ring_scale · x + turbulence · N(q));
//! - **noise**: v = N(q), the fractal noise itself.
//!
//! q is the position in *pattern space*: the object's bounds centred on the origin and scaled
//! so that the longest half-extent is 1 (so one description suits any mesh's size), and N reads
//! q · `noise_scale` lattice units. Storing v rather than a colour keeps a baked volume at one
//! byte a voxel, and filtering v then blending is exactly filtering the colours (the blend is
//! affine in v).
//!
//! **Band limiting.** A pattern term much finer than the pixel (or voxel) footprint aliases:
//! one sample of it has its full variance where the pixel's average has almost none, and its
//! energy folds into false coarse patterns (moiré, shimmer in motion). Averaged over a
//! footprint of s cells, a term keeps about 1/s of its amplitude, so the sample's error exceeds
//! the error of showing the mean once s passes about √2. Each term therefore fades to its mean
//! as the footprint grows from one of its cells to two: noise octave k (s_k = footprint ·
//! noise_scale · Lᵏ cells) by w = clamp(2 − s_k, 0, 1), and the rings likewise by their own
//! frequency. The renderer passes the pixel footprint (the square root of the area of the
//! screen-derivative parallelogram of q, so a grazing footprint is not taken by its long side
//! alone), the bake the voxel spacing; the f64 reference here takes the footprint as an
//! argument, and 0 means no fading. `tests/stability_solid.rs` measures the choice.
//!
//! Stored: `storage = "3d"` bakes v into a `VK_IMAGE_TYPE_3D` image over the bounds; a raw
//! file holds one (r8: v; rgba8: colours, sRGB-encoded). See `render::solid`.

use std::path::PathBuf;
use std::sync::Arc;

use super::noise::{Interp, Noise};

/// Which function of space the texture is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolidPattern {
    /// Rings around the object's Y axis, perturbed by noise.
    Wood,
    /// Bands along X, perturbed by noise.
    Marble,
    /// The fractal noise.
    Noise,
}

impl SolidPattern {
    /// The index the shaders switch on (material.glsl `solid_mode.x`).
    pub fn index(self) -> u32 {
        match self {
            Self::Wood => 0,
            Self::Marble => 1,
            Self::Noise => 2,
        }
    }
}

impl std::str::FromStr for SolidPattern {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "wood" => Ok(Self::Wood),
            "marble" => Ok(Self::Marble),
            "noise" => Ok(Self::Noise),
            _ => Err(format!("unknown solid `pattern` `{s}`; expected wood, marble or noise")),
        }
    }
}

/// The texel format of a raw volume file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VolumeFormat {
    /// One byte a voxel: v, blended by the colours.
    R8,
    /// Four bytes a voxel: sRGB-encoded colour and alpha.
    Rgba8,
}

impl VolumeFormat {
    /// Bytes per voxel.
    pub fn bytes(self) -> u64 {
        match self {
            Self::R8 => 1,
            Self::Rgba8 => 4,
        }
    }
}

/// Where the texture's values come from when drawn.
#[derive(Clone, Debug, PartialEq)]
pub enum SolidStorage {
    /// Evaluated per fragment: no image at all.
    Procedural,
    /// Voxelised on the GPU into a 3D image whose longest axis has `resolution` voxels (the others
    /// in proportion to the bounds, 1 along a flat axis), with a full mip chain.
    Voxels {
        /// Voxels along the longest axis, 32..=512.
        resolution: u32,
    },
    /// A raw volume file, x fastest, then y, then z, spanning the object's bounds.
    Raw {
        /// The file (for names and messages).
        path: PathBuf,
        /// Voxels along x, y and z.
        size: [u32; 3],
        /// Its texel format.
        format: VolumeFormat,
        /// Its bytes, `size` product × the format's bytes.
        bytes: Arc<Vec<u8>>,
    },
}

/// A solid texture: the pattern, its colours and noise, and how it is stored.
#[derive(Clone, Debug, PartialEq)]
pub struct SolidTexture {
    /// Wood, marble or noise.
    pub pattern: SolidPattern,
    /// The colours at v = 0 and v = 1, linear RGB.
    pub colors: [[f32; 3]; 2],
    /// How far the noise moves the rings or bands, in ring (band) periods.
    pub turbulence: f32,
    /// Rings (bands) per pattern unit: the longest half-extent of the bounds is 1.
    pub ring_scale: f32,
    /// The fractal noise: 3D, its period, octaves, interpolation, seed, lacunarity and gain.
    pub noise: Noise,
    /// Noise lattice units per pattern unit.
    pub noise_scale: f32,
    /// Procedural, baked or raw.
    pub storage: SolidStorage,
    /// Fade terms finer than the pixel (or voxel) footprint to their mean (the default; see the
    /// module's "Band limiting"). Off, they alias: `tests/stability_solid.rs` measures both.
    pub band_limit: bool,
}

/// The most voxels a baked or raw volume may hold: 4096³.
pub const MAX_VOXELS: u64 = 4096 * 4096 * 4096;

impl SolidTexture {
    /// A `pattern` with wood's colours, turbulence 0.6, 4 rings per unit, and 4 octaves of
    /// smoothstep noise of period 16 at 2 lattice units per pattern unit, evaluated per fragment.
    pub fn new(pattern: SolidPattern) -> Self {
        Self {
            pattern,
            colors: [[0.30, 0.13, 0.04], [0.75, 0.47, 0.22]],
            turbulence: 0.6,
            ring_scale: 4.0,
            noise: Noise { octaves: 4, ..Noise::new(3, 16, Interp::Smoothstep) },
            noise_scale: 2.0,
            storage: SolidStorage::Procedural,
            band_limit: true,
        }
    }

    /// v at pattern-space `q` with a footprint of `footprint` pattern units (0: no fading), in
    /// f64: the reference the shaders (`shaders/solid.glsl`) are measured against.
    pub fn value(&self, q: [f64; 3], footprint: f64) -> f64 {
        let n = self.fractal(q, footprint);
        let (ring, scale) = match self.pattern {
            SolidPattern::Noise => return n,
            SolidPattern::Wood => ((q[0] * q[0] + q[2] * q[2]).sqrt(), self.ring_scale as f64),
            SolidPattern::Marble => (q[0], self.ring_scale as f64),
        };
        let phase = scale * ring + self.turbulence as f64 * n;
        let profile = match self.pattern {
            SolidPattern::Wood => 0.5 - 0.5 * (std::f64::consts::TAU * phase).cos(),
            _ => 0.5 + 0.5 * (std::f64::consts::TAU * phase).sin(),
        };
        let fade = (2.0 - scale * footprint).clamp(0.0, 1.0);
        0.5 + (profile - 0.5) * fade
    }

    /// The noise's fractal sum at q · noise_scale with octaves faded by `footprint`, as the
    /// shaders compute it (a faded octave contributes its mean, ½, so the sum stays in [0, 1]).
    pub fn fractal(&self, q: [f64; 3], footprint: f64) -> f64 {
        let noise = &self.noise;
        let t = q.map(|x| x * self.noise_scale as f64);
        let (mut sum, mut total, mut amplitude, mut frequency) = (0.0, 0.0, 1.0, 1.0);
        for k in 0..noise.octaves {
            let off = noise.offset(k);
            let spacing = footprint * self.noise_scale as f64 * frequency;
            let w = (2.0 - spacing).clamp(0.0, 1.0);
            let g = if w > 0.0 { noise.g([0, 1, 2].map(|a| t[a] * frequency + off[a])) } else { 0.5 };
            sum += amplitude * (w * g + (1.0 - w) * 0.5);
            total += amplitude;
            amplitude *= noise.gain;
            frequency *= noise.lacunarity;
        }
        sum / total
    }

    /// The colour for v: the blend of the two colours.
    pub fn color(&self, v: f64) -> [f64; 3] {
        let [a, b] = self.colors;
        [0, 1, 2].map(|c| a[c] as f64 + (b[c] as f64 - a[c] as f64) * v)
    }
}

/// How object space maps to pattern space and to a volume's texture coordinates, from the
/// object's bounds. A flat axis (no extent) is kept: pattern space divides by the longest
/// half-extent only, and a volume holds one voxel along it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolidFrame {
    /// The bounds' centre, object space.
    pub center: [f32; 3],
    /// 1 / the longest half-extent (1 for a point).
    pub inv_half: f32,
    /// The bounds' lower corner, object space.
    pub min: [f32; 3],
    /// The bounds' extent per axis, object space.
    pub extent: [f32; 3],
}

impl SolidFrame {
    /// The frame of bounds `min`..`max`.
    pub fn new(min: [f32; 3], max: [f32; 3]) -> Self {
        let extent: [f32; 3] = std::array::from_fn(|a| (max[a] - min[a]).max(0.0));
        let half = extent.iter().fold(0.0f32, |m, &e| m.max(e)) * 0.5;
        Self {
            center: std::array::from_fn(|a| (min[a] + max[a]) * 0.5),
            inv_half: if half > 0.0 { 1.0 / half } else { 1.0 },
            min,
            extent,
        }
    }

    /// Pattern space at object-space `p`.
    pub fn pattern(&self, p: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|a| (p[a] - self.center[a] as f64) * self.inv_half as f64)
    }

    /// The voxels of a bake along each axis: `resolution` along the longest, the others in
    /// proportion (at least 2, so both ends of the axis are voxel centres), 1 along a flat axis
    /// (below 1e-6 of the longest).
    pub fn voxels(&self, resolution: u32) -> [u32; 3] {
        let longest = self.extent.iter().fold(0.0f32, |m, &e| m.max(e));
        self.extent.map(|e| {
            if longest <= 0.0 || e <= longest * 1e-6 {
                1
            } else {
                ((resolution as f32 * e / longest).round() as u32).clamp(2, resolution)
            }
        })
    }

    /// Object space at the centre of voxel `i` of a `voxels` grid: voxel centres span the
    /// bounds end to end, so sampling at the bounds reads the outermost centres exactly and
    /// clamp-to-edge never shows (see `shaders/solid.glsl`'s `solid_uvw`).
    pub fn voxel_center(&self, i: [u32; 3], voxels: [u32; 3]) -> [f64; 3] {
        std::array::from_fn(|a| {
            let t = if voxels[a] > 1 { i[a] as f64 / (voxels[a] - 1) as f64 } else { 0.5 };
            self.min[a] as f64 + t * self.extent[a] as f64
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_stay_in_0_1_and_fade_to_the_mean() {
        for pattern in [SolidPattern::Wood, SolidPattern::Marble, SolidPattern::Noise] {
            let s = SolidTexture::new(pattern);
            for i in 0..500 {
                let q = [(i as f64 * 0.37).sin(), (i as f64 * 0.11).cos(), (i as f64 * 0.73).sin()];
                let v = s.value(q, 0.0);
                assert!((0.0..=1.0).contains(&v), "{pattern:?} {v}");
                // A footprint wider than every term's period leaves the mean.
                assert!((s.value(q, 10.0) - 0.5).abs() < 1e-12, "{pattern:?}");
            }
        }
    }

    #[test]
    fn one_unfaded_octave_is_g() {
        let s = SolidTexture { noise: Noise { octaves: 1, ..SolidTexture::new(SolidPattern::Noise).noise }, ..SolidTexture::new(SolidPattern::Noise) };
        let q = [0.3, -0.2, 0.7];
        assert_eq!(s.fractal(q, 0.0), s.noise.g(q.map(|x| x * 2.0)));
        assert_eq!(s.fractal(q, 0.0), s.noise.fractal(q.map(|x| x * 2.0)));
    }

    #[test]
    fn frames_keep_flat_axes_and_put_voxel_centres_on_the_bounds() {
        let f = SolidFrame::new([-1.0, 0.0, -1.0], [1.0, 4.0, 1.0]);
        assert_eq!(f.inv_half, 0.5);
        assert_eq!(f.voxels(64), [32, 64, 32]);
        assert_eq!(f.voxel_center([0, 63, 31], [32, 64, 32]), [-1.0, 4.0, 1.0]);
        let flat = SolidFrame::new([-1.0, 0.5, -1.0], [1.0, 0.5, 1.0]);
        assert_eq!(flat.voxels(32), [32, 1, 32]);
        assert_eq!(flat.voxel_center([0, 0, 0], [32, 1, 32])[1], 0.5);
        let point = SolidFrame::new([2.0; 3], [2.0; 3]);
        assert_eq!((point.voxels(32), point.inv_half), ([1, 1, 1], 1.0));
    }
}
