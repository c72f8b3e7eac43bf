//! Tangent frames for normal mapping, three ways:
//! - [`seed_tangents`]: the seed chapter's derivation exactly. Each triangle's T and B solve
//!   E = ΔU·T + ΔV·B; each vertex takes the arithmetic mean over its triangles, unnormalised
//!   and not orthogonalised (the shader normalises after interpolation).
//! - [`seed_gram_schmidt`]: the same means, then made orthonormal to N per vertex (see
//!   `gram_schmidt.rs`): the usual repair of the seed's frame, measured by `ashlar chart tangents`.
//! - [`mikktspace`]: Mikkelsen's tangent space (via `bevy_mikktspace`), per corner with a
//!   handedness sign, as glTF recommends and normal-map bakers use. Corners of one vertex may
//!   disagree, so it returns a new, split vertex list and index list.
//!
//! Neither returns NaN, whatever the input: a vertex with no usable tangent gets one
//! perpendicular to its normal, and is counted so callers can warn (see `warn_fallbacks`).

use std::fmt;
use std::str::FromStr;

use glam::{DVec2, DVec3, Vec3};
use rustc_hash::FxHashMap;

mod gram_schmidt;
pub use gram_schmidt::seed_gram_schmidt;

/// Which tangent frame a normal map is read with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum TangentMethod {
    /// The seed's per-vertex mean of per-triangle T and B ([`seed_tangents`]).
    Seed,
    /// The seed's means made orthonormal to N per vertex ([`seed_gram_schmidt`]); shaded
    /// like `Seed`, from the same two streams.
    SeedGramSchmidt,
    /// MikkTSpace ([`mikktspace`]): the default, because image normal maps are baked in it.
    #[default]
    MikkTSpace,
}

impl TangentMethod {
    /// The name used on the command line and in scene files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Seed => "seed",
            Self::SeedGramSchmidt => "seed_gram_schmidt",
            Self::MikkTSpace => "mikktspace",
        }
    }
}

impl FromStr for TangentMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "seed" => Ok(Self::Seed),
            "seed_gram_schmidt" => Ok(Self::SeedGramSchmidt),
            "mikktspace" => Ok(Self::MikkTSpace),
            _ => Err(format!("unknown tangent method `{s}`; expected seed or mikktspace (or seed_gram_schmidt: the seed's frame orthonormalised)")),
        }
    }
}

impl fmt::Display for TangentMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A triangle is degenerate in UV when |det| ≤ `UV_DEGENERACY` · extent², extent being the
/// larger side of its UV bounding box. UVs are f32, each rounded by up to ε ≈ 1.2e-7 of the
/// extent, so a determinant below ε · extent² is rounding noise: its size and even its sign
/// mean nothing, and 1/det would blow T and B up. Relative, because an absolute bound would
/// reject the small but healthy triangles of a dense mesh (a 1000×1000 grid over 0..1 has
/// det ≈ 1e-6 · 1e-6) while accepting slivers in a widely tiled one.
pub const UV_DEGENERACY: f64 = 1e-7;

/// What [`seed_tangents`] returns: one T and one B per input vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SeedTangents {
    /// Per vertex, the mean T (∂P/∂u) of its triangles: unnormalised, not orthogonal to N.
    pub tangents: Vec<[f32; 3]>,
    /// Per vertex, the mean B (∂P/∂v) of its triangles: unnormalised, not orthogonal to N.
    pub bitangents: Vec<[f32; 3]>,
    /// Triangles that contributed nothing: UV determinant zero relative to the UV extent
    /// (see [`UV_DEGENERACY`]), or T and B not finite (NaN or infinite input).
    pub degenerate_triangles: usize,
    /// Vertices whose T or B was unusable (no contributing triangle, or a mean of zero
    /// length): T became a unit vector perpendicular to the normal and B = N × T.
    pub fallback_vertices: usize,
}

impl SeedTangents {
    /// Logs a warning naming `name` (a file, say) when any vertex needed a fallback.
    /// [`seed_tangents`] does not log itself, so that callers that know the file can say
    /// which, and tests and charts stay quiet.
    pub fn warn_fallbacks(&self, name: &str) {
        if self.fallback_vertices > 0 {
            log::warn!(
                "{name}: {} of {} vertices have no tangent from their UVs ({} triangles degenerate in UV); \
                 they get a tangent perpendicular to the normal",
                self.fallback_vertices,
                self.tangents.len(),
                self.degenerate_triangles
            );
        }
    }
}

