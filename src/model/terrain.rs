//! The seed's "Terrains using Height Maps": a height field over a grid, its normals from the
//! field itself (so that level of detail does not change the shading), and the regular grid
//! mesh at any resolution. Level of detail is `terrain_lod.rs`; texturing by height and slope
//! is the material's [`TerrainShading`].
//!
//! Placement: the terrain spans `size` in X and Z, centred on the origin, at y = h ·
//! `height_scale` for the normalised height h. Texel centres are grid points: column i of W is
//! at X = −size.x/2 + i · size.x/(W − 1), row j of H (top row first) at
//! Z = −size.z/2 + j · size.z/(H − 1). Any other grid samples the field bilinearly there, and
//! never outside it: coordinates clamp to the edge texels, nothing wraps.

use std::path::PathBuf;
use std::sync::Arc;

use super::mesh::Mesh;
use super::noise::Noise;
use super::texture::TextureSource;
use crate::asset::heightmap::Heights;

/// A height field: normalised heights on a W × H grid, rows from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct HeightField {
    /// Texels across (X).
    pub width: u32,
    /// Texels down (Z).
    pub height: u32,
    /// Heights, row by row; 1.0 is `height_scale`.
    pub values: Arc<Vec<f32>>,
}

/// How normals are taken from the field.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TerrainNormals {
    /// Central differences of the neighbours (one-sided at the edges).
    #[default]
    Central,
    /// The 3 × 3 Sobel operator, as Sascha Willems' `terraintessellation` does.
    Sobel,
}

impl HeightField {
    /// The field of a decoded height map.
    pub fn from_heights(h: Heights) -> Self {
        Self { width: h.width, height: h.height, values: Arc::new(h.values) }
    }

    /// The fractal noise over one period in each axis, `size`² texels: texel (i, j) is
    /// N(i·n/size, j·n/size), as the `{ noise = ... }` texture source is.
    pub fn from_noise(noise: &Noise, size: u32) -> Result<Self, String> {
        Self::from_noise_with(noise, size, &crate::asset::Progress::none())
    }

    /// As [`HeightField::from_noise`], rows in parallel (each sample is independent, so the
    /// values are the same), reporting rows done to `progress`. It costs octaves × size² noise
    /// lookups: about 140 ns each (2D, quintic) on one core of this 2-core machine, so 8192² ×
    /// 32 octaves is ~300 s of CPU, ~150 s here.
    pub fn from_noise_with(noise: &Noise, size: u32, progress: &crate::asset::Progress) -> Result<Self, String> {
        use rayon::prelude::*;
        use std::sync::atomic::{AtomicU64, Ordering};
        noise.check()?;
        if !(2..=crate::asset::heightmap::MAX_SIDE).contains(&size) {
            return Err(format!("noise `size` must be 2..={}, got {size}", crate::asset::heightmap::MAX_SIDE));
        }
        let step = noise.period as f64 / size as f64;
        let n = size as usize;
        let mut values = vec![0.0f32; n * n];
        let done = AtomicU64::new(0);
        values.par_chunks_mut(n).enumerate().for_each(|(j, row)| {
            for (i, v) in row.iter_mut().enumerate() {
                *v = noise.fractal([i as f64 * step, j as f64 * step, 0.0]) as f32;
            }
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress.report("terrain noise rows", d, size as u64);
        });
        Ok(Self { width: size, height: size, values: Arc::new(values) })
    }

    /// The height at texel (i, j), clamped to the field.
    pub fn at(&self, i: i64, j: i64) -> f32 {
        let i = i.clamp(0, self.width as i64 - 1) as usize;
        let j = j.clamp(0, self.height as i64 - 1) as usize;
        self.values[j * self.width as usize + i]
    }

