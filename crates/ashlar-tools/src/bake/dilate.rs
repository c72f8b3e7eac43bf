//! Padding UV islands outwards, so bilinear filtering and mips at an island's edge read the
//! island's own normals rather than the background.
//!
//! Each pass gives every empty texel next to a filled one (8-neighbourhood) the normalised mean
//! of its filled neighbours; N passes pad by N texels. Texels still empty afterwards read as
//! the flat normal (0, 0, 1), which is what an unpadded neighbour reads as "no perturbation".
//! A pass reads which texels were filled before it from a bitmask (an eighth of a byte a
//! texel) and writes in place: it only writes texels that were empty, which it never reads.

use glam::DVec3;

use super::texel;

/// Pads `texels` (`size`² row-major) by `passes` texels.
pub fn dilate(texels: &mut [[u8; 3]], size: u32, passes: u32) {
    let n = size as i64;
    let mut filled = vec![0u64; texels.len().div_ceil(64)];
    let is = |filled: &[u64], i: usize| filled[i / 64] >> (i % 64) & 1 == 1;
    for _ in 0..passes {
        filled.iter_mut().for_each(|w| *w = 0);
        for (i, t) in texels.iter().enumerate() {
            if !texel::is_empty(*t) {
                filled[i / 64] |= 1 << (i % 64);
            }
        }
        let mut grew = false;
        for y in 0..n {
            for x in 0..n {
                if is(&filled, (y * n + x) as usize) {
                    continue;
                }
                let mut sum = DVec3::ZERO;
                for (dx, dy) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
                    let (u, v) = (x + dx, y + dy);
                    if (0..n).contains(&u) && (0..n).contains(&v) && is(&filled, (v * n + u) as usize) {
                        sum += texel::decode(texels[(v * n + u) as usize]);
                    }
                }
                if let Some(t) = sum.try_normalize() {
                    texels[(y * n + x) as usize] = texel::encode(t);
                    grew = true;
                }
            }
        }
        if !grew {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pads_by_the_pass_count_and_fills_the_rest_flat() {
        let size = 9;
        let mut t = vec![texel::EMPTY; 81];
        let tilt = DVec3::new(0.6, 0.0, 0.8);
        t[4 * 9 + 4] = texel::encode(tilt);
        dilate(&mut t, size, 2);
        // Two passes reach a 5×5 square around the centre, with the island's own normal.
        for y in 0..9i32 {
            for x in 0..9i32 {
                let inside = (x - 4).abs() <= 2 && (y - 4).abs() <= 2;
                let got = t[(y * 9 + x) as usize];
                assert_eq!(texel::is_empty(got), !inside, "({x}, {y})");
                if inside {
                    assert!((texel::decode(got) - tilt).length() < 2e-2, "({x}, {y})");
                }
                let want = if inside { texel::rgb8(texel::encode(tilt)) } else { [128, 128, 255] };
                assert_eq!(texel::rgb8(got), want, "({x}, {y})");
            }
        }
    }
}
