//! Mesh simplification with meshoptimizer (the `meshopt` crate), for `ashlar simplify`, charts
//! and benches.
//!
//! meshoptimizer collapses edges onto existing vertices: the output's vertices are a subset of
//! the input's, none moves, and it finds UV seams itself (vertices that share a position but
//! not their attributes) and keeps them as seams. Texture coordinates and normals are given to
//! it as attributes, so collapses that would distort them cost error too.
//!
//! Each draw range (material) is simplified on its own with its share of the target, and
//! vertices at positions shared by two ranges are locked, so the ranges still meet without
//! cracks. The result is compacted to the vertices it uses.

use meshopt::{SimplifyOptions as Flags, SimplifyVertex, VertexDataAdapter};
use rayon::prelude::*;
use rustc_hash::FxHashMap;

use ashlar::model::{DrawRange, GroupRange, Mesh};

/// How many triangles to aim for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// A budget of triangles (at least 1).
    Triangles(usize),
    /// A fraction of the input's triangles, in (0, 1].
    Ratio(f64),
}

/// Which normals the simplified mesh has.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NormalsOut {
    /// The input's, at the vertices kept (no vertex moves, so they still fit).
    #[default]
    Keep,
    /// Area-weighted normals of the simplified triangles, averaged over every vertex at one
    /// position, so a UV seam gets no shading crease.
    Recompute,
}

/// What to simplify to. At least one of `target` and `max_error` must be given.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SimplifyOptions {
    /// The triangle budget. Alone, it is met where topology allows: no error limit applies.
    pub target: Option<Target>,
    /// The largest error, relative to the mesh's extent (meshoptimizer's measure); alone,
    /// simplification goes as far as this allows.
    pub max_error: Option<f32>,
    /// Keep every vertex on the mesh's open border in place.
    pub lock_border: bool,
    /// Which normals the output has.
    pub normals: NormalsOut,
}

/// A simplified mesh and what it cost.
#[derive(Clone, Debug)]
pub struct Simplified {
    /// Compact (only the vertices it uses), with the input's materials and one range each.
    pub mesh: Mesh,
    /// meshoptimizer's error estimate, relative to the mesh's extent; the largest over ranges.
    pub relative_error: f32,
    /// The same in model units: relative × [`meshopt::simplify_scale`].
    pub absolute_error: f32,
    /// Triangles in the input.
    pub input_triangles: usize,
    /// The budget the target asked for (clamped to the input's count); `None` for an error
    /// limit alone.
    pub target_triangles: Option<usize>,
    /// Vertices locked because two ranges share their position.
    pub locked_vertices: usize,
}

impl Simplified {
    /// Why the budget was not met, for a person; `None` when it was or there was none.
    pub fn shortfall(&self, options: &SimplifyOptions) -> Option<String> {
        let target = self.target_triangles?;
        let reached = self.mesh.triangle_count();
        if reached <= target {
            return None;
        }
        let why = match options.max_error {
            // The error reported is the last collapse's, not the refused one's: either may have stopped it.
            Some(e) => format!("the error limit {e} or the mesh's topology (UV seams, locked vertices) stopped it"),
            _ if options.lock_border || self.locked_vertices > 0 => {
                "meshoptimizer found no more collapses that keep the topology, UV seams and locked (border or material-boundary) vertices".into()
            }
            _ => "meshoptimizer found no more collapses that keep the topology and UV seams".into(),
        };
        Some(format!("reached {reached} triangles, above the budget of {target}: {why}"))
    }
}

/// Attribute weights, relative to position error (positions are scaled to the unit extent).
/// UV 1: a model's texture usually spans about its extent, so a UV shift of 1% shows about as
/// much as a 1% geometric one. Normals 0.5 (meshoptimizer's own demos and gltfpack use 0.5):
/// a unit normal changes by up to 2, and position error should still lead on curved surfaces.
const UV_WEIGHT: f32 = 1.0;
const NORMAL_WEIGHT: f32 = 0.5;

