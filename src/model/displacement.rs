//! Displacement mapping (the seed's "Displacement Mapping"): the surface itself moves along its
//! normal by a height texture, on a mesh subdivided finely enough to show it, either on the CPU
//! (`subdivide = N`, [`super::subdivide()`]) or by hardware tessellation (`"adaptive"`).
//!
//! Vertices that share a position but not a UV (a seam) or a normal (a hard edge) would move
//! apart and open a crack. So each moves along the mean direction of all the vertices at its
//! position and samples the height at the UV of the first of them ([`welded`]): equal inputs,
//! equal outputs. [`seam_gap`] measures what is left, and what the unwelded inputs would give.

use rustc_hash::FxHashMap;

use super::mesh::Mesh;
use super::texture::{ColorSpace, Texture, TextureSource};
use crate::asset::image::{TexelImage, Texels};

/// How the displaced mesh is made fine enough.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Subdivision {
    /// Midpoint subdivision this many times on the CPU, at load.
    Levels(u32),
    /// Hardware tessellation, edge factors from each edge's length on screen; on a device
    /// without it (or with naga-built SPIR-V), [`fallback_levels`] of CPU subdivision.
    Adaptive,
}

/// A displacement map on a material.
#[derive(Clone, Debug, PartialEq)]
pub struct Displacement {
    /// The heights: red channel, linear.
    pub texture: Texture,
    /// World distance a stored 1.0 moves the surface (MTL `-mm`'s gain).
    pub scale: f32,
    /// World distance added to every height (MTL `-mm`'s base).
    pub bias: f32,
    /// How the mesh is refined.
    pub subdivide: Subdivision,
}

impl Displacement {
    /// `source` as linear heights, flipped like a file (procedural heights too: they are laid
    /// out like one).
    pub fn new(source: TextureSource, scale: f32, bias: f32, subdivide: Subdivision) -> Self {
        let procedural = matches!(source, TextureSource::HeightBumps { .. });
        let mut texture = Texture::new(source);
        texture.color_space = ColorSpace::Linear;
        texture.flip_y |= procedural;
        Self { texture, scale, bias, subdivide }
    }
}

/// Per vertex: the UV the height is read at and the direction it moves along, equal for every
/// vertex at one position.
#[derive(Clone, Debug, PartialEq)]
pub struct Welded {
    /// The UV of the lowest-numbered vertex at the position.
    pub uv: Vec<[f32; 2]>,
    /// The normalised sum of the distinct normals at the position (the first normal where
    /// they cancel out).
    pub dir: Vec<[f32; 3]>,
    /// Positions held by more than one vertex.
    pub shared: usize,
}

/// Bitwise-equal positions, grouped: each vertex's group leader (the lowest index).
fn leaders(mesh: &Mesh) -> Vec<u32> {
    let mut first: FxHashMap<[u32; 3], u32> = FxHashMap::default();
    (0..mesh.positions.len() as u32).map(|i| *first.entry(mesh.positions[i as usize].map(f32::to_bits)).or_insert(i)).collect()
}

/// The welded displacement inputs of `mesh` (which must have UVs; zeros stand in if not).
pub fn welded(mesh: &Mesh) -> Welded {
    let lead = leaders(mesh);
    let n = mesh.positions.len();
    let uvs = mesh.texcoords.as_deref();
    let mut sum = vec![glam::DVec3::ZERO; n];
    // Each distinct normal once: a flat-shaded corner's three faces count equally however many
    // vertices repeat each of them.
    let mut seen: FxHashMap<(u32, [u32; 3]), ()> = FxHashMap::default();
    for i in 0..n {
        let nrm = mesh.normals[i];
        if seen.insert((lead[i], nrm.map(f32::to_bits)), ()).is_none() {
            sum[lead[i] as usize] += glam::Vec3::from(nrm).as_dvec3();
        }
    }
    let mut members = vec![0u32; n];
    for &l in &lead {
        members[l as usize] += 1;
    }
    let dir = (0..n)
        .map(|i| {
            let l = lead[i] as usize;
            let d = sum[l];
            if d.length() > 1e-6 { d.normalize().as_vec3().to_array() } else { mesh.normals[l] }
        })
        .collect();
    let uv = (0..n).map(|i| uvs.map_or([0.0; 2], |t| t[lead[i] as usize])).collect();
    Welded { uv, dir, shared: members.iter().filter(|&&m| m > 1).count() }
}

