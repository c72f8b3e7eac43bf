//! Baking a dense mesh's normals into a normal map over a simplified mesh's UV layout (the
//! seed's normal-mapping demo: 4M triangles shaded onto 500).
//!
//! For each sample of each texel of LOW's layout (`texels.rs`) the point on LOW and LOW's
//! interpolated normal give a line; the nearest hit on HIGH along it, either way, within the
//! maximum distance ([`raycast`]) gives HIGH's interpolated normal there, which is written in
//! LOW's tangent frame exactly as the renderer builds it ([`TangentFrames`]) or in object space.
//! Samples are averaged per texel, islands are padded (`dilate.rs`) and the result is encoded
//! (n + 1) / 2. Rows run on all cores through rayon.

mod dilate;
pub mod raycast;
mod texel;
mod texels;
pub mod unwrap;

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use glam::DVec3;
use rayon::prelude::*;

use ashlar::model::tangent_frame::TangentFrames;
use ashlar::model::{Mesh, NormalSpace, TangentMethod};
use raycast::Caster;
use texels::Layout;

/// The largest map side `bake` accepts (and the renderer's textures allow).
pub const MAX_SIZE: u32 = 16384;

/// The most samples per texel.
pub const MAX_SAMPLES: u32 = 256;

/// The default maximum distance, as a fraction of the diagonal of the two meshes' bounds.
pub const DEFAULT_DISTANCE_FRACTION: f64 = 0.05;

/// How to bake.
#[derive(Clone, Debug)]
pub struct BakeOptions {
    /// The map's side in texels.
    pub size: u32,
    /// Tangent or object space.
    pub space: NormalSpace,
    /// The tangent frame the renderer will read the map with.
    pub tangents: TangentMethod,
    /// How far from LOW, either way, HIGH is searched; `None`: 5%
    /// of the bounds' diagonal.
    pub max_distance: Option<f64>,
    /// Samples per texel.
    pub samples: u32,
    /// Texels each island is padded by.
    pub dilate: u32,
    /// Bake even where LOW's islands overlap (the first triangle to claim a sample keeps it),
    /// reporting the count in [`Baked::overlapping`]; otherwise an overlap is an error.
    pub allow_overlap: bool,
}

impl Default for BakeOptions {
    fn default() -> Self {
        Self { size: 1024, space: NormalSpace::Tangent, tangents: TangentMethod::MikkTSpace, max_distance: None, samples: 1, dilate: 4, allow_overlap: false }
    }
}

/// What stops a bake.
#[derive(Debug, thiserror::Error)]
pub enum BakeError {
    /// LOW has no texture coordinates.
    #[error("the low mesh has no texture coordinates (vt): a normal map needs its UV layout (or use --unwrap)")]
    NoUvs,
    /// A mesh with no triangles.
    #[error("the {0} mesh has no triangles")]
    NoTriangles(&'static str),
    /// LOW's islands overlap, so one texel would have to hold two normals.
    #[error("the low mesh's UV islands overlap: {texels} texels are covered by more than one triangle (a normal map needs a layout without overlaps; mirrored halves must be laid side by side)")]
    Overlap {
        /// Texels claimed by two or more triangles.
        texels: usize,
    },
    /// An option out of range.
    #[error("{0}")]
    Option(String),
    /// Tangents could not be made.
    #[error("tangents: {0}")]
    Tangents(String),
}

/// Where a bake's time went.
#[derive(Clone, Copy, Debug, Default)]
pub struct BakeTimes {
    /// LOW's tangent frames.
    pub frames: Duration,
    /// The BVH over HIGH.
    pub bvh: Duration,
    /// The overlap check over LOW's layout.
    pub layout: Duration,
    /// Casting rays and writing texels.
    pub cast: Duration,
    /// Padding.
    pub dilate: Duration,
}

/// A baked map.
#[derive(Clone, Debug)]
pub struct Baked {
    /// Side in texels.
    pub size: u32,
    /// Unit normals, row 0 at the top (v = 1), in the requested space, as the 8-bit map
    /// stores them (`texel.rs`): 3 bytes a texel, the size written.
    texels: Vec<[u8; 3]>,
    /// Texels LOW's triangles cover.
    pub covered: usize,
    /// Covered texels none of whose samples hit HIGH (they hold LOW's own normal).
    pub no_hit: usize,
    /// Rays cast: one per sample, along the whole segment both ways.
    pub rays: u64,
    /// The distance used.
    pub max_distance: f64,
    /// LOW's triangles with no area in UV.
    pub degenerate_uv_triangles: usize,
    /// Texels two of LOW's triangles claim (non-zero only with `allow_overlap`).
    pub overlapping: usize,
    /// Where the time went.
    pub times: BakeTimes,
}

impl Baked {
    /// The normal of texel (x, y), row 0 at the top, as the 8-bit map holds it (renormalised);
    /// flat (0, 0, 1) where nothing covered it.
    pub fn normal(&self, x: u32, y: u32) -> DVec3 {
        let t = self.texels[y as usize * self.size as usize + x as usize];
        if texel::is_empty(t) {
            DVec3::Z
        } else {
            texel::decode(t).normalize_or(DVec3::Z)
        }
    }