/// The seed's tangent frames for an indexed triangle list (unwelded vertices: one per
/// position/normal/UV combination, as [`crate::model::Mesh`] has them).
///
/// For each triangle (P1, P2, P3) with (U, V)s: E1 = P2 − P1, E2 = P3 − P2, ΔU1 = U2 − U1,
/// ΔV1 = V2 − V1, ΔU2 = U3 − U2, ΔV2 = V3 − V2 and
/// [T; B] = 1/(ΔU1·ΔV2 − ΔU2·ΔV1) · [[ΔV2, −ΔV1], [−ΔU2, ΔU1]] · [E1; E2].
/// Each vertex gets the arithmetic mean of the T and B of the triangles that use it. The
/// arithmetic is f64 (the determinant of f32 UVs is then exact), the result f32. `normals`
/// are only read for fallbacks; a zero or NaN normal is taken as +Z there.
///
/// # Panics
/// If `normals` or `uvs` is not as long as `positions`, or an index is out of range.
/// A trailing partial triangle in `indices` is ignored.
pub fn seed_tangents(positions: &[[f32; 3]], normals: &[[f32; 3]], uvs: &[[f32; 2]], indices: &[u32]) -> SeedTangents {
    let n = positions.len();
    assert!(normals.len() == n && uvs.len() == n, "seed_tangents: {n} positions, {} normals, {} uvs", normals.len(), uvs.len());
    let mut t_sum = vec![DVec3::ZERO; n];
    let mut b_sum = vec![DVec3::ZERO; n];
    let mut count = vec![0u32; n];
    let mut degenerate_triangles = 0;
    for tri in indices.chunks_exact(3) {
        let [i1, i2, i3] = [tri[0], tri[1], tri[2]].map(|i| i as usize);
        let p = |i: usize| DVec3::from(Vec3::from(positions[i]));
        let uv = |i: usize| DVec2::new(uvs[i][0] as f64, uvs[i][1] as f64);
        let (e1, e2) = (p(i2) - p(i1), p(i3) - p(i2));
        let (d1, d2) = (uv(i2) - uv(i1), uv(i3) - uv(i2));
        let det = d1.x * d2.y - d2.x * d1.y;
        let (lo, hi) = (uv(i1).min(uv(i2)).min(uv(i3)), uv(i1).max(uv(i2)).max(uv(i3)));
        let extent = (hi - lo).max_element();
        // A NaN or infinite UV makes det NaN or infinite: degenerate too.
        if !det.is_finite() || det.abs() <= UV_DEGENERACY * extent * extent {
            degenerate_triangles += 1;
            continue;
        }
        let t = (d2.y * e1 - d1.y * e2) / det;
        let b = (-d2.x * e1 + d1.x * e2) / det;
        if !(t.is_finite() && b.is_finite()) {
            degenerate_triangles += 1;
            continue;
        }
        for i in [i1, i2, i3] {
            t_sum[i] += t;
            b_sum[i] += b;
            count[i] += 1;
        }
    }
    let mut out = SeedTangents { degenerate_triangles, ..Default::default() };
    out.tangents.reserve(n);
    out.bitangents.reserve(n);
    for i in 0..n {
        let c = count[i].max(1) as f64;
        let (mut t, mut b) = ((t_sum[i] / c).as_vec3(), (b_sum[i] / c).as_vec3());
        let (t_ok, b_ok) = (usable(t), usable(b));
        if !(t_ok && b_ok) {
            out.fallback_vertices += 1;
            let normal = unit_normal(normals[i]);
            if !t_ok {
                t = perpendicular(normal);
            }
            if !b_ok {
                b = normal.cross(t.normalize());
            }
        }
        out.tangents.push(t.to_array());
        out.bitangents.push(b.to_array());
    }
    out
}

/// Whether the shader can normalise `v`: finite, and its squared length a normal f32 (a
/// subnormal or zero length² would make `normalize` divide by zero).
fn usable(v: Vec3) -> bool {
    v.is_finite() && v.length_squared() >= f32::MIN_POSITIVE
}

/// `n` normalised, or +Z where it has no direction (zero, NaN): the same stand-in
/// `normals::area_weighted` uses, so a frame can always be made.
fn unit_normal(n: [f32; 3]) -> Vec3 {
    Vec3::from(n).try_normalize().unwrap_or(Vec3::Z)
}

