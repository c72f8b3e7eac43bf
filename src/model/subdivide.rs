//! Midpoint subdivision, for displacement mapping with `subdivide = N`: each level splits every
//! triangle into four at its edge midpoints, so the vertex shader has vertices to move.
//!
//! Positions, normals and UVs of a midpoint are the mean of its edge's two vertices (normals
//! renormalised); nothing is smoothed, so the surface keeps its shape and a plane stays flat.
//! A midpoint is shared by the triangles on both sides of its edge (keyed by the edge's vertex
//! indices), so a welded mesh stays watertight. At UV seams the two sides are different
//! vertices with equal positions: their edges get different midpoints, but computed as
//! `(a + b) * 0.5`, which is commutative, so the midpoints' positions are bitwise equal whichever
//! way round each side's edge runs. Displacement moves equal positions by equal amounts only
//! if they are equal to the bit.

use glam::Vec3;
use rustc_hash::FxHashMap;

use super::mesh::Mesh;

/// The most levels `subdivide = N` may ask for (4⁸ = 65,536 triangles from each one).
pub const MAX_LEVELS: u32 = 8;

/// The most triangles a subdivided mesh may have.
pub const MAX_TRIANGLES: u64 = 16_000_000;

/// Why a mesh cannot be subdivided as asked. Each is checked before anything is allocated.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SubdivideError {
    /// More levels than [`MAX_LEVELS`].
    #[error("subdivide = {levels} is more than the limit of {max} levels")]
    Levels {
        /// The levels asked for.
        levels: u32,
        /// [`MAX_LEVELS`].
        max: u32,
    },
    /// The result would have more triangles than [`MAX_TRIANGLES`].
    #[error("subdividing {triangles} triangles {levels} times would make {count} triangles, more than the limit of {max}")]
    Triangles {
        /// The input's triangles.
        triangles: u64,
        /// The levels asked for.
        levels: u32,
        /// The triangles the result would have.
        count: u64,
        /// [`MAX_TRIANGLES`].
        max: u64,
    },
    /// The result's vertices could not all be numbered by `u32` indices.
    #[error("subdividing {levels} times could make up to {count} vertices, more than u32 indices can number ({max})")]
    Vertices {
        /// The levels asked for.
        levels: u32,
        /// The upper bound on the result's vertices: the input's plus one per edge per level.
        count: u64,
        /// `u32::MAX`.
        max: u64,
    },
}

/// The triangles `triangles` become after `levels` levels, or why that is too many.
/// Cheap: callers can check a scene's request before loading anything else.
pub fn subdivided_triangles(triangles: usize, levels: u32) -> Result<u64, SubdivideError> {
    if levels > MAX_LEVELS {
        return Err(SubdivideError::Levels { levels, max: MAX_LEVELS });
    }
    let triangles = triangles as u64;
    // At most 2^64 / 4^8: no overflow, and any count past the limit is reported exactly.
    let count = (triangles as u128) << (2 * levels);
    if count > MAX_TRIANGLES as u128 {
        let count = u64::try_from(count).unwrap_or(u64::MAX);
        return Err(SubdivideError::Triangles { triangles, levels, count, max: MAX_TRIANGLES });
    }
    Ok(count as u64)
}

/// `mesh` subdivided `levels` times (0 gives a copy).
///
/// Each level keeps the input's vertices, with their numbers, and appends one vertex per
/// distinct edge (an edge is its two vertex indices, whichever way round). Triangle t becomes
/// triangles 4t..4t+4: one at each corner, then the middle one, all wound as t was. So draw
/// ranges and groups are the input's scaled by 4 per level, and materials are copied.
///
/// A midpoint's normal is the renormalised mean of its ends'; where they cancel (opposite
/// normals) it takes one end's, chosen by value so both sides of a seam choose alike.
///
/// # Errors
/// Above [`MAX_LEVELS`], a result above [`MAX_TRIANGLES`] triangles, or (for a mesh with
/// billions of vertices already) more vertices than `u32` indices can number. All are checked
/// before anything is allocated.
///
/// # Panics
/// If an index is out of range, or `normals` or `texcoords` is not one per position: the
/// invariants [`Mesh`] documents.
pub fn subdivide(mesh: &Mesh, levels: u32) -> Result<Mesh, SubdivideError> {
    subdivided_triangles(mesh.triangle_count(), levels)?;
    // Each level adds at most one vertex per edge, three per triangle of that level.
    let mut bound = mesh.positions.len() as u64;
    for level in 0..levels {
        bound += 3 * ((mesh.triangle_count() as u64) << (2 * level));
    }
    if bound > u32::MAX as u64 {
        return Err(SubdivideError::Vertices { levels, count: bound, max: u32::MAX as u64 });
    }
    assert_eq!(mesh.normals.len(), mesh.positions.len(), "subdivide: one normal per position");
    if let Some(t) = &mesh.texcoords {
        assert_eq!(t.len(), mesh.positions.len(), "subdivide: one texcoord per position");
    }

    let mut out = mesh.clone();
    // A trailing partial triangle is not one: dropped, as every other reader ignores it.
    out.indices.truncate(mesh.triangle_count() * 3);
    for _ in 0..levels {
        split(&mut out);
    }
    let scale = 1u32 << (2 * levels);
    for r in &mut out.ranges {
        r.first *= scale;
        r.count *= scale;
    }
    for g in &mut out.groups {
        g.first *= scale;
        g.count *= scale;
    }
    Ok(out)
}