/// Simplifies `mesh` as `options` say. Errors (for a person) on a mesh with no triangles or
/// options out of range.
pub fn simplify(mesh: &Mesh, options: &SimplifyOptions) -> Result<Simplified, String> {
    let input = mesh.triangle_count();
    if input == 0 {
        return Err("the mesh has no triangles".into());
    }
    let target = match options.target {
        Some(Target::Triangles(0)) => return Err("the triangle budget must be at least 1".into()),
        Some(Target::Triangles(n)) => Some(n.min(input)),
        Some(Target::Ratio(r)) if !(r > 0.0 && r <= 1.0) => return Err(format!("the ratio must be in (0, 1], got {r}")),
        Some(Target::Ratio(r)) => Some(((r * input as f64).round() as usize).clamp(1, input)),
        None => None,
    };
    if let Some(e) = options.max_error.filter(|e| e.is_nan() || *e < 0.0) {
        return Err(format!("the error limit must be a number at least 0, got {e}"));
    }
    if target.is_none() && options.max_error.is_none() {
        return Err("give a triangle budget, a ratio or an error limit".into());
    }
    // A budget alone is met regardless of error: f32::MAX (squared inside, infinity) never stops it.
    let target_error = options.max_error.unwrap_or(f32::MAX);
    let positions = meshopt::typed_to_bytes(&mesh.positions);
    let adapter = VertexDataAdapter::new(positions, 12, 0).map_err(|e| e.to_string())?;
    let (attributes, weights) = attributes(mesh);
    let stride = weights.len().max(1) * 4;
    let mut locks = vec![SimplifyVertex::None; mesh.positions.len()];
    let locked_vertices = lock_shared(mesh, &mut locks);
    let mut flags = Flags::None;
    if options.lock_border {
        flags |= Flags::LockBorder;
    }
    // Each range separately, in parallel; the error is relative to the whole mesh's extent
    // (no `Sparse`), so the ranges' errors compare.
    let results: Vec<(Vec<u32>, f32)> = mesh
        .ranges
        .par_iter()
        .map(|r| {
            let indices = &mesh.indices[r.first as usize..(r.first + r.count) as usize];
            let share = match target {
                // Rounded down, so the shares sum to at most the budget.
                Some(t) => ((t as f64 * (r.count / 3) as f64 / input as f64).floor() as usize).max(1),
                None => 0,
            };
            let mut error = 0.0f32;
            let out = meshopt::simplify_with_attributes_and_locks(indices, &adapter, &attributes, &weights, stride, &locks, share * 3, target_error, flags, Some(&mut error));
            (out, error)
        })
        .collect();
    let relative_error = results.iter().map(|r| r.1).fold(0.0, f32::max);
    let absolute_error = relative_error * meshopt::simplify_scale(&adapter);
    let mut out = compact(mesh, &results);
    if options.normals == NormalsOut::Recompute {
        out.normals = recomputed_normals(&out);
        out.normals_from_file = true;
    }
    Ok(Simplified { mesh: out, relative_error, absolute_error, input_triangles: input, target_triangles: target, locked_vertices })
}

/// The attribute stream (interleaved) and its weights: UVs when the mesh has them, normals when
/// they came from the file. Generated normals are a function of the positions (area-weighted
/// per position), so they add no seams and would only double-count position error.
fn attributes(mesh: &Mesh) -> (Vec<f32>, Vec<f32>) {
    let mut weights = Vec::new();
    if mesh.texcoords.is_some() {
        weights.extend([UV_WEIGHT; 2]);
    }
    if mesh.normals_from_file {
        weights.extend([NORMAL_WEIGHT; 3]);
    }
    if weights.is_empty() {
        // meshoptimizer reads no attribute with no weights; one zero float per vertex keeps the
        // stride valid.
        return (vec![0.0; mesh.positions.len()], Vec::new());
    }
    let mut a = Vec::with_capacity(mesh.positions.len() * weights.len());
    for i in 0..mesh.positions.len() {
        if let Some(t) = &mesh.texcoords {
            a.extend(t[i]);
        }
        if mesh.normals_from_file {
            a.extend(mesh.normals[i]);
        }
    }
    (a, weights)
}

/// A position's key: its bits, with −0 as +0.
fn key(p: [f32; 3]) -> [u32; 3] {
    p.map(|x| (x + 0.0).to_bits())
}