    /// The bilinear height at continuous texel coordinates (x, y), clamped to the field.
    pub fn bilinear(&self, x: f64, y: f64) -> f32 {
        let x = x.clamp(0.0, (self.width - 1) as f64);
        let y = y.clamp(0.0, (self.height - 1) as f64);
        let (i, j) = (x.floor() as i64, y.floor() as i64);
        let (fx, fy) = (x - i as f64, y - j as f64);
        let h = |di, dj| self.at(i + di, j + dj) as f64;
        let top = h(0, 0) * (1.0 - fx) + h(1, 0) * fx;
        let bottom = h(0, 1) * (1.0 - fx) + h(1, 1) * fx;
        (top * (1.0 - fy) + bottom * fy) as f32
    }

    /// The normal at texel (i, j) in world units, for a field spanning `size` (X, Z) at
    /// `height_scale`: (−∂y/∂x, 1, −∂y/∂z) normalised. Central differences are one-sided at
    /// the edges, where the neighbour outside does not exist (clamping it would halve the
    /// slope); Sobel weights its 3 × 3 neighbourhood, extended past the edges linearly from
    /// the last two texels inside (never read outside, never wrapped).
    pub fn normal(&self, i: i64, j: i64, size: [f32; 2], height_scale: f32, method: TerrainNormals) -> [f32; 3] {
        let (i, j) = (i.clamp(0, self.width as i64 - 1), j.clamp(0, self.height as i64 - 1));
        let dx = size[0] as f64 / (self.width - 1) as f64;
        let dz = size[1] as f64 / (self.height - 1) as f64;
        let s = height_scale as f64;
        let h = |a: i64, b: i64| self.at(a, b) as f64 * s;
        let (gx, gz) = match method {
            TerrainNormals::Central => {
                let (l, r) = ((i - 1).max(0), (i + 1).min(self.width as i64 - 1));
                let (u, d) = ((j - 1).max(0), (j + 1).min(self.height as i64 - 1));
                ((h(r, j) - h(l, j)) / ((r - l) as f64 * dx), (h(i, d) - h(i, u)) / ((d - u) as f64 * dz))
            }
            TerrainNormals::Sobel => {
                let (w, hh) = (self.width as i64, self.height as i64);
                let h = |a: i64, b: i64| {
                    let (ca, cb) = (a.clamp(0, w - 1), b.clamp(0, hh - 1));
                    let step = |c: i64, n: i64| if c == 0 { 1 } else if c == n - 1 { n - 2 } else { c };
                    let mut v = h(ca, cb);
                    if a != ca {
                        v += (a - ca).abs() as f64 * (h(ca, cb) - h(step(ca, w), cb));
                    }
                    if b != cb {
                        v += (b - cb).abs() as f64 * (h(ca, cb) - h(ca, step(cb, hh)));
                    }
                    v
                };
                let gx = (h(i + 1, j - 1) + 2.0 * h(i + 1, j) + h(i + 1, j + 1)) - (h(i - 1, j - 1) + 2.0 * h(i - 1, j) + h(i - 1, j + 1));
                let gz = (h(i - 1, j + 1) + 2.0 * h(i, j + 1) + h(i + 1, j + 1)) - (h(i - 1, j - 1) + 2.0 * h(i, j - 1) + h(i + 1, j - 1));
                (gx / (8.0 * dx), gz / (8.0 * dz))
            }
        };
        let len = (gx * gx + 1.0 + gz * gz).sqrt();
        [(-gx / len) as f32, (1.0 / len) as f32, (-gz / len) as f32]
    }
}

/// How many grid vertices a side: chosen by the camera, or fixed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resolution {
    /// Level of detail: a quadtree of patches refined until every visible one is under the
    /// pixel error (see `terrain_lod.rs`).
    Auto,
    /// An N × N grid (2..=8193).
    Fixed(u32),
}

/// One texture layer of a layered terrain: where it shows, by normalised height and slope.
#[derive(Clone, Debug, PartialEq)]
pub struct TerrainLayer {
    /// The texture, tiled.
    pub source: TextureSource,
    /// Tiles across the terrain, per axis.
    pub uv_scale: [f32; 2],
    /// Normalised heights where it shows (blended over a band at each end).
    pub height: [f32; 2],
    /// Slopes, degrees from horizontal, where it shows.
    pub slope: [f32; 2],
}

