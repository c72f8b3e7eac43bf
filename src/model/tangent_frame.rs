//! A mesh's tangent frames as the fragment shader builds them (`shaders/normal_map.glsl`), at
//! any barycentric point of any triangle, in f64: what a baker must invert so that the map it
//! writes reads back, in the renderer, as the normal it meant.
//!
//! The streams are computed exactly as the renderer uploads them (`render/streams.rs`):
//! MikkTSpace's split mesh, or the seed's T and B on the mesh's own vertices. The frame is
//! then the shader's arithmetic on the interpolants:
//! - MikkTSpace (NORMAL_MAP 2): T and N interpolated and left unnormalised, B = w·(N × T) with
//!   the interpolated sign w, as bakers assume;
//! - the seed (NORMAL_MAP 1): T, B and N each normalised after interpolation.

use glam::{DMat3, DVec2, DVec3};

use super::mesh::Mesh;
use super::tangents::{mikktspace, seed_gram_schmidt, seed_tangents, MikkMesh, TangentMethod};

/// The frame streams of one mesh.
pub enum TangentFrames {
    /// MikkTSpace's re-split mesh (same triangles, same order).
    Mikk(MikkMesh),
    /// The seed's (or seed + Gram–Schmidt) T and B on the mesh's vertices.
    Seed {
        /// The mesh's positions.
        positions: Vec<[f32; 3]>,
        /// The mesh's normals.
        normals: Vec<[f32; 3]>,
        /// The mesh's texture coordinates.
        uvs: Vec<[f32; 2]>,
        /// The mesh's indices.
        indices: Vec<u32>,
        /// Per-vertex T.
        t: Vec<[f32; 3]>,
        /// Per-vertex B.
        b: Vec<[f32; 3]>,
    },
}

fn d3(a: [f32; 3]) -> DVec3 {
    DVec3::new(a[0] as f64, a[1] as f64, a[2] as f64)
}

impl TangentFrames {
    /// The frames of `mesh` by `method`; errors when the mesh has no texture coordinates or
    /// its arrays are inconsistent.
    pub fn new(mesh: &Mesh, method: TangentMethod) -> Result<Self, String> {
        let uvs = mesh.texcoords.as_ref().ok_or("the mesh has no texture coordinates (vt)")?;
        Ok(match method {
            TangentMethod::MikkTSpace => Self::Mikk(mikktspace(&mesh.positions, &mesh.normals, uvs, &mesh.indices)?),
            seed => {
                let s = match seed {
                    TangentMethod::Seed => seed_tangents(&mesh.positions, &mesh.normals, uvs, &mesh.indices),
                    _ => seed_gram_schmidt(&mesh.positions, &mesh.normals, uvs, &mesh.indices),
                };
                Self::Seed {
                    positions: mesh.positions.clone(),
                    normals: mesh.normals.clone(),
                    uvs: uvs.clone(),
                    indices: mesh.indices.clone(),
                    t: s.tangents,
                    b: s.bitangents,
                }
            }
        })
    }

    fn streams(&self) -> (&[[f32; 3]], &[[f32; 3]], &[[f32; 2]], &[u32]) {
        match self {
            Self::Mikk(m) => (&m.positions, &m.normals, &m.uvs, &m.indices),
            Self::Seed { positions, normals, uvs, indices, .. } => (positions, normals, uvs, indices),
        }
    }

    /// How many triangles.
    pub fn triangles(&self) -> usize {
        self.streams().3.len() / 3
    }

    /// The vertex indices of triangle `tri`.
    pub fn corners(&self, tri: usize) -> [usize; 3] {
        let i = self.streams().3;
        [i[tri * 3] as usize, i[tri * 3 + 1] as usize, i[tri * 3 + 2] as usize]
    }

    /// The texture coordinates of triangle `tri`'s corners.
    pub fn uv_corners(&self, tri: usize) -> [DVec2; 3] {
        let uvs = self.streams().2;
        self.corners(tri).map(|i| DVec2::new(uvs[i][0] as f64, uvs[i][1] as f64))
    }

    /// The position at barycentrics `w` of `tri`.
    pub fn position(&self, tri: usize, w: [f64; 3]) -> DVec3 {
        let p = self.streams().0;
        let c = self.corners(tri);
        d3(p[c[0]]) * w[0] + d3(p[c[1]]) * w[1] + d3(p[c[2]]) * w[2]
    }

    /// The interpolated (unnormalised) vertex normal at `w` of `tri`.
    pub fn normal(&self, tri: usize, w: [f64; 3]) -> DVec3 {
        let n = self.streams().1;
        let c = self.corners(tri);
        d3(n[c[0]]) * w[0] + d3(n[c[1]]) * w[1] + d3(n[c[2]]) * w[2]
    }

    /// The frame the shader builds at `w` of `tri`, columns (T, B, N): a tangent-space t
    /// shades as normalize(frame · t).
    pub fn frame(&self, tri: usize, w: [f64; 3]) -> DMat3 {
        let c = self.corners(tri);
        match self {
            Self::Mikk(m) => mikk_frame(c.map(|i| m.tangents[i]), c.map(|i| m.normals[i]), w),
            Self::Seed { normals, t, b, .. } => seed_frame(c.map(|i| t[i]), c.map(|i| b[i]), c.map(|i| normals[i]), w),
        }
    }

    /// The tangent-space t that shades as the unit `n` at `w` of `tri` ([`to_tangent`]).
    pub fn to_tangent(&self, tri: usize, w: [f64; 3], n: DVec3) -> DVec3 {
        to_tangent(self.frame(tri, w), n)
    }
}

fn lerp(v: [[f32; 3]; 3], w: [f64; 3]) -> DVec3 {
    d3(v[0]) * w[0] + d3(v[1]) * w[1] + d3(v[2]) * w[2]
}

/// The shader's MikkTSpace frame (NORMAL_MAP 2) at barycentrics `w` of a triangle with these
/// corner tangents (xyz, sign w) and normals: T and N interpolated, unnormalised, and
/// B = sign · (N × T) with the interpolated sign.
pub fn mikk_frame(tangents: [[f32; 4]; 3], normals: [[f32; 3]; 3], w: [f64; 3]) -> DMat3 {
    let t = lerp(tangents.map(|t| [t[0], t[1], t[2]]), w);
    let sign = (0..3).map(|k| tangents[k][3] as f64 * w[k]).sum::<f64>();
    let n = lerp(normals, w);
    DMat3::from_cols(t, sign * n.cross(t), n)
}

/// The shader's seed frame (NORMAL_MAP 1): T, B and N each interpolated and normalised.
pub fn seed_frame(t: [[f32; 3]; 3], b: [[f32; 3]; 3], normals: [[f32; 3]; 3], w: [f64; 3]) -> DMat3 {
    DMat3::from_cols(lerp(t, w).normalize_or_zero(), lerp(b, w).normalize_or_zero(), lerp(normals, w).normalize_or_zero())
}

/// The tangent-space t that `frame` shades as the unit `n`: frame⁻¹ · n, normalised (the
/// shader normalises t before use, so only its direction matters). A singular frame (a
/// degenerate corner) gives the flat (0, 0, 1).
pub fn to_tangent(frame: DMat3, n: DVec3) -> DVec3 {
    if frame.determinant().abs() <= 1e-12 {
        return DVec3::Z;
    }
    (frame.inverse() * n).normalize_or(DVec3::Z)
}
