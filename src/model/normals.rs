//! Normals for meshes whose file has none.
//!
//! [`NormalMode::Auto`] follows what viewers do: an OBJ's own `vn` first; without them its
//! smoothing groups (`s`), where faces of one non-zero group share normals at shared positions
//! and faces of group 0 (`off`) are flat; without those a crease angle of
//! [`DEFAULT_CREASE_ANGLE`] (VTK's `vtkPolyDataNormals` default, which f3d uses): smooth
//! across an edge whose two faces' normals differ by less, split at sharper ones.
//!
//! A shared normal is the sum of the face normals around the position, each weighted by the
//! face's angle at that corner, then normalised. Angle weighting (Thürmer and Wüthrich) is what
//! most viewers and DCC tools use; unlike area weighting, it does not let a long thin face, or
//! a face split into many triangles, pull the normal towards itself.
//!
//! Generation works on polygon corners (one per `f` corner): each gets its own normal, and the
//! mesh is then unwelded per (position, uv, normal), so vertices split exactly where normals
//! differ. Face normals come from the polygon's triangles (area-weighted, so a non-planar or
//! concave polygon gets its overall facing), in f64, so no coordinate overflows.

use glam::{DVec3, Vec3};
use rustc_hash::FxHashMap;
use serde::Deserialize;

/// The crease angle of [`NormalMode::Auto`] for a file with neither `vn` nor `s`, degrees.
pub const DEFAULT_CREASE_ANGLE: f32 = 30.0;

/// How a mesh's normals are made (the scene file's `normals` key on `[[object]]`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum NormalMode {
    /// The file's `vn`; without any, its smoothing groups; without those, a crease angle of
    /// [`DEFAULT_CREASE_ANGLE`]. Built-in meshes keep their own normals.
    #[default]
    Auto,
    /// Every face flat: each corner gets its face's normal.
    Flat,
    /// One smoothing group: faces share normals at every shared position.
    Smooth,
    /// Smooth across edges whose faces' normals differ by less than this many degrees (0..=180),
    /// split at sharper ones. As in VTK, an edge of exactly the angle, or of more than two
    /// faces, is split.
    CreaseAngle(f32),
}

/// The scene file's `normals` value, before checking.
#[derive(Deserialize)]
#[serde(untagged, expecting = "`normals` must be \"auto\", \"flat\", \"smooth\" or { crease_angle = degrees }")]
pub(crate) enum NormalsSpec {
    Name(String),
    Crease(CreaseTable),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CreaseTable {
    crease_angle: f64,
}

impl NormalsSpec {
    /// The mode it names, or why it names none.
    pub(crate) fn mode(&self) -> Result<NormalMode, String> {
        match self {
            NormalsSpec::Name(n) => match n.as_str() {
                "auto" => Ok(NormalMode::Auto),
                "flat" => Ok(NormalMode::Flat),
                "smooth" => Ok(NormalMode::Smooth),
                _ => Err(format!("unknown `normals` value `{n}`; expected \"auto\", \"flat\", \"smooth\" or {{ crease_angle = degrees }}")),
            },
            NormalsSpec::Crease(CreaseTable { crease_angle: a }) if (0.0..=180.0).contains(a) => Ok(NormalMode::CreaseAngle(*a as f32)),
            NormalsSpec::Crease(CreaseTable { crease_angle: a }) => Err(format!("`crease_angle` must be degrees in 0..=180, got {a}")),
        }
    }
}

/// Which faces share normals at a position (see [`corner_normals`]).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Rule<'a> {
    /// None: every corner gets its face's normal.
    Flat,
    /// All of them.
    Smooth,
    /// Those of one non-zero group (one group per polygon); group 0 is flat.
    Groups(&'a [u32]),
    /// Those joined through edges whose faces' normals have a dot product above this cosine.
    Crease(f64),
}

impl NormalMode {
    /// The rule for a file without `vn`; `smoothing` is its `s` groups, if it has any.
    pub(crate) fn rule(self, smoothing: Option<&[u32]>) -> Rule<'_> {
        let cos = |deg: f32| f64::from(deg).to_radians().cos();
        match (self, smoothing) {
            (NormalMode::Auto, Some(groups)) => Rule::Groups(groups),
            (NormalMode::Auto, None) => Rule::Crease(cos(DEFAULT_CREASE_ANGLE)),
            (NormalMode::Flat, _) => Rule::Flat,
            (NormalMode::Smooth, _) => Rule::Smooth,
            (NormalMode::CreaseAngle(deg), _) => Rule::Crease(cos(deg)),
        }
    }
}