/// How a terrain is coloured: the seed's terrain texture (a ramp by height) or layers.
#[derive(Clone, Debug, PartialEq)]
pub enum TerrainColor {
    /// A colour ramp looked up by normalised height (its left column is height 0).
    Ramp(TextureSource),
    /// Up to 4 layers blended by height and slope (one texture array).
    Layers(Vec<TerrainLayer>),
}

/// The most layers a terrain may blend.
pub const MAX_LAYERS: usize = 4;

/// What the terrain's material draws with: its colour, an optional detail texture, and the
/// field the fragment shader reads normals and heights from.
#[derive(Clone, Debug, PartialEq)]
pub struct TerrainShading {
    /// Ramp or layers; `None` shows the material's Kd.
    pub color: Option<TerrainColor>,
    /// A tiled detail texture and its tiles across the terrain: colour × 2 · detail.
    pub detail: Option<(TextureSource, [f32; 2])>,
    /// The field, its extent and scale, and the normal method, for the normal-and-height
    /// texture the renderer makes.
    pub field: HeightField,
    /// X and Z extent.
    pub size: [f32; 2],
    /// World height of 1.0.
    pub height_scale: f32,
    /// Central differences or Sobel.
    pub normals: TerrainNormals,
}

impl TerrainShading {
    /// A texture as the renderer samples it: colour sources as sRGB, the detail as data
    /// (`linear`: a mid-grey detail leaves the colour as it is under colour × 2 · detail), no
    /// flips (the field's and an image's rows both run from the top, as Z does).
    pub fn texture(source: &TextureSource, linear: bool) -> super::Texture {
        let mut t = super::Texture::new(source.clone());
        t.flip_y = false;
        if linear {
            t.color_space = super::ColorSpace::Linear;
        }
        t
    }
}

/// A terrain object: its field, placement, resolution and shading.
#[derive(Clone, Debug, PartialEq)]
pub struct Terrain {
    /// Where the heights came from, for messages and reports.
    pub source: String,
    /// The heights.
    pub field: HeightField,
    /// X and Z extent, world units.
    pub size: [f32; 2],
    /// World height of 1.0.
    pub height_scale: f32,
    /// Auto (LOD) or a fixed grid.
    pub resolution: Resolution,
    /// How normals are taken.
    pub normals: TerrainNormals,
    /// The largest projected geometric error LOD allows, pixels.
    pub pixel_error: f32,
    /// Hang skirts under LOD patch borders (the default), which hide the cracks between
    /// levels; `false` is a debugging aid that shows them.
    pub skirts: bool,
    /// `method = "tessellation"`: a coarse flat patch grid raised by the field in the
    /// tessellation stages ([`Terrain::tessellation_patches`]) instead of LOD patches.
    pub tessellated: bool,
}

/// Where a terrain's heights come from in a scene file.
#[derive(Clone, Debug, PartialEq)]
pub enum HeightSource {
    /// A height-map file.
    File(PathBuf),
    /// The fractal noise.
    Noise {
        /// 2D noise.
        noise: Noise,
        /// Texels a side.
        size: u32,
    },
}

impl Terrain {
    /// The grid point (i, j) of an `nx × nz` grid: its world position, and its texel
    /// coordinates in the field.
    pub fn grid_point(&self, i: u32, j: u32, nx: u32, nz: u32) -> ([f32; 3], [f64; 2]) {
        let (fx, fz) = (i as f64 / (nx - 1) as f64, j as f64 / (nz - 1) as f64);
        let t = [fx * (self.field.width - 1) as f64, fz * (self.field.height - 1) as f64];
        let x = -self.size[0] as f64 / 2.0 + fx * self.size[0] as f64;
        let z = -self.size[1] as f64 / 2.0 + fz * self.size[1] as f64;
        let y = self.field.bilinear(t[0], t[1]) as f64 * self.height_scale as f64;
        ([x as f32, y as f32, z as f32], t)
    }

