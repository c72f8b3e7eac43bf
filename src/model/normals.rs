//! Smooth vertex normals for meshes that have none: each vertex gets the sum of the face
//! normals around its position, weighted by face area, then normalised.

use std::collections::HashMap;

use glam::Vec3;

/// `positions[i]` with `triangles` (index triples). Vertices at bit-identical positions share
/// one normal, so an unwelded mesh still shades smoothly across its seams.
pub fn area_weighted(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Vec<[f32; 3]> {
    let key = |p: [f32; 3]| p.map(f32::to_bits);
    let mut sums: HashMap<[u32; 3], Vec3> = HashMap::new();
    for t in triangles {
        let [a, b, c] = t.map(|i| Vec3::from(positions[i as usize]));
        // The cross product's length is twice the triangle's area: the weighting comes free.
        let n = (b - a).cross(c - a);
        for &i in t {
            *sums.entry(key(positions[i as usize])).or_insert(Vec3::ZERO) += n;
        }
    }
    positions
        .iter()
        .map(|&p| {
            let n = sums.get(&key(p)).copied().unwrap_or(Vec3::ZERO);
            // A vertex on degenerate faces only gets an arbitrary but valid unit normal.
            n.try_normalize().unwrap_or(Vec3::Z).to_array()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn larger_face_dominates() {
        // Two faces meet at vertex 0: a big one in XY (normal +Z), a small one in XZ (normal -Y).
        let p = [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
        let n = area_weighted(&p, &[[0, 1, 2], [0, 3, 4]]);
        let n0 = Vec3::from(n[0]);
        assert!((n0.length() - 1.0).abs() < 1e-6);
        // Area ratio 100:1, so the normal leans strongly to +Z.
        assert!(n0.z > 0.99 && n0.y < 0.0, "{n0:?}");
        assert_eq!(n[1], [0.0, 0.0, 1.0]);
    }

    #[test]
    fn degenerate_gives_unit_normal() {
        let p = [[0.0; 3], [0.0; 3], [0.0; 3]];
        assert_eq!(area_weighted(&p, &[[0, 1, 2]])[0], [0.0, 0.0, 1.0]);
    }
}