/// A unit vector perpendicular to the unit `n`: +X made orthogonal to it (so a face with
/// normal +Z gets the usual u direction), or +Y where `n` is nearly ±X.
fn perpendicular(n: Vec3) -> Vec3 {
    let t = Vec3::X - n.x * n;
    if t.length_squared() > 1e-4 {
        t.normalize()
    } else {
        (Vec3::Y - n.y * n).normalize()
    }
}

/// What [`mikktspace`] returns: a mesh whose vertices are split where the input vertex's
/// corners got different tangents. All per-vertex arrays have one entry per output vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MikkMesh {
    /// The source vertex's position.
    pub positions: Vec<[f32; 3]>,
    /// The source vertex's normal (a zero or NaN one replaced by +Z, as MikkTSpace saw it).
    pub normals: Vec<[f32; 3]>,
    /// The source vertex's texture coordinates.
    pub uvs: Vec<[f32; 2]>,
    /// Unit tangent (xyz, orthogonal to the normal) and handedness w = ±1:
    /// bitangent = w · (N × T), as in glTF.
    pub tangents: Vec<[f32; 4]>,
    /// Three per triangle, the input's triangles in the input's order and winding.
    pub indices: Vec<u32>,
    /// Which input vertex each output vertex came from.
    pub source_vertex: Vec<u32>,
    /// Corners MikkTSpace gave no tangent (a degenerate triangle with no healthy neighbour
    /// to inherit from): they got a unit tangent perpendicular to the normal, w = +1.
    pub fallback_corners: usize,
}

impl MikkMesh {
    /// Logs a warning naming `name` when any corner needed a fallback (see
    /// [`SeedTangents::warn_fallbacks`] for why the caller does it).
    pub fn warn_fallbacks(&self, name: &str) {
        if self.fallback_corners > 0 {
            log::warn!(
                "{name}: {} of {} triangle corners have no MikkTSpace tangent (degenerate triangles); \
                 they get a tangent perpendicular to the normal",
                self.fallback_corners,
                self.indices.len()
            );
        }
    }
}

/// The input as `bevy_mikktspace` reads it, one face per triangle, and the per-corner
/// results it writes back.
struct Corners<'a> {
    positions: &'a [[f32; 3]],
    /// Unit normals: MikkTSpace assumes them normalised.
    normals: &'a [[f32; 3]],
    uvs: &'a [[f32; 2]],
    indices: &'a [u32],
    out: Vec<Option<[f32; 4]>>,
}

impl Corners<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.indices[face * 3 + vert] as usize
    }
}

impl bevy_mikktspace::Geometry for Corners<'_> {
    fn num_faces(&self) -> usize {
        self.indices.len() / 3
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.positions[self.vertex(face, vert)]
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.normals[self.vertex(face, vert)]
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.uvs[self.vertex(face, vert)]
    }
    fn set_tangent(&mut self, tangent: Option<bevy_mikktspace::TangentSpace>, face: usize, vert: usize) {
        self.out[face * 3 + vert] = tangent.map(|t| t.tangent_encoded());
    }
}