    /// Row `y` of the map as 8-bit RGB, (n + 1) / 2 rounded, as a PNG holds it.
    pub fn rgb8_row(&self, y: u32) -> Vec<u8> {
        let n = self.size as usize;
        self.texels[y as usize * n..(y as usize + 1) * n].iter().flat_map(|&t| texel::rgb8(t)).collect()
    }

    /// The map as 8-bit RGB, rows from the top.
    pub fn rgb8(&self) -> Vec<u8> {
        (0..self.size).flat_map(|y| self.rgb8_row(y)).collect()
    }

    /// Frees the map, keeping the counts and times (for callers that measure only those).
    pub fn drop_map(&mut self) {
        self.texels = Vec::new();
    }
}

/// The default maximum distance for these meshes.
pub fn default_distance(high: &Mesh, low: &Mesh) -> f64 {
    let b = match (high.bounds(), low.bounds()) {
        (Some(a), Some(b)) => a.union(b),
        (Some(a), None) | (None, Some(a)) => a,
        (None, None) => return 1.0,
    };
    (b.max - b.min).length() as f64 * DEFAULT_DISTANCE_FRACTION
}

/// Checks the options and meshes before any work.
fn check(high: &Mesh, low: &Mesh, o: &BakeOptions) -> Result<(), BakeError> {
    check_options(o)?;
    if high.triangle_count() == 0 {
        return Err(BakeError::NoTriangles("high"));
    }
    if low.triangle_count() == 0 {
        return Err(BakeError::NoTriangles("low"));
    }
    if low.texcoords.is_none() {
        return Err(BakeError::NoUvs);
    }
    Ok(())
}

/// Checks the options alone, so a command can refuse them before loading any mesh.
pub fn check_options(o: &BakeOptions) -> Result<(), BakeError> {
    if o.size == 0 || o.size > MAX_SIZE {
        return Err(BakeError::Option(format!("--size must be 1..={MAX_SIZE}, got {}", o.size)));
    }
    if o.samples == 0 || o.samples > MAX_SAMPLES {
        return Err(BakeError::Option(format!("--samples must be 1..={MAX_SAMPLES}, got {}", o.samples)));
    }
    if let Some(d) = o.max_distance {
        if !(d.is_finite() && d > 0.0) {
            return Err(BakeError::Option(format!("--max-distance must be a finite number above 0, got {d}")));
        }
    }
    Ok(())
}

/// Counts the texels of LOW's layout two triangles claim, at `size` and `samples`.
pub fn overlapping_texels(low: &Mesh, size: u32, samples: u32) -> Result<usize, BakeError> {
    let frames = TangentFrames::new(low, TangentMethod::Seed).map_err(|_| BakeError::NoUvs)?;
    let layout = Layout::new(&frames, size, samples);
    Ok((0..size).into_par_iter().map(|y| layout.row(y).1).sum())
}

/// Bakes HIGH's normals over LOW's layout. `tick(rows)` is called as rows finish (from any
/// thread), for a progress bar.
pub fn bake(high: &Mesh, low: &Mesh, o: &BakeOptions, tick: &(dyn Fn(u64) + Sync)) -> Result<Baked, BakeError> {
    check(high, low, o)?;
    bake_onto(&Caster::new(high), high, low, o, tick)
}

/// [`bake`] against HIGH's BVH built once, for callers baking several LOWs from one HIGH
/// (`caster` must be `Caster::new(high)`; its build time is reported in every result).
pub fn bake_onto(caster: &Caster, high: &Mesh, low: &Mesh, o: &BakeOptions, tick: &(dyn Fn(u64) + Sync)) -> Result<Baked, BakeError> {
    check(high, low, o)?;
    let mut times = BakeTimes::default();
    let t = Instant::now();
    let frames = TangentFrames::new(low, o.tangents).map_err(BakeError::Tangents)?;
    times.frames = t.elapsed();

    let t = Instant::now();
    let layout = Layout::new(&frames, o.size, o.samples);
    let overlap: usize = (0..o.size).into_par_iter().map(|y| layout.row(y).1).sum();
    times.layout = t.elapsed();
    if overlap > 0 && !o.allow_overlap {
        return Err(BakeError::Overlap { texels: overlap });
    }

    times.bvh = caster.build_time;
    let max = o.max_distance.unwrap_or_else(|| default_distance(high, low));

    let t = Instant::now();
    let n = o.size as usize;
    let (covered, no_hit) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let rays = AtomicUsize::new(0);
    let mut texels: Vec<[u8; 3]> = vec![texel::EMPTY; n * n];
    texels.par_chunks_mut(n).enumerate().for_each(|(y, row)| {
        let (samples, _) = layout.row(y as u32);
        let s = layout.offsets.len();
        let (mut c, mut miss, mut r) = (0, 0, 0);
        for (x, out) in row.iter_mut().enumerate() {
            let mut sum = DVec3::ZERO;
            let (mut any, mut hits) = (false, 0);
            let mut own = DVec3::ZERO;
            for cov in samples[x * s..(x + 1) * s].iter().flatten() {
                any = true;
                let tri = cov.tri as usize;
                let p = frames.position(tri, cov.w);
                let ln = frames.normal(tri, cov.w);
                let dir = ln.normalize_or(DVec3::Z);
                r += 1;
                let high_n = caster.nearest(p, dir, max).map(|h| caster.normal(&h));
                if high_n.is_some() {
                    hits += 1;
                }
                // No hit: LOW's own normal (flat in tangent space).
                let world = high_n.unwrap_or(dir);
                own += dir;
                sum += match o.space {
                    NormalSpace::Tangent => frames.to_tangent(tri, cov.w, world),
                    NormalSpace::Object => world,
                };
            }
            if any {
                c += 1;
                if hits == 0 {
                    miss += 1;
                }
                let fallback = match o.space {
                    NormalSpace::Tangent => DVec3::Z,
                    NormalSpace::Object => own.normalize_or(DVec3::Z),
                };
                *out = texel::encode(sum.try_normalize().unwrap_or(fallback));
            }
        }
        covered.fetch_add(c, Ordering::Relaxed);
        no_hit.fetch_add(miss, Ordering::Relaxed);
        rays.fetch_add(r, Ordering::Relaxed);
        tick(1);
    });
    times.cast = t.elapsed();

    let t = Instant::now();
    dilate::dilate(&mut texels, o.size, o.dilate);
    times.dilate = t.elapsed();
    Ok(Baked {
        size: o.size,
        texels,
        covered: covered.into_inner(),
        no_hit: no_hit.into_inner(),
        rays: rays.into_inner() as u64,
        max_distance: max,
        degenerate_uv_triangles: layout.degenerate,
        overlapping: overlap,
        times,
    })
}