    /// The plain `nx × nz` grid (no skirts): positions as [`Terrain::grid_point`], normals from
    /// the field (bilinear between the texels' normals), UVs u = i/(nx − 1) and v = 1 − j/(nz −
    /// 1) (OBJ's v points up, the image's top row is v = 1), one white material.
    pub fn grid(&self, nx: u32, nz: u32) -> Mesh {
        let (mut positions, mut normals, mut uvs) = (Vec::new(), Vec::new(), Vec::new());
        for j in 0..nz {
            for i in 0..nx {
                let (p, t) = self.grid_point(i, j, nx, nz);
                positions.push(p);
                normals.push(self.normal_at(t));
                uvs.push([i as f32 / (nx - 1) as f32, 1.0 - j as f32 / (nz - 1) as f32]);
            }
        }
        let mut indices = Vec::with_capacity(((nx - 1) * (nz - 1) * 6) as usize);
        for j in 0..nz - 1 {
            for i in 0..nx - 1 {
                let a = j * nx + i;
                let (b, c, d) = (a + 1, a + nx + 1, a + nx);
                // Counter-clockwise seen from above (+y): a (x, z), d (x, z+1), c, b.
                indices.extend_from_slice(&[a, d, c, a, c, b]);
            }
        }
        mesh_of(positions, normals, uvs, indices)
    }

    /// The field's normal at continuous texel coordinates: bilinear between the four texels'.
    pub fn normal_at(&self, t: [f64; 2]) -> [f32; 3] {
        // The cell's lower corner stays one short of the last texel, so the four corners are
        // all inside (at the far edge the upper ones weigh 0 but must still exist).
        let i = (t[0].floor() as i64).clamp(0, self.field.width as i64 - 2);
        let j = (t[1].floor() as i64).clamp(0, self.field.height as i64 - 2);
        let (fx, fy) = (t[0] - i as f64, t[1] - j as f64);
        let n = |a, b| self.field.normal(a, b, self.size, self.height_scale, self.normals);
        let mut out = [0.0f64; 3];
        for (di, dj, w) in [(0, 0, (1.0 - fx) * (1.0 - fy)), (1, 0, fx * (1.0 - fy)), (0, 1, (1.0 - fx) * fy), (1, 1, fx * fy)] {
            let v = n(i + di, j + dj);
            for c in 0..3 {
                out[c] += w * v[c] as f64;
            }
        }
        let len = (out[0] * out[0] + out[1] * out[1] + out[2] * out[2]).sqrt().max(1e-12);
        out.map(|c| (c / len) as f32)
    }

    /// The flat `n × n` patch grid of `method = "tessellation"`, with its displacement: y = 0
    /// and normals up, and texture coordinates on the height texture's texel centres (u =
    /// (x·(W−1) + ½)/W for the grid's fraction x, v likewise from the bottom, as the texture is
    /// flipped on upload), so the displaced corners land exactly on the field's texels. The
    /// tessellation stages raise every generated vertex by the field times `height_scale`.
    pub fn tessellation_patches(&self, n: u32) -> (Mesh, super::Displacement) {
        let mut mesh = self.grid(n, n);
        let (w, h) = (self.field.width as f32, self.field.height as f32);
        for (k, p) in mesh.positions.iter_mut().enumerate() {
            p[1] = 0.0;
            let (i, j) = ((k as u32 % n) as f32, (k as u32 / n) as f32);
            let (fx, fz) = (i / (n - 1) as f32, j / (n - 1) as f32);
            mesh.texcoords.as_mut().expect("grid has UVs")[k] = [(fx * (w - 1.0) + 0.5) / w, 1.0 - (fz * (h - 1.0) + 0.5) / h];
        }
        mesh.normals.iter_mut().for_each(|n| *n = [0.0, 1.0, 0.0]);
        let texels = self.field.values.iter().flat_map(|&v| [v, v, v, 1.0]).collect();
        let image = crate::asset::image::TexelImage { width: self.field.width, height: self.field.height, texels: crate::asset::image::Texels::Rgba32F(texels) };
        let source = TextureSource::Image { path: PathBuf::from(format!("heights of {}", self.source)), image: Arc::new(image) };
        let mut d = super::Displacement::new(source, self.height_scale, 0.0, super::Subdivision::Adaptive);
        d.texture.flip_y = true;
        (mesh, d)
    }

