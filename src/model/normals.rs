//! Smooth vertex normals for corners that have none: each gets the sum of the face normals
//! around its position, weighted by face area, then normalised.

use glam::Vec3;

/// `position_ids[i]` names vertex i's position (the OBJ `v`), so unwelded vertices at one
/// position share a normal. Returns one unit normal per vertex.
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
}