/// Locks every vertex at a position used by two or more ranges; returns how many.
fn lock_shared(mesh: &Mesh, locks: &mut [SimplifyVertex]) -> usize {
    if mesh.ranges.len() < 2 {
        return 0;
    }
    // The first range that used each position, or usize::MAX once a second one has.
    let mut owner: FxHashMap<[u32; 3], usize> = FxHashMap::default();
    for (k, r) in mesh.ranges.iter().enumerate() {
        for &i in &mesh.indices[r.first as usize..(r.first + r.count) as usize] {
            let o = owner.entry(key(mesh.positions[i as usize])).or_insert(k);
            if *o != k {
                *o = usize::MAX;
            }
        }
    }
    let mut n = 0;
    for (v, p) in mesh.positions.iter().enumerate() {
        if owner.get(&key(*p)) == Some(&usize::MAX) {
            locks[v] = SimplifyVertex::Lock;
            n += 1;
        }
    }
    n
}

/// The ranges' triangles on only the vertices they use, in order of first use.
fn compact(mesh: &Mesh, results: &[(Vec<u32>, f32)]) -> Mesh {
    let mut new_of = vec![u32::MAX; mesh.positions.len()];
    let (mut positions, mut normals) = (Vec::new(), Vec::new());
    let mut texcoords = mesh.texcoords.as_ref().map(|_| Vec::new());
    let (mut indices, mut ranges, mut groups) = (Vec::new(), Vec::new(), Vec::new());
    for (r, (tris, _)) in mesh.ranges.iter().zip(results) {
        if tris.is_empty() {
            continue;
        }
        let first = indices.len() as u32;
        for &i in tris {
            let slot = &mut new_of[i as usize];
            if *slot == u32::MAX {
                *slot = positions.len() as u32;
                positions.push(mesh.positions[i as usize]);
                normals.push(mesh.normals[i as usize]);
                if let (Some(out), Some(t)) = (&mut texcoords, &mesh.texcoords) {
                    out.push(t[i as usize]);
                }
            }
            indices.push(*slot);
        }
        let count = indices.len() as u32 - first;
        ranges.push(DrawRange { first, count, material: r.material });
        // The input's names for this range: those of its first group.
        let g = mesh.groups.iter().find(|g| g.material == r.material && g.first * 3 >= r.first && g.first * 3 < r.first + r.count);
        let (object, group) = g.map_or((String::new(), String::new()), |g| (g.object.clone(), g.group.clone()));
        groups.push(GroupRange { object, group, material: r.material, first: first / 3, count: count / 3 });
    }
    Mesh { positions, normals, normals_from_file: mesh.normals_from_file, texcoords, indices, ranges, groups, materials: mesh.materials.clone() }
}

/// Area-weighted normals of the triangles, summed per position (not per vertex), so every
/// vertex at one position gets the same normal.
fn recomputed_normals(mesh: &Mesh) -> Vec<[f32; 3]> {
    let mut slot: FxHashMap<[u32; 3], usize> = FxHashMap::default();
    let of: Vec<usize> = mesh
        .positions
        .iter()
        .map(|p| {
            let next = slot.len();
            *slot.entry(key(*p)).or_insert(next)
        })
        .collect();
    let mut sums = vec![glam::DVec3::ZERO; slot.len()];
    for t in mesh.indices.chunks_exact(3) {
        let p = [0, 1, 2].map(|k| glam::Vec3::from(mesh.positions[t[k] as usize]).as_dvec3());
        // The cross product's length is twice the area: area weighting comes free.
        let n = (p[1] - p[0]).cross(p[2] - p[0]);
        for &i in t {
            sums[of[i as usize]] += n;
        }
    }
    of.iter()
        .zip(&mesh.normals)
        .map(|(&s, old)| {
            let n = sums[s].normalize_or_zero();
            if n == glam::DVec3::ZERO { *old } else { n.as_vec3().to_array() }
        })
        .collect()
}