/// Polygons as runs of corners, ready for generating normals. Corner `c` is at
/// `points[c]`, which is position `position_of[c]`: corners sharing a position may share a normal.
pub(crate) struct Corners<'a> {
    pub points: &'a [[f32; 3]],
    pub position_of: &'a [u32],
    /// Corner count of each polygon; polygon p's corners follow polygon p − 1's.
    pub arities: &'a [u32],
    /// The polygons' triangles, in corner indices.
    pub triangles: &'a [[u32; 3]],
    /// Index of each polygon's first triangle (len = polygons + 1).
    pub polygon_first: &'a [u32],
}

/// One unit normal per corner under `rule`, never NaN: a corner whose faces have no area gets
/// the normal of the faces around its position, or +Z when they have none either.
pub(crate) fn corner_normals(c: &Corners, rule: Rule) -> Vec<[f32; 3]> {
    let n = c.points.len();
    let p = |i: u32| DVec3::from(c.points[i as usize].map(f64::from));
    let polygon_count = c.arities.len();
    let mut face = vec![DVec3::ZERO; polygon_count];
    let mut polygon_of = vec![0u32; n];
    let mut weight = vec![0f64; n];
    let mut at = 0usize;
    for (poly, &arity) in c.arities.iter().enumerate() {
        polygon_of[at..at + arity as usize].fill(poly as u32);
        at += arity as usize;
        let (first, end) = (c.polygon_first[poly] as usize, c.polygon_first[poly + 1] as usize);
        let mut sum = DVec3::ZERO;
        for t in &c.triangles[first..end] {
            let [a, b, d] = t.map(p);
            sum += (b - a).cross(d - a);
            // The angles of a polygon's triangles at a corner add up to the polygon's angle there,
            // reflex corners included.
            for (k, &i) in t.iter().enumerate() {
                let (o, u, v) = ([a, b, d][k], [a, b, d][(k + 1) % 3], [a, b, d][(k + 2) % 3]);
                let (u, v) = (u - o, v - o);
                weight[i as usize] += u.cross(v).length().atan2(u.dot(v));
            }
        }
        face[poly] = sum.try_normalize().unwrap_or(DVec3::ZERO);
    }
    // Every face around a position: the fallback for corners of faces without area.
    let slots = c.position_of.iter().copied().max().map_or(0, |m| m as usize + 1);
    let mut around = vec![DVec3::ZERO; slots];
    for i in 0..n {
        around[c.position_of[i] as usize] += weight[i] * face[polygon_of[i] as usize];
    }
    let finish = |sum: DVec3, i: usize| {
        sum.try_normalize()
            .or_else(|| face[polygon_of[i] as usize].try_normalize())
            .or_else(|| around[c.position_of[i] as usize].try_normalize())
            .map_or(Vec3::Z, |v| v.as_vec3())
            // Canonical zeros: -0 and 0 must not split a vertex.
            .to_array()
            .map(|x| x + 0.0)
    };
    let cluster: Vec<u32> = match rule {
        Rule::Flat => return (0..n).map(|i| finish(face[polygon_of[i] as usize], i)).collect(),
        Rule::Smooth => c.position_of.to_vec(),
        Rule::Groups(groups) => {
            // Flat corners are clusters of their own, after the shared ones.
            let mut ids: FxHashMap<(u32, u32), u32> = FxHashMap::default();
            let shared: Vec<Option<u32>> = (0..n)
                .map(|i| {
                    let g = groups[polygon_of[i] as usize];
                    (g != 0).then(|| {
                        let next = ids.len() as u32;
                        *ids.entry((c.position_of[i], g)).or_insert(next)
                    })
                })
                .collect();
            let base = ids.len() as u32;
            shared.iter().enumerate().map(|(i, s)| s.unwrap_or(base + i as u32)).collect()
        }
        Rule::Crease(cos) => crease_clusters(c, &face, &polygon_of, cos),
    };
    let mut sums = vec![DVec3::ZERO; cluster.iter().copied().max().map_or(0, |m| m as usize + 1)];
    for i in 0..n {
        sums[cluster[i] as usize] += weight[i] * face[polygon_of[i] as usize];
    }
    (0..n).map(|i| finish(sums[cluster[i] as usize], i)).collect()
}

