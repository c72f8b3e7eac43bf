//! The seed's tangent frame repaired per vertex by Gram–Schmidt: the usual fix for a frame
//! whose T and B lean out of the tangent plane (they are means of face-plane vectors) and
//! need not be perpendicular (the mesh's UVs shear).
//!
//! T' = normalize(T − (N·T)·N) and B' = s·(N × T'), s = sign((N × T')·B). Orthogonalising B
//! likewise, B'' = normalize(B − (N·B)·N − (T'·B)·T'), gives the same vector: the directions
//! perpendicular to both N and T' are ±(N × T'), and B'' is the one on B's side. So the
//! choice is only of wording; writing it as the cross product never divides by a length that
//! can vanish, and keeps the handedness of the seed's B (mirrored UVs stay mirrored).

use glam::Vec3;

use super::{perpendicular, seed_tangents, unit_normal, usable, SeedTangents};

/// [`seed_tangents`], then each vertex's T and B made orthonormal to its unit normal: unit
/// T' in the tangent plane along T's projection, and unit B' = ±(N × T') on the seed B's side.
/// A T with no projection (parallel to N, or a fallback) becomes a vector perpendicular to N
/// and is counted in `fallback_vertices`; a B perpendicular to N × T' keeps s = +1.
///
/// # Panics
/// As [`seed_tangents`]: if `normals` or `uvs` is not as long as `positions`, or an index is
/// out of range.
pub fn seed_gram_schmidt(positions: &[[f32; 3]], normals: &[[f32; 3]], uvs: &[[f32; 2]], indices: &[u32]) -> SeedTangents {
    let mut s = seed_tangents(positions, normals, uvs, indices);
    for ((t, b), n) in s.tangents.iter_mut().zip(s.bitangents.iter_mut()).zip(normals) {
        let n = unit_normal(*n);
        let (t0, b0) = (Vec3::from(*t), Vec3::from(*b));
        let projected = t0 - n.dot(t0) * n;
        let t1 = if usable(projected) {
            projected.normalize()
        } else {
            s.fallback_vertices += 1;
            perpendicular(n)
        };
        let c = n.cross(t1);
        let sign = if c.dot(b0) < 0.0 { -1.0 } else { 1.0 };
        *t = t1.to_array();
        *b = (sign * c).to_array();
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_orthonormal_and_keep_their_handedness() {
        // A sheared UV map on a tilted normal: the seed's T and B are neither unit, nor
        // perpendicular to each other, nor in the plane the normal defines.
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let n = [[0.2, 0.1, 1.0]; 3];
        for (uv, want_sign) in [([[0.0, 0.0], [2.0, 0.3], [0.1, 0.5]], 1.0f32), ([[0.0, 0.0], [2.0, 0.3], [0.1, -0.5]], -1.0)] {
            let seed = seed_tangents(&p, &n, &uv, &[0, 1, 2]);
            let gs = seed_gram_schmidt(&p, &n, &uv, &[0, 1, 2]);
            assert_eq!(gs.fallback_vertices, 0);
            let nn = Vec3::from(n[0]).normalize();
            for i in 0..3 {
                let (t, b) = (Vec3::from(gs.tangents[i]), Vec3::from(gs.bitangents[i]));
                assert!((t.length() - 1.0).abs() < 1e-6 && (b.length() - 1.0).abs() < 1e-6, "{t} {b}");
                assert!(t.dot(nn).abs() < 1e-6 && b.dot(nn).abs() < 1e-6 && t.dot(b).abs() < 1e-6, "{t} {b}");
                // T' leans the way the seed's T does, and B' is on the seed B's side.
                assert!(t.dot(Vec3::from(seed.tangents[i])) > 0.0 && b.dot(Vec3::from(seed.bitangents[i])) > 0.0);
                assert!((nn.cross(t).dot(b) - want_sign).abs() < 1e-6, "handedness {want_sign}");
            }
        }
    }

    #[test]
    fn degenerate_input_falls_back_without_nan() {
        // Every UV equal: the seed falls back to a T perpendicular to N, which GS keeps.
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let gs = seed_gram_schmidt(&p, &[[0.0, 0.0, 1.0]; 3], &[[0.3, 0.3]; 3], &[0, 1, 2]);
        for (t, b) in gs.tangents.iter().zip(&gs.bitangents) {
            assert_eq!((*t, *b), ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]));
        }
    }
}