/// MikkTSpace tangents for an indexed triangle list, as a new mesh: each corner gets its own
/// tangent and sign, corners of one input vertex that agree bit for bit share an output
/// vertex, and those that disagree (mirrored UVs, hard edges in UV) split it. The old index
/// list does not fit the result; use [`MikkMesh::indices`].
///
/// Errors for inconsistent input: arrays of different lengths, an index count that is not a
/// multiple of 3, or an index out of range.
pub fn mikktspace(positions: &[[f32; 3]], normals: &[[f32; 3]], uvs: &[[f32; 2]], indices: &[u32]) -> Result<MikkMesh, String> {
    let n = positions.len();
    if normals.len() != n || uvs.len() != n {
        return Err(format!("mikktspace: {n} positions but {} normals and {} uvs", normals.len(), uvs.len()));
    }
    if !indices.len().is_multiple_of(3) {
        return Err(format!("mikktspace: {} indices is not a whole number of triangles", indices.len()));
    }
    if let Some(&i) = indices.iter().find(|&&i| i as usize >= n) {
        return Err(format!("mikktspace: index {i} out of range for {n} vertices"));
    }
    let unit: Vec<[f32; 3]> = normals.iter().map(|&v| unit_normal(v).to_array()).collect();
    let mut corners = Corners { positions, normals: &unit, uvs, indices, out: vec![None; indices.len()] };
    bevy_mikktspace::generate_tangents(&mut corners).map_err(|e| format!("mikktspace: {e}"))?;

    let mut mesh = MikkMesh { indices: Vec::with_capacity(indices.len()), ..Default::default() };
    let mut welded: FxHashMap<(u32, [u32; 4]), u32> = FxHashMap::default();
    for (&src, tangent) in indices.iter().zip(&corners.out) {
        let normal = Vec3::from(unit[src as usize]);
        let tangent = match tangent {
            Some(t) if usable(Vec3::from_slice(t)) && t[3].is_finite() => *t,
            _ => {
                mesh.fallback_corners += 1;
                perpendicular(normal).extend(1.0).to_array()
            }
        };
        // `+ 0.0` turns −0 into +0, so that equal values also have equal bits.
        let key = (src, tangent.map(|x| (x + 0.0).to_bits()));
        let next = mesh.source_vertex.len() as u32;
        let out = *welded.entry(key).or_insert(next);
        if out == next {
            let v = src as usize;
            mesh.positions.push(positions[v]);
            // The input's own normal where it has a direction, so output matches input.
            let has_direction = Vec3::from(normals[v]).try_normalize().is_some();
            mesh.normals.push(if has_direction { normals[v] } else { unit[v] });
            mesh.uvs.push(uvs[v]);
            mesh.tangents.push(tangent);
            mesh.source_vertex.push(src);
        }
        mesh.indices.push(out);
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::primitives;

    fn v(a: [f32; 3]) -> Vec3 {
        Vec3::from(a)
    }

    fn close(got: [f32; 3], want: [f32; 3], tol: f32) -> bool {
        (v(got) - v(want)).abs().max_element() <= tol
    }

    fn angle_deg(a: Vec3, b: Vec3) -> f32 {
        a.angle_between(b).to_degrees()
    }

    /// Every output finite, and every tangent usable (normalisable).
    fn sane_seed(s: &SeedTangents) {
        for (t, b) in s.tangents.iter().zip(&s.bitangents) {
            assert!(usable(v(*t)) && usable(v(*b)), "T {t:?} B {b:?}");
        }
    }

    fn sane_mikk(m: &MikkMesh) {
        let n = m.source_vertex.len();
        assert!(m.positions.len() == n && m.normals.len() == n && m.uvs.len() == n && m.tangents.len() == n);
        for (t, nrm) in m.tangents.iter().zip(&m.normals) {
            assert!(t.iter().all(|x| x.is_finite()) && (t[3] == 1.0 || t[3] == -1.0), "{t:?}");
            let t3 = Vec3::from_slice(t);
            assert!((t3.length() - 1.0).abs() < 1e-4, "{t:?}");
            assert!(t3.dot(unit_normal(*nrm)).abs() < 1e-4, "T {t:?} not perpendicular to N {nrm:?}");
        }
        assert!(m.indices.iter().all(|&i| (i as usize) < n));
    }

    const Z: [f32; 3] = [0.0, 0.0, 1.0];

    /// The seed's example triangle, texture coordinates (0.5, 0), (1, 0.5), (0, 1), placed at
    /// P1 = (0,0,0), P2 = (1,0,0), P3 = (0,1,0) (the seed gives no positions). By hand:
    /// E1 = P2 − P1 = (1, 0, 0), E2 = P3 − P2 = (−1, 1, 0);
    /// ΔU1 = 0.5, ΔV1 = 0.5, ΔU2 = −1, ΔV2 = 0.5; det = 0.5·0.5 − (−1)·0.5 = 0.75;
    /// T = (ΔV2·E1 − ΔV1·E2)/det = ((0.5, 0, 0) + (0.5, −0.5, 0))/0.75 = (4/3, −2/3, 0);
    /// B = (−ΔU2·E1 + ΔU1·E2)/det = ((1, 0, 0) + (−0.5, 0.5, 0))/0.75 = (2/3, 2/3, 0).
    /// Check: ΔU1·T + ΔV1·B = (2/3 + 1/3, −1/3 + 1/3, 0) = E1; ΔU2·T + ΔV2·B = (−1, 1, 0) = E2.
    /// One triangle per vertex, so each vertex's mean is the triangle's own T and B.
    #[test]
    fn seed_example_triangle_by_hand() {
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let uv = [[0.5, 0.0], [1.0, 0.5], [0.0, 1.0]];
        let s = seed_tangents(&p, &[Z; 3], &uv, &[0, 1, 2]);
        assert_eq!((s.degenerate_triangles, s.fallback_vertices), (0, 0));
        for i in 0..3 {
            assert!(close(s.tangents[i], [4.0 / 3.0, -2.0 / 3.0, 0.0], 1e-6), "{:?}", s.tangents[i]);
            assert!(close(s.bitangents[i], [2.0 / 3.0, 2.0 / 3.0, 0.0], 1e-6), "{:?}", s.bitangents[i]);
        }
        // MikkTSpace: the same T normalised, (2, −1, 0)/√5; N × T = (1, 2, 0)/√5 has B·(N × T) > 0,
        // so w = +1. The three corners are three vertices: nothing splits.
        let m = mikktspace(&p, &[Z; 3], &uv, &[0, 1, 2]).unwrap();
        sane_mikk(&m);
        assert_eq!((m.indices.clone(), m.source_vertex.clone()), (vec![0, 1, 2], vec![0, 1, 2]));
        let r5 = 5f32.sqrt();
        for t in &m.tangents {
            assert!(close([t[0], t[1], t[2]], [2.0 / r5, -1.0 / r5, 0.0], 1e-5) && t[3] == 1.0, "{t:?}");
        }
    }

    #[test]
    fn vertex_gets_the_unnormalised_mean_of_its_triangles() {
        // Vertex 0 is on two triangles in XY: UVs = positions (T = +x) and UVs = positions / 2
        // (T = 2x: a texture half the size stretches T). The mean is 1.5x, not normalised.
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]];
        let uv = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [-0.5, 0.0], [0.0, -0.5]];
        let s = seed_tangents(&p, &[Z; 5], &uv, &[0, 1, 2, 0, 3, 4]);
        assert!(close(s.tangents[0], [1.5, 0.0, 0.0], 1e-6) && close(s.bitangents[0], [0.0, 1.5, 0.0], 1e-6), "{s:?}");
        assert!(close(s.tangents[3], [2.0, 0.0, 0.0], 1e-6));
    }

    #[test]
    fn zero_area_uv_triangles_contribute_nothing() {
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];
        // All three UVs equal, then three collinear UVs: both degenerate, so all fall back.
        for uv in [[[0.3, 0.3]; 4], [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]]] {
            let s = seed_tangents(&p, &[Z; 4], &uv, &[0, 1, 2]);
            assert_eq!((s.degenerate_triangles, s.fallback_vertices), (1, 4));
            sane_seed(&s);
            // Perpendicular to N = +Z: +x, and B = N × T = +y.
            assert!(close(s.tangents[0], [1.0, 0.0, 0.0], 0.0) && close(s.bitangents[0], [0.0, 1.0, 0.0], 0.0));
            let m = mikktspace(&p, &[Z; 4], &uv, &[0, 1, 2]).unwrap();
            sane_mikk(&m);
        }
        // A degenerate triangle beside a good one: the shared vertices keep the good one's T and
        // B exactly (the degenerate one is not even counted in the mean).
        let uv = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 0.0]];
        let s = seed_tangents(&p, &[Z; 4], &uv, &[0, 1, 2, 1, 3, 2]);
        assert_eq!((s.degenerate_triangles, s.fallback_vertices), (1, 1), "vertex 3 is only on the degenerate one");
        for i in 0..3 {
            assert!(close(s.tangents[i], [1.0, 0.0, 0.0], 1e-7) && close(s.bitangents[i], [0.0, 1.0, 0.0], 1e-7));
        }
        let m = mikktspace(&p, &[Z; 4], &uv, &[0, 1, 2, 1, 3, 2]).unwrap();
        sane_mikk(&m);
        // The threshold is relative: a tiny but well-shaped UV triangle (det 1e-12) still counts.
        let tiny = [[0.5, 0.5], [0.500001, 0.5], [0.5, 0.500001], [0.0, 0.0]];
        let s = seed_tangents(&p, &[Z; 4], &tiny, &[0, 1, 2]);
        assert_eq!(s.degenerate_triangles, 0);
        assert!(v(s.tangents[0]).normalize().dot(Vec3::X) > 0.999, "{:?}", s.tangents[0]);
    }

    #[test]
    fn nan_and_zero_normals_and_nan_input_never_give_nan() {
        // Triangle 0 is UV-degenerate with normals NaN, zero and subnormal; triangle 1 has a NaN
        // position, triangle 2 a NaN UV (and vertex 4 an infinite normal).
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [f32::NAN, 0.0, 0.0], [1.0, 1.0, 0.0], [2.0, 0.0, 0.0], [2.0, 1.0, 0.0]];
        let n = [[f32::NAN; 3], [0.0; 3], [0.0, 0.0, 1e-30], Z, [f32::INFINITY, 0.0, 0.0], Z, Z];
        let uv = [[0.3, 0.3], [0.3, 0.3], [0.3, 0.3], [0.0, 1.0], [f32::NAN, 0.0], [1.0, 0.0], [1.0, 1.0]];
        let idx = [0, 1, 2, 3, 5, 6, 4, 5, 6];
        let s = seed_tangents(&p, &n, &uv, &idx);
        sane_seed(&s);
        assert_eq!((s.degenerate_triangles, s.fallback_vertices), (3, 7));
        // A normal with no direction is taken as +Z: T = +x.
        assert_eq!(s.tangents[0], [1.0, 0.0, 0.0]);
        let m = mikktspace(&p, &n, &uv, &idx).unwrap();
        sane_mikk(&m);
        assert_eq!(m.normals[0], [0.0, 0.0, 1.0], "a NaN normal is replaced");
        let out3 = m.source_vertex.iter().position(|&s| s == 3).unwrap();
        assert_eq!(m.normals[out3], Z, "a good normal is kept");
    }

    /// Two unit squares side by side in XY, normal +Z; the right one mirrors u (u = 2 − x), so
    /// vertices 1 and 4 on the seam are each shared by both halves.
    #[test]
    fn mirrored_uvs_flip_handedness_and_split_the_seam() {
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0], [2.0, 1.0, 0.0]];
        let uv = [[0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [0.0, 1.0]];
        let idx = [0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4];
        let m = mikktspace(&p, &[Z; 6], &uv, &idx).unwrap();
        sane_mikk(&m);
        assert_eq!(m.indices.len(), 12);
        assert_eq!(m.source_vertex.len(), 8, "6 vertices, the 2 on the seam split: {:?}", m.source_vertex);
        for src in [1, 4] {
            assert_eq!(m.source_vertex.iter().filter(|&&s| s == src).count(), 2, "seam vertex {src}");
        }
        for (k, &out) in m.indices.iter().enumerate() {
            let t = m.tangents[out as usize];
            let (dir, w) = if k < 6 { (1.0, 1.0) } else { (-1.0, -1.0) };
            assert!(close([t[0], t[1], t[2]], [dir, 0.0, 0.0], 1e-5) && t[3] == w, "corner {k}: {t:?}");
            assert_eq!(m.source_vertex[out as usize], idx[k]);
        }
        // The seed has no split: off the seam its frames are right, and its handedness
        // (B against N × T) flips with the mirror; on the seam the halves average.
        let s = seed_tangents(&p, &[Z; 6], &uv, &idx);
        sane_seed(&s);
        let hand = |i: usize| v(s.bitangents[i]).dot(Vec3::Z.cross(v(s.tangents[i])));
        assert!(close(s.tangents[0], [1.0, 0.0, 0.0], 1e-6) && hand(0) > 0.0);
        assert!(close(s.tangents[2], [-1.0, 0.0, 0.0], 1e-6) && hand(2) < 0.0);
    }

    #[test]
    fn tangent_follows_plus_u_when_uvs_rotate() {
        // A unit square in XY, N = +Z, with uv = R(θ)·(x, y) + (0.5, 0.5). Inverting,
        // ∂P/∂u = (cos θ, −sin θ, 0) and ∂P/∂v = (sin θ, cos θ, 0); the frame stays right-handed.
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
        let idx = [0, 1, 2, 0, 2, 3];
        for deg in [0.0f32, 90.0, 180.0, 270.0] {
            let (sin, cos) = deg.to_radians().sin_cos();
            let uv: Vec<[f32; 2]> = p.iter().map(|q| [cos * q[0] - sin * q[1] + 0.5, sin * q[0] + cos * q[1] + 0.5]).collect();
            let (want_t, want_b) = ([cos, -sin, 0.0], [sin, cos, 0.0]);
            let s = seed_tangents(&p, &[Z; 4], &uv, &idx);
            for i in 0..4 {
                assert!(close(s.tangents[i], want_t, 1e-5) && close(s.bitangents[i], want_b, 1e-5), "{deg}°: {s:?}");
            }
            let m = mikktspace(&p, &[Z; 4], &uv, &idx).unwrap();
            sane_mikk(&m);
            assert_eq!(m.source_vertex.len(), 4, "{deg}°: a flat quad welds back to its 4 vertices");
            for t in &m.tangents {
                assert!(close([t[0], t[1], t[2]], want_t, 1e-5) && t[3] == 1.0, "{deg}°: {t:?}");
            }
        }
    }

    /// The seed's tangents and MikkTSpace's, on the built-in UV sphere (a lat/long grid with
    /// uv = (lon/2π, lat/π)), over vertices with |latitude| ≤ `max_lat_deg`: the mean angle
    /// between their directions, the worst, and the worst off the u = 0/1 seam.
    fn sphere_agreement(slices: u32, stacks: u32, max_lat_deg: f32) -> (f32, f32, f32, usize) {
        let mesh = primitives::sphere(slices, stacks);
        let uv = mesh.texcoords.as_ref().unwrap();
        let s = seed_tangents(&mesh.positions, &mesh.normals, uv, &mesh.indices);
        let m = mikktspace(&mesh.positions, &mesh.normals, uv, &mesh.indices).unwrap();
        sane_seed(&s);
        sane_mikk(&m);
        let (mut sum, mut worst, mut worst_off_seam, mut n) = (0.0, 0.0f32, 0.0f32, 0);
        for (k, &src) in m.source_vertex.iter().enumerate() {
            let lat = m.positions[k][1].clamp(-1.0, 1.0).asin().to_degrees();
            if lat.abs() > max_lat_deg {
                continue;
            }
            let a = angle_deg(v(s.tangents[src as usize]), Vec3::from_slice(&m.tangents[k]));
            sum += a;
            worst = worst.max(a);
            if m.uvs[k][0] != 0.0 && m.uvs[k][0] != 1.0 {
                worst_off_seam = worst_off_seam.max(a);
            }
            n += 1;
        }
        (sum / n as f32, worst, worst_off_seam, n)
    }

    /// On the seam each vertex sees the triangles of one side only: the seed's mean T is then a
    /// chord's direction, half a slice (180°/slices) off the tangent plane, where MikkTSpace
    /// projects it back. Elsewhere the two sides' tilts cancel.
    #[test]
    fn seed_and_mikktspace_agree_on_a_sphere_away_from_the_poles() {
        for (slices, stacks) in [(48, 24), (96, 48)] {
            for band in [60.0, 80.0] {
                let (mean, worst, worst_off_seam, n) = sphere_agreement(slices, stacks, band);
                eprintln!(
                    "sphere {slices}x{stacks}, |lat| <= {band}°: {n} vertices, mean {mean:.4}°, worst {worst:.4}° (off the seam {worst_off_seam:.4}°)"
                );
                let half_slice = 180.0 / slices as f32;
                assert!(mean < 2.0 && worst < half_slice + 0.01, "{slices}x{stacks} {band}°: mean {mean}°, worst {worst}°");
            }
        }
    }

    #[test]
    fn method_names_round_trip() {
        for m in [TangentMethod::Seed, TangentMethod::SeedGramSchmidt, TangentMethod::MikkTSpace] {
            assert_eq!(m.to_string().parse::<TangentMethod>(), Ok(m));
        }
        assert_eq!("MikkTSpace".parse(), Ok(TangentMethod::MikkTSpace));
        assert!("gram-schmidt".parse::<TangentMethod>().unwrap_err().contains("seed or mikktspace"));
    }

    #[test]
    fn mikktspace_refuses_inconsistent_input() {
        let p = [[0.0; 3]; 3];
        let uv = [[0.0; 2]; 3];
        assert!(mikktspace(&p, &[Z; 3], &uv, &[0, 1, 3]).unwrap_err().contains("index 3"));
        assert!(mikktspace(&p, &[Z; 3], &uv, &[0, 1]).is_err());
        assert!(mikktspace(&p, &[Z; 2], &uv, &[0, 1, 2]).is_err());
    }
}