    /// The full-resolution grid's vertex count a side: one per texel.
    pub fn full_grid(&self) -> (u32, u32) {
        (self.field.width, self.field.height)
    }
}

/// A one-material mesh of these streams (a terrain's or a patch set's).
pub fn mesh_of(positions: Vec<[f32; 3]>, normals: Vec<[f32; 3]>, uvs: Vec<[f32; 2]>, indices: Vec<u32>) -> Mesh {
    Mesh::white(positions, normals, uvs, indices, "terrain")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tilted(w: u32, h: u32, slope: f32) -> Terrain {
        // h rises along +x by `slope` world units per world unit over a 10 × 10 terrain.
        let values = (0..w * h).map(|k| (k % w) as f32 / (w - 1) as f32).collect();
        let field = HeightField { width: w, height: h, values: Arc::new(values) };
        Terrain { source: "tilted".into(), field, size: [10.0, 10.0], height_scale: 10.0 * slope, resolution: Resolution::Fixed(w), normals: TerrainNormals::Central, pixel_error: 1.0, skirts: true, tessellated: false }
    }

    #[test]
    fn a_tilted_plane_has_the_analytic_normal_by_either_method() {
        for method in [TerrainNormals::Central, TerrainNormals::Sobel] {
            let mut t = tilted(9, 5, 0.5);
            t.normals = method;
            let want = glam::Vec3::new(-0.5, 1.0, 0.0).normalize();
            for j in 0..5 {
                for i in 0..9 {
                    let n = glam::Vec3::from(t.field.normal(i, j, t.size, t.height_scale, method));
                    assert!((n - want).length() < 1e-6, "{method:?} ({i}, {j}): {n} against {want}");
                }
            }
        }
    }

    #[test]
    fn the_edges_clamp_and_never_wrap() {
        // A bright left column: nothing of it reaches the right edge, in heights or normals.
        let values = (0..8 * 4).map(|k| if k % 8 == 0 { 1.0 } else { 0.0 }).collect();
        let f = HeightField { width: 8, height: 4, values: Arc::new(values) };
        assert_eq!((f.bilinear(7.5, 1.0), f.bilinear(9.0, -3.0), f.bilinear(-0.5, 1.0)), (0.0, 0.0, 1.0));
        for method in [TerrainNormals::Central, TerrainNormals::Sobel] {
            assert_eq!(f.normal(7, 1, [7.0, 3.0], 1.0, method), [0.0, 1.0, 0.0], "{method:?} at the right edge");
            assert_eq!(f.normal(7, 0, [7.0, 3.0], 1.0, method), [0.0, 1.0, 0.0], "{method:?} at a corner");
        }
    }

    #[test]
    fn grid_points_are_texel_centres_and_other_grids_sample_bilinearly() {
        let t = tilted(5, 3, 1.0);
        let (p, texel) = t.grid_point(4, 2, 5, 3);
        assert_eq!((p, texel), ([5.0, 10.0, 5.0], [4.0, 2.0]));
        let (p, _) = t.grid_point(1, 0, 3, 2);
        assert_eq!(p, [0.0, 5.0, -5.0], "the middle of 3 columns: half way up");
        let m = t.grid(5, 3);
        assert_eq!((m.positions.len(), m.indices.len()), (15, 4 * 2 * 6));
        assert_eq!(m.texcoords.as_ref().unwrap()[0], [0.0, 1.0], "the top row is v = 1");
    }
}
