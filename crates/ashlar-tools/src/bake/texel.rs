//! A baked texel in memory: a unit normal as the 8-bit map stores it, (n + 1) / 2 rounded, or
//! empty (not yet covered). Three bytes rather than a `DVec3`'s 24 (32 as an `Option`): the
//! map is held once, at the size it is written, and a cast texel is rounded exactly once.
//! Dilation averages the 8-bit values of its neighbours, so padding can differ from an
//! average of unrounded normals by one level.

use glam::DVec3;

/// No normal yet. (0, 0, 0) decodes to about (−1, −1, −1), which no unit normal rounds to.
pub const EMPTY: [u8; 3] = [0; 3];

pub fn encode(n: DVec3) -> [u8; 3] {
    [n.x, n.y, n.z].map(|c| ((c * 0.5 + 0.5).clamp(0.0, 1.0) * 255.0).round() as u8)
}

/// The normal as stored (not renormalised); only for texels that are not [`EMPTY`].
pub fn decode(t: [u8; 3]) -> DVec3 {
    let [x, y, z] = t.map(|c| c as f64 / 255.0 * 2.0 - 1.0);
    DVec3::new(x, y, z)
}

pub fn is_empty(t: [u8; 3]) -> bool {
    t == EMPTY
}

/// The bytes written; an empty texel reads as the flat normal (0, 0, 1).
pub fn rgb8(t: [u8; 3]) -> [u8; 3] {
    if is_empty(t) {
        encode(DVec3::Z)
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_unit_normal_is_empty_and_empty_reads_flat() {
        assert_eq!(rgb8(EMPTY), [128, 128, 255]);
        assert_eq!(rgb8(encode(DVec3::Z)), [128, 128, 255]);
        // The closest a unit normal gets to (−1, −1, −1): every component −1/√3.
        let worst = encode(DVec3::splat(-1.0).normalize());
        assert!(!is_empty(worst), "{worst:?}");
        for i in 0..1000 {
            let a = i as f64 * 0.0123;
            let n = DVec3::new(a.cos() * 0.6, a.sin() * 0.6, 0.8);
            assert!(!is_empty(encode(n)));
            assert!((decode(encode(n)) - n).abs().max_element() <= 1.0 / 255.0 + 1e-12, "{n}");
        }
    }
}