/// One level, in place: midpoints appended to the vertex streams, indices replaced.
fn split(mesh: &mut Mesh) {
    let triangles = mesh.indices.len() / 3;
    // A closed mesh has 3/2 edges per triangle; an unwelded one up to 3.
    let edges_guess = triangles * 3 / 2 + 16;
    let mut midpoint: FxHashMap<u64, u32> = FxHashMap::with_capacity_and_hasher(edges_guess, Default::default());
    mesh.positions.reserve(edges_guess);
    mesh.normals.reserve(edges_guess);
    if let Some(t) = &mut mesh.texcoords {
        t.reserve(edges_guess);
    }
    let old = std::mem::take(&mut mesh.indices);
    let mut indices = Vec::with_capacity(old.len() * 4);
    let mut mid = |a: u32, b: u32, mesh: &mut Mesh| -> u32 {
        let key = ((a.min(b) as u64) << 32) | a.max(b) as u64;
        *midpoint.entry(key).or_insert_with(|| push_midpoint(mesh, a as usize, b as usize))
    };
    for tri in old.chunks_exact(3) {
        let [a, b, c] = [tri[0], tri[1], tri[2]];
        let (ab, bc, ca) = (mid(a, b, mesh), mid(b, c, mesh), mid(c, a, mesh));
        indices.extend_from_slice(&[a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca]);
    }
    mesh.indices = indices;
}

/// Appends the midpoint of vertices `a` and `b` and returns its index. Every value is a
/// symmetric function of the two ends, so swapping them gives the same bits.
fn push_midpoint(mesh: &mut Mesh, a: usize, b: usize) -> u32 {
    let index = mesh.positions.len() as u32;
    let (pa, pb) = (mesh.positions[a], mesh.positions[b]);
    mesh.positions.push(std::array::from_fn(|k| (pa[k] + pb[k]) * 0.5));
    let (na, nb) = (mesh.normals[a], mesh.normals[b]);
    mesh.normals.push(mid_normal(na, nb));
    if let Some(t) = &mut mesh.texcoords {
        let (ta, tb) = (t[a], t[b]);
        t.push(std::array::from_fn(|k| (ta[k] + tb[k]) * 0.5));
    }
    index
}