/// The red channel of `image` at `uv`, bilinear with repeat wrap, v = 0 at the last row (the
/// image is as decoded, rows from the top; `flip_y` textures are read this way up).
pub fn sample_height(image: &TexelImage, uv: [f32; 2], flip_y: bool) -> f64 {
    let (w, h) = (image.width as i64, image.height as i64);
    let red = |x: i64, y: i64| -> f64 {
        let (x, y) = (x.rem_euclid(w) as usize, y.rem_euclid(h));
        let row = if flip_y { (h - 1 - y) as usize } else { y as usize };
        let at = (row * w as usize + x) * 4;
        match &image.texels {
            Texels::Rgba8(t) => t[at] as f64 / 255.0,
            Texels::Rgba32F(t) => t[at] as f64,
        }
    };
    let x = uv[0] as f64 * w as f64 - 0.5;
    let y = uv[1] as f64 * h as f64 - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let (x0, y0) = (x0 as i64, y0 as i64);
    let top = red(x0, y0) * (1.0 - fx) + red(x0 + 1, y0) * fx;
    let bottom = red(x0, y0 + 1) * (1.0 - fx) + red(x0 + 1, y0 + 1) * fx;
    top * (1.0 - fy) + bottom * fy
}

/// Per triangle, which of its edges (bit k: corners k and k + 1) adaptive tessellation must
/// displace with the welded inputs: an edge not shared by exactly two triangles through the
/// same two vertices, i.e. a UV seam, a hard edge or a boundary. On the other edges both
/// patches already have the same vertices, and the vertices' own UV and normal keep the
/// surface as CPU subdivision makes it (a cube's face diagonals stay flat).
pub fn seam_edges(mesh: &Mesh) -> Vec<u32> {
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    let mut uses: FxHashMap<(u32, u32), u32> = FxHashMap::default();
    for t in mesh.indices.chunks_exact(3) {
        for k in 0..3 {
            *uses.entry(key(t[k], t[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    mesh.indices
        .chunks_exact(3)
        .map(|t| (0..3).filter(|&k| uses[&key(t[k], t[(k + 1) % 3])] != 2).fold(0u32, |bits, k| bits | 1 << k))
        .collect()
}

/// The largest distance between displaced vertices that share a position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeamGap {
    /// With the welded inputs the renderer uses (0 unless they fail to be equal).
    pub welded: f64,
    /// With each vertex's own UV and normal: the cracks welding closes.
    pub unwelded: f64,
}

/// Displaces every vertex of `mesh`, placed by `model`, on the CPU (level 0 of `heights`, in
/// world units as the shaders do) both ways and measures the gaps at shared positions.
pub fn seam_gap(mesh: &Mesh, model: glam::Mat4, welded: &Welded, heights: &TexelImage, flip_y: bool, scale: f32, bias: f32) -> SeamGap {
    let lead = leaders(mesh);
    let uvs = mesh.texcoords.as_deref();
    let model = model.as_dmat4();
    let normal_matrix = glam::DMat3::from_mat4(model).inverse().transpose();
    let moved = |p: [f32; 3], uv: [f32; 2], dir: [f32; 3]| {
        let d = (normal_matrix * glam::Vec3::from(dir).as_dvec3()).normalize_or_zero();
        model.transform_point3(glam::Vec3::from(p).as_dvec3()) + d * (sample_height(heights, uv, flip_y) * scale as f64 + bias as f64)
    };
    let mut gap = SeamGap { welded: 0.0, unwelded: 0.0 };
    for i in 0..mesh.positions.len() {
        let l = lead[i] as usize;
        if l == i {
            continue;
        }
        let p = mesh.positions[i];
        let a = moved(p, welded.uv[i], welded.dir[i]);
        let b = moved(p, welded.uv[l], welded.dir[l]);
        gap.welded = gap.welded.max((a - b).length());
        let own = |k: usize| moved(p, uvs.map_or([0.0; 2], |t| t[k]), mesh.normals[k]);
        gap.unwelded = gap.unwelded.max((own(i) - own(l)).length());
    }
    gap
}

/// The mip level the vertex stage reads: the one whose texels are about as far apart as the
/// mesh's vertices in UV, so heights between vertices are averaged rather than skipped.
pub fn sample_level(mesh: &Mesh, texture_size: u32) -> f32 {
    match mean_uv_edge(mesh) {
        Some(e) if e > 0.0 => (e * texture_size as f64).log2().max(0.0) as f32,
        _ => 0.0,
    }
}

/// The CPU subdivision that stands in for adaptive tessellation: the fewest levels that bring
/// the mean UV edge down to 2 texels, at most 6 levels and 4M triangles.
pub fn fallback_levels(mesh: &Mesh, texture_size: u32) -> u32 {
    let triangles = (mesh.indices.len() / 3).max(1) as u64;
    let Some(edge) = mean_uv_edge(mesh) else { return 0 };
    let mut levels = 0;
    let mut e = edge * texture_size as f64;
    while e > 2.0 && levels < 6 && triangles * 4u64.pow(levels + 1) <= 4_000_000 {
        e *= 0.5;
        levels += 1;
    }
    levels
}

/// The mean length in UV of the mesh's triangle edges; `None` without UVs or triangles.
fn mean_uv_edge(mesh: &Mesh) -> Option<f64> {
    let uv = mesh.texcoords.as_deref()?;
    let (mut sum, mut count) = (0.0f64, 0usize);
    for t in mesh.indices.chunks_exact(3) {
        for k in 0..3 {
            let (a, b) = (uv[t[k] as usize], uv[t[(k + 1) % 3] as usize]);
            sum += ((a[0] - b[0]) as f64).hypot((a[1] - b[1]) as f64);
            count += 1;
        }
    }
    (count > 0).then(|| sum / count as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::primitives;

    #[test]
    fn a_cube_welds_its_corners_and_closes_its_cracks() {
        let mesh = primitives::by_name("cube").unwrap();
        let w = welded(&mesh);
        // 24 vertices on 8 corners, each shared by three faces.
        assert_eq!(w.shared, 8);
        let corner = glam::Vec3::from(w.dir[0]);
        assert!((corner.abs() - glam::Vec3::splat(1.0 / 3f32.sqrt())).length() < 1e-5, "{corner}");
        let heights = crate::model::bump_map::height_bumps(16, 2);
        let gap = seam_gap(&mesh, glam::Mat4::from_scale(glam::Vec3::splat(2.0)), &w, &heights, true, 0.2, 0.05);
        assert_eq!(gap.welded, 0.0);
        assert!(gap.unwelded > 0.01, "{gap:?}");
    }

    #[test]
    fn seam_edges_are_the_cube_edges_and_not_its_face_diagonals() {
        let mesh = primitives::by_name("cube").unwrap();
        let flags = seam_edges(&mesh);
        assert_eq!(flags.len(), 12);
        // Each triangle has two cube edges and one diagonal shared with its face's other half.
        assert!(flags.iter().all(|f| f.count_ones() == 2), "{flags:?}");
    }

    #[test]
    fn levels_follow_the_texture() {
        let mesh = primitives::by_name("quad").unwrap();
        assert_eq!(fallback_levels(&mesh, 1), 0);
        // One UV unit over 256 texels: 2 texels a step takes 6 halvings at most.
        assert_eq!(fallback_levels(&mesh, 256), 6);
        assert!(sample_level(&mesh, 256) > 7.0);
    }
}