/// Triangles folded over in UV: within each UV island (triangles joined through shared
/// vertices, so across no seam), those whose UV winding is against the island's majority.
/// meshoptimizer keeps triangles from flipping in 3D but not in UV: a collapse can leave a
/// sliver facing the other way in the layout, whose texels then overlap its neighbours'. On
/// the demo torus it leaves none at 500 triangles and a few hundred at 100k.
pub fn uv_foldovers(mesh: &Mesh) -> usize {
    let Some(uv) = &mesh.texcoords else { return 0 };
    let mut parent: Vec<u32> = (0..mesh.positions.len() as u32).collect();
    fn root(p: &mut [u32], mut i: u32) -> u32 {
        while p[i as usize] != i {
            p[i as usize] = p[p[i as usize] as usize];
            i = p[i as usize];
        }
        i
    }
    for t in mesh.indices.chunks_exact(3) {
        for k in 1..3 {
            let (a, b) = (root(&mut parent, t[0]), root(&mut parent, t[k]));
            parent[a as usize] = b;
        }
    }
    let sign = |t: &[u32]| {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| uv[i as usize]);
        let det = (b[0] as f64 - a[0] as f64) * (c[1] as f64 - a[1] as f64) - (b[1] as f64 - a[1] as f64) * (c[0] as f64 - a[0] as f64);
        if det > 0.0 { 1i64 } else if det < 0.0 { -1 } else { 0 }
    };
    let mut votes: rustc_hash::FxHashMap<u32, (usize, usize)> = Default::default();
    for t in mesh.indices.chunks_exact(3) {
        let e = votes.entry(root(&mut parent, t[0])).or_default();
        match sign(t) {
            1 => e.0 += 1,
            -1 => e.1 += 1,
            _ => {}
        }
    }
    votes.values().map(|&(p, n)| p.min(n)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dense_torus::DenseTorus;

    fn torus() -> Mesh {
        DenseTorus { major_segments: 60, minor_segments: 20, ..Default::default() }.mesh()
    }

    #[test]
    fn a_budget_is_met_and_vertices_do_not_move() {
        let mesh = torus();
        let opts = SimplifyOptions { target: Some(Target::Triangles(300)), ..Default::default() };
        let s = simplify(&mesh, &opts).unwrap();
        let n = s.mesh.triangle_count();
        assert!((n as f64 - 300.0).abs() <= 15.0, "{n}");
        assert!(s.shortfall(&opts).is_none());
        let input: std::collections::HashSet<[u32; 3]> = mesh.positions.iter().map(|p| key(*p)).collect();
        assert!(s.mesh.positions.iter().all(|p| input.contains(&key(*p))), "a vertex moved");
        let used: std::collections::HashSet<u32> = s.mesh.indices.iter().copied().collect();
        assert_eq!(used.len(), s.mesh.positions.len(), "compact");
        assert!(s.relative_error > 0.0 && s.absolute_error > s.relative_error, "{} {}", s.relative_error, s.absolute_error);
        assert_eq!(s.input_triangles, mesh.triangle_count());
    }

    #[test]
    fn an_error_limit_alone_stops_there() {
        let mesh = torus();
        let s = simplify(&mesh, &SimplifyOptions { max_error: Some(0.01), ..Default::default() }).unwrap();
        assert!(s.relative_error <= 0.01);
        assert!(s.mesh.triangle_count() < mesh.triangle_count() / 2);
    }

    #[test]
    fn recomputed_normals_agree_at_seams() {
        let mesh = torus();
        let opts = SimplifyOptions { target: Some(Target::Ratio(0.2)), normals: NormalsOut::Recompute, ..Default::default() };
        let s = simplify(&mesh, &opts).unwrap();
        let mut seen: FxHashMap<[u32; 3], [f32; 3]> = FxHashMap::default();
        for (p, n) in s.mesh.positions.iter().zip(&s.mesh.normals) {
            assert_eq!(*seen.entry(key(*p)).or_insert(*n), *n);
            assert!((glam::Vec3::from(*n).length() - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn bad_options_are_refused() {
        let mesh = torus();
        let bad = [
            SimplifyOptions::default(),
            SimplifyOptions { target: Some(Target::Triangles(0)), ..Default::default() },
            SimplifyOptions { target: Some(Target::Ratio(0.0)), ..Default::default() },
            SimplifyOptions { target: Some(Target::Ratio(1.5)), ..Default::default() },
            SimplifyOptions { max_error: Some(f32::NAN), ..Default::default() },
            SimplifyOptions { max_error: Some(-1.0), ..Default::default() },
        ];
        for o in bad {
            assert!(simplify(&mesh, &o).is_err(), "{o:?}");
        }
        assert!(simplify(&Mesh::default(), &SimplifyOptions { target: Some(Target::Ratio(0.5)), ..Default::default() }).is_err());
    }

    #[test]
    fn a_triangle_flipped_in_uv_is_one_fold_over() {
        let mut m = ashlar::model::primitives::quad();
        assert_eq!(uv_foldovers(&m), 0);
        // Move corner 2's UV past corner 0's left: triangle (0, 2, 3) now winds the other way.
        m.texcoords.as_mut().unwrap()[2] = [-0.5, 0.5];
        assert_eq!(uv_foldovers(&m), 1);
    }
}