/// Joins the corners at each end of every edge whose two faces' normals are closer than the
/// crease (dot above `cos`, as VTK's `MarkAndSplit` tests); a corner's cluster is its
/// union-find root. Faces without area join nothing, so a sliver along a crease cannot smooth
/// across it.
fn crease_clusters(c: &Corners, face: &[DVec3], polygon_of: &[u32], cos: f64) -> Vec<u32> {
    let n = c.points.len();
    // (low position, high position, corner at low, corner at high) for each polygon edge.
    let mut edges: Vec<(u32, u32, u32, u32)> = Vec::with_capacity(n);
    let mut start = 0u32;
    for &arity in c.arities {
        for k in 0..arity {
            let (a, b) = (start + k, start + (k + 1) % arity);
            let (pa, pb) = (c.position_of[a as usize], c.position_of[b as usize]);
            match pa.cmp(&pb) {
                std::cmp::Ordering::Less => edges.push((pa, pb, a, b)),
                std::cmp::Ordering::Greater => edges.push((pb, pa, b, a)),
                std::cmp::Ordering::Equal => {}
            }
        }
        start += arity;
    }
    // Sorted, the faces of one edge are adjacent; the corner breaks ties, so the order (and
    // so the result) does not depend on the sort.
    edges.sort_unstable();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn root(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            parent[i as usize] = parent[parent[i as usize] as usize];
            i = parent[i as usize];
        }
        i
    }
    let union = |parent: &mut Vec<u32>, a: u32, b: u32| {
        let (ra, rb) = (root(parent, a), root(parent, b));
        parent[ra.max(rb) as usize] = ra.min(rb);
    };
    for run in edges.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
        // Only an edge of exactly two faces joins them: a boundary has one, and VTK treats a
        // non-manifold edge (three or more) as sharp too.
        let [e, f] = run else { continue };
        let (fa, fb) = (face[polygon_of[e.2 as usize] as usize], face[polygon_of[f.2 as usize] as usize]);
        if fa != DVec3::ZERO && fb != DVec3::ZERO && fa.dot(fb) > cos {
            union(&mut parent, e.2, f.2);
            union(&mut parent, e.3, f.3);
        }
    }
    (0..n as u32).map(|i| root(&mut parent, i)).collect()
}