/// The renormalised mean of two normals. Where they cancel, or are not finite, the end whose
/// bits sort first: an order-free choice, unlike "the first end".
fn mid_normal(na: [f32; 3], nb: [f32; 3]) -> [f32; 3] {
    let sum = Vec3::from(na) + Vec3::from(nb);
    match sum.try_normalize() {
        Some(n) => n.to_array(),
        None => na.map(f32::to_bits).min(nb.map(f32::to_bits)).map(f32::from_bits),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::primitives;
    use crate::model::{DrawRange, GroupRange, Material};

    /// A mesh of `triangles` triangles over three vertices (enough for the count checks).
    fn triangles_only(triangles: u32) -> Mesh {
        Mesh {
            positions: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            normals: vec![[0.0, 0.0, 1.0]; 3],
            indices: (0..triangles).flat_map(|_| [0, 1, 2]).collect(),
            ..Default::default()
        }
    }

    #[test]
    fn quad_counts_and_shared_vertices() {
        let quad = primitives::quad();
        for (levels, triangles, vertices) in [(0, 2, 4), (1, 8, 9), (2, 32, 25), (3, 128, 81)] {
            let m = subdivide(&quad, levels).unwrap();
            assert_eq!(m.triangle_count(), triangles, "level {levels}");
            // Welded input: an (2^n + 1)² grid of vertices, none duplicated.
            assert_eq!(m.positions.len(), vertices, "level {levels}");
            assert_eq!(m.normals.len(), vertices);
            assert_eq!(m.texcoords.as_ref().unwrap().len(), vertices);
            assert!(m.indices.iter().all(|&i| (i as usize) < vertices));
            assert_eq!(m.ranges, vec![DrawRange { first: 0, count: 3 * triangles as u32, material: 0 }]);
            assert_eq!(m.groups[0].first, 0);
            assert_eq!(m.groups[0].count, triangles as u32);
            assert_eq!(m.materials.len(), quad.materials.len());
        }
    }

    #[test]
    fn ranges_and_groups_scale_and_children_follow_their_parent() {
        let mut m = primitives::quad();
        m.materials.push(Material::grey());
        m.ranges = vec![DrawRange { first: 0, count: 3, material: 0 }, DrawRange { first: 3, count: 3, material: 1 }];
        let group = |first, material| GroupRange { object: String::new(), group: format!("g{first}"), material, first, count: 1 };
        m.groups = vec![group(0, 0), group(1, 1)];
        let s = subdivide(&m, 2).unwrap();
        assert_eq!(s.ranges, vec![DrawRange { first: 0, count: 48, material: 0 }, DrawRange { first: 48, count: 48, material: 1 }]);
        assert_eq!((s.groups[1].first, s.groups[1].count, s.groups[1].material), (16, 16, 1));
        assert_eq!(s.materials.len(), 2);
        // Parent 1 is (0, 2, 3): its 16 descendants lie inside it, in x ≤ y.
        for tri in s.indices[48..].chunks_exact(3) {
            for &i in tri {
                let p = s.positions[i as usize];
                assert!(p[0] <= p[1] + 1e-6, "{p:?} is outside triangle 1");
            }
        }
    }

    #[test]
    fn windings_are_kept() {
        let m = subdivide(&primitives::sphere(12, 6), 2).unwrap();
        for tri in m.indices.chunks_exact(3) {
            let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| Vec3::from(m.positions[i as usize]));
            let face = (b - a).cross(c - a);
            if face.length() > 1e-6 {
                assert!(face.dot(Vec3::from(m.normals[tri[0] as usize])) > 0.0, "{tri:?} winds inwards");
            }
        }
    }

    #[test]
    fn a_plane_stays_flat_with_linear_uvs() {
        let m = subdivide(&primitives::plane(), 4).unwrap();
        assert_eq!(m.triangle_count(), 2 * 256);
        let uvs = m.texcoords.as_ref().unwrap();
        for ((p, n), t) in m.positions.iter().zip(&m.normals).zip(uvs) {
            assert_eq!(p[1], 0.0);
            assert_eq!(*n, [0.0, 1.0, 0.0]);
            // The plane's UVs: u along +x, v along −z, 0..1 over ±10.
            let want = [(p[0] + 10.0) / 20.0, (10.0 - p[2]) / 20.0];
            assert!((t[0] - want[0]).abs() < 1e-6 && (t[1] - want[1]).abs() < 1e-6, "{p:?}: uv {t:?}, want {want:?}");
        }
    }

    #[test]
    fn sphere_normals_stay_unit() {
        let m = subdivide(&primitives::sphere(48, 24), 3).unwrap();
        assert_eq!(m.triangle_count(), 2 * 48 * 24 * 64);
        for n in &m.normals {
            let len = Vec3::from(*n).length();
            assert!((len - 1.0).abs() < 1e-5, "normal {n:?} has length {len}");
        }
    }

    #[test]
    fn opposite_normals_give_a_finite_order_free_midpoint() {
        let (a, b) = ([0.0, 0.0, 1.0], [0.0, 0.0, -1.0]);
        assert_eq!(mid_normal(a, b), mid_normal(b, a));
        assert!(mid_normal(a, b).iter().all(|x| x.is_finite()));
    }

    /// The cube turned and moved off the dyadic grid, so midpoints round: its faces are
    /// unwelded (each has its own UVs and normals), so every cube edge is a UV seam.
    fn seamed_cube() -> Mesh {
        let turn = glam::Quat::from_euler(glam::EulerRot::XYZ, 0.3, 1.1, -0.7);
        let mut m = primitives::cube();
        for p in &mut m.positions {
            *p = (turn * Vec3::from(*p) * 0.37 + Vec3::new(0.1, -0.3, 0.7)).to_array();
        }
        m
    }

    #[test]
    fn seam_midpoints_are_bitwise_equal_and_the_cube_stays_closed() {
        let input = seamed_cube();
        // Coincident corners are bitwise equal to begin with (each is computed alike).
        let distinct = |m: &Mesh| m.positions.iter().map(|p| p.map(f32::to_bits)).collect::<std::collections::HashSet<_>>().len();
        assert_eq!(distinct(&input), 8);
        for levels in 1..=3u32 {
            let m = subdivide(&input, levels).unwrap();
            // Welded by exact position, a closed cube of 12·4ⁿ triangles has 6·4ⁿ + 2 vertices
            // (Euler) and every edge has two triangles. A seam midpoint that differed by one
            // bit would add a vertex and leave two edges with one triangle each.
            let mut weld: FxHashMap<[u32; 3], u32> = FxHashMap::default();
            let id: Vec<u32> = m
                .positions
                .iter()
                .map(|p| {
                    let next = weld.len() as u32;
                    *weld.entry(p.map(f32::to_bits)).or_insert(next)
                })
                .collect();
            assert_eq!(weld.len(), 6 * 4usize.pow(levels) + 2, "level {levels}");
            let mut uses: FxHashMap<(u32, u32), u32> = FxHashMap::default();
            for tri in m.indices.chunks_exact(3) {
                for k in 0..3 {
                    let (a, b) = (id[tri[k] as usize], id[tri[(k + 1) % 3] as usize]);
                    *uses.entry((a.min(b), a.max(b))).or_default() += 1;
                }
            }
            assert!(uses.values().all(|&n| n == 2), "level {levels}: an edge is not shared by two triangles");
        }
    }

    #[test]
    fn a_seam_edge_run_either_way_gives_the_same_midpoint() {
        // Two unwelded triangles on one edge, run in opposite directions and numbered so the
        // smaller index is at different ends: the midpoints are distinct vertices, equal bits.
        let (p, q) = ([0.1f32, 0.7, -0.3], [0.45, -0.2, 0.9]);
        let m = Mesh {
            positions: vec![p, q, [1.0, 1.0, 1.0], [-1.0, 0.5, 0.2], q, p],
            normals: vec![[0.0, 0.0, 1.0]; 6],
            texcoords: Some(vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.5, 0.5], [0.25, 0.0], [0.75, 0.0]]),
            indices: vec![0, 1, 2, 3, 5, 4],
            ..Default::default()
        };
        let s = subdivide(&m, 1).unwrap();
        let at = |want: [f32; 3]| s.positions.iter().filter(|&&x| x.map(f32::to_bits) == want.map(f32::to_bits)).count();
        let mid: [f32; 3] = std::array::from_fn(|k| (p[k] + q[k]) * 0.5);
        assert_eq!(at(mid), 2, "both sides' midpoints of the seam edge");
        let uvs = s.texcoords.unwrap();
        let seam: Vec<[f32; 2]> = (0..s.positions.len()).filter(|&i| s.positions[i] == mid).map(|i| uvs[i]).collect();
        assert_eq!(seam, vec![[0.5, 0.0], [0.5, 0.0]], "each side's own UVs, interpolated");
    }

    #[test]
    fn levels_above_the_limit_are_refused() {
        let err = subdivide(&primitives::quad(), 9).unwrap_err();
        assert_eq!(err, SubdivideError::Levels { levels: 9, max: 8 });
        assert!(err.to_string().contains('9') && err.to_string().contains('8'), "{err}");
        assert!(subdivide(&primitives::quad(), 8).is_ok());
    }

    #[test]
    fn too_many_triangles_are_refused_before_allocating() {
        // 245 · 4⁸ = 16,056,320: counted, never built (which would take about a gigabyte).
        let err = subdivide(&triangles_only(245), 8).unwrap_err();
        assert_eq!(err, SubdivideError::Triangles { triangles: 245, levels: 8, count: 16_056_320, max: MAX_TRIANGLES });
        assert!(err.to_string().contains("16056320") && err.to_string().contains("16000000"), "{err}");
        // Exactly at the limit is allowed; one triangle more is not.
        assert_eq!(subdivided_triangles(15_625, 5), Ok(16_000_000));
        assert!(matches!(subdivided_triangles(15_626, 5), Err(SubdivideError::Triangles { count: 16_001_024, .. })));
    }

    #[test]
    fn zero_levels_is_a_copy() {
        let quad = primitives::quad();
        let m = subdivide(&quad, 0).unwrap();
        assert_eq!((m.positions, m.indices, m.ranges), (quad.positions, quad.indices, quad.ranges));
    }

    #[test]
    fn the_builtin_sphere_four_times_is_quick() {
        let sphere = primitives::sphere(48, 24);
        let t = std::time::Instant::now();
        let m = subdivide(&sphere, 4).unwrap();
        let elapsed = t.elapsed();
        assert_eq!(m.triangle_count(), 2 * 48 * 24 * 256);
        eprintln!("sphere 48x24, 4 levels: {} triangles, {} vertices in {elapsed:?}", m.triangle_count(), m.positions.len());
        // Release builds only: a debug build is many times slower and says nothing.
        if !cfg!(debug_assertions) {
            assert!(elapsed.as_secs_f64() < 1.0, "{elapsed:?}");
        }
    }
}
