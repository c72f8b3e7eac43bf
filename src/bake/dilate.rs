//! Padding UV islands outwards, so bilinear filtering and mips at an island's edge read the
//! island's own normals rather than the background.
//!
//! Each pass gives every empty texel next to a filled one (8-neighbourhood) the normalised mean
//! of its filled neighbours; N passes pad by N texels. Texels still empty afterwards hold the
//! flat normal (0, 0, 1), which is what an unpadded neighbour reads as "no perturbation".

use glam::DVec3;

/// Pads `texels` (`size`² row-major, `None` empty) by `passes` texels and fills the rest flat.
pub fn dilate(texels: &mut [Option<DVec3>], size: u32, passes: u32) -> Vec<DVec3> {
    let n = size as i64;
    for _ in 0..passes {
        let before = texels.to_vec();
        let mut grew = false;
        for y in 0..n {
            for x in 0..n {
                if before[(y * n + x) as usize].is_some() {
                    continue;
                }
                let mut sum = DVec3::ZERO;
                for (dx, dy) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
                    let (u, v) = (x + dx, y + dy);
                    if (0..n).contains(&u) && (0..n).contains(&v) {
                        if let Some(t) = before[(v * n + u) as usize] {
                            sum += t;
                        }
                    }
                }
                if let Some(t) = sum.try_normalize() {
                    texels[(y * n + x) as usize] = Some(t);
                    grew = true;
                }
            }
        }
        if !grew {
            break;
        }
    }
    texels.iter().map(|t| t.unwrap_or(DVec3::Z)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pads_by_the_pass_count_and_fills_the_rest_flat() {
        let size = 9;
        let mut t = vec![None; 81];
        let tilt = DVec3::new(0.6, 0.0, 0.8);
        t[4 * 9 + 4] = Some(tilt);
        let out = dilate(&mut t, size, 2);
        // Two passes reach a 5×5 square around the centre, with the island's own normal.
        for y in 0..9i32 {
            for x in 0..9i32 {
                let inside = (x - 4).abs() <= 2 && (y - 4).abs() <= 2;
                let want = if inside { tilt } else { DVec3::Z };
                assert!((out[(y * 9 + x) as usize] - want).length() < 1e-12, "({x}, {y})");
            }
        }
    }
}