/// `position_ids[i]` names vertex i's position (the OBJ `v`), so unwelded vertices at one
/// position share a normal. Returns one unit normal per vertex: the sum of the face normals
/// around its position, weighted by face area, then normalised. This fills in the corners
/// without `vn` of a file that has some (see `Mesh::from_obj`).
pub fn area_weighted(positions: &[[f32; 3]], position_ids: &[u32], triangles: &[[u32; 3]]) -> Vec<[f32; 3]> {
    let slots = position_ids.iter().copied().max().map_or(0, |m| m as usize + 1);
    let mut sums = vec![Vec3::ZERO; slots];
    for t in triangles {
        let [a, b, c] = t.map(|i| Vec3::from(positions[i as usize]));
        // The cross product's length is twice the triangle's area: the weighting comes free.
        let n = (b - a).cross(c - a);
        for &i in t {
            sums[position_ids[i as usize] as usize] += n;
        }
    }
    position_ids
        .iter()
        // A position only on degenerate faces gets an arbitrary but valid unit normal.
        .map(|&id| sums[id as usize].try_normalize().unwrap_or(Vec3::Z).to_array())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn larger_face_dominates() {
        // Two faces meet at vertex 0: a big one in XY (normal +Z), a small one in XZ (normal -Y).
        let p = [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
        let n = area_weighted(&p, &[0, 1, 2, 3, 4], &[[0, 1, 2], [0, 3, 4]]);
        let n0 = Vec3::from(n[0]);
        assert!((n0.length() - 1.0).abs() < 1e-6);
        assert!(n0.z > 0.99 && n0.y < 0.0, "{n0:?}");
        assert_eq!(n[1], [0.0, 0.0, 1.0]);
    }

    #[test]
    fn shared_position_shares_a_normal() {
        // Vertex 3 is a second copy of position 0 (another texcoord, say).
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
        let n = area_weighted(&p, &[0, 1, 2, 0, 4], &[[0, 1, 2], [3, 4, 1]]);
        assert_eq!(n[0], n[3]);
    }

    #[test]
    fn degenerate_gives_unit_normal() {
        let p = [[0.0; 3], [0.0; 3], [0.0; 3]];
        assert_eq!(area_weighted(&p, &[0, 1, 2], &[[0, 1, 2]])[0], [0.0, 0.0, 1.0]);
    }

    /// Triangles as polygons of their own: corner 3t + k is triangle t's corner k.
    fn corners_of(points: &[[f32; 3]], tris: &[[u32; 3]], rule: Rule) -> Vec<[f32; 3]> {
        let pts: Vec<[f32; 3]> = tris.iter().flatten().map(|&i| points[i as usize]).collect();
        let ids: Vec<u32> = tris.iter().flatten().copied().collect();
        let corner_tris: Vec<[u32; 3]> = (0..tris.len() as u32).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
        let first: Vec<u32> = (0..=tris.len() as u32).collect();
        let arities = vec![3; tris.len()];
        corner_normals(&Corners { points: &pts, position_of: &ids, arities: &arities, triangles: &corner_tris, polygon_first: &first }, rule)
    }

    #[test]
    fn angle_weighting_ignores_how_a_face_is_split() {
        // At the origin: one triangle facing +Z with a 90° corner, and a face facing +X with a
        // 90° corner split into three triangles. Angle weighting gives the diagonal; area or
        // per-triangle weighting would not.
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.2, 1.0], [0.0, 0.6, 0.8]];
        let tris = [[0, 1, 2], [0, 2, 5], [0, 5, 4], [0, 4, 3]];
        let n = Vec3::from(corners_of(&p, &tris, Rule::Smooth)[0]);
        let diagonal = Vec3::new(1.0, 0.0, 1.0).normalize();
        assert!(n.dot(diagonal) > 1.0 - 1e-5, "{n:?}");
    }

    #[test]
    fn zero_area_faces_get_finite_normals() {
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [2.0, 0.0, 0.0], [f32::MAX, 0.0, 0.0], [0.0, f32::MAX, 0.0]];
        // A sliver on the x axis next to a real face, a lone point-like face, and a huge one.
        let tris = [[0, 1, 2], [0, 1, 3], [0, 0, 0], [0, 4, 5]];
        for rule in [Rule::Flat, Rule::Smooth, Rule::Crease(0.5), Rule::Groups(&[1, 1, 0, 2])] {
            for n in corners_of(&p, &tris, rule) {
                assert!(n.iter().all(|x| x.is_finite()) && (Vec3::from(n).length() - 1.0).abs() < 1e-5, "{rule:?}: {n:?}");
            }
        }
        // The sliver's corners at the origin take the real face's normal.
        assert_eq!(corners_of(&p, &tris, Rule::Flat)[3], [0.0, 0.0, 1.0]);
    }

    #[test]
    fn an_edge_of_three_faces_is_sharp() {
        // Two coplanar triangles across the edge 0–1 join; a third on that edge splits them all.
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 1.0, 0.0], [0.5, -1.0, 0.0], [0.5, 0.0, 1.0]];
        let two = corners_of(&p, &[[0, 1, 2], [1, 0, 3]], Rule::Crease(0.5));
        assert_eq!(two[0], two[4], "position 0, in both faces: one cluster");
        let three = corners_of(&p, &[[0, 1, 2], [1, 0, 3], [0, 1, 4]], Rule::Crease(-1.0));
        assert_eq!(three[0], [0.0, 0.0, 1.0]);
        assert_eq!(three[4], [0.0, 0.0, 1.0], "each face flat");
        assert_eq!(three[6], [0.0, -1.0, 0.0]);
    }

    #[test]
    fn modes_parse_and_refuse() {
        let spec = |s: &str| toml::from_str::<std::collections::HashMap<String, NormalsSpec>>(&format!("n = {s}")).map(|m| m["n"].mode());
        assert_eq!(spec("\"flat\"").unwrap(), Ok(NormalMode::Flat));
        assert_eq!(spec("{ crease_angle = 45 }").unwrap(), Ok(NormalMode::CreaseAngle(45.0)));
        assert!(spec("\"bogus\"").unwrap().unwrap_err().contains("bogus"));
        for bad in ["-1.0", "nan", "180.5", "inf"] {
            assert!(spec(&format!("{{ crease_angle = {bad} }}")).unwrap().unwrap_err().contains("0..=180"), "{bad}");
        }
        assert!(spec("{ angle = 4 }").is_err(), "unknown keys are refused");
    }
}
