//! The analytic bump grid the normal-map, bump and displacement tests and charts measure
//! against: `cells`² hemispheres, with their exact heights and normals and the textures made
//! from them (a normal map and a height map, laid out like image files). A generator: the
//! texture sources `normal_bumps` and `height_bumps` are these.

use crate::asset::image::{TexelImage, Texels};

/// The height of the bump grid at (u, v): `cells`² hemispheres of radius 0.4 cell, in units
/// of a cell (so a bump's top is 0.4 high), zero between them.
pub fn bump_height(u: f64, v: f64, cells: u32) -> f64 {
    let (x, y) = ((u * cells as f64).rem_euclid(1.0) - 0.5, (v * cells as f64).rem_euclid(1.0) - 0.5);
    let r2 = 0.16 - x * x - y * y;
    if r2 > 0.0 { r2.sqrt() } else { 0.0 }
}

/// The exact tangent-space normal of the bump grid at (u, v): (−∂h/∂x, −∂h/∂y, 1),
/// normalised, with h and x, y all in cell units, so the slope holds at any scale as long as
/// the surface's UV square is square in world units.
pub fn bump_normal(u: f64, v: f64, cells: u32) -> [f64; 3] {
    let (x, y) = ((u * cells as f64).rem_euclid(1.0) - 0.5, (v * cells as f64).rem_euclid(1.0) - 0.5);
    let h = bump_height(u, v, cells);
    if h <= 0.0 {
        return [0.0, 0.0, 1.0];
    }
    // h = sqrt(0.16 − x² − y²): ∂h/∂x = −x / h.
    let n = [x / h, y / h, 1.0];
    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    [n[0] / l, n[1] / l, n[2] / l]
}

/// The bump grid as a `size`² RGBA8 normal map, rows from the top (v = 1) like an image file,
/// so the default `flip_y` puts it the right way up; each texel is its centre's exact normal.
pub fn bump_map(size: u32, cells: u32) -> TexelImage {
    let mut rgba = Vec::with_capacity((size * size * 4) as usize);
    for y in 0..size {
        for x in 0..size {
            let (u, v) = ((x as f64 + 0.5) / size as f64, 1.0 - (y as f64 + 0.5) / size as f64);
            let n = bump_normal(u, v, cells);
            rgba.extend(n.iter().map(|c| ((c * 0.5 + 0.5) * 255.0).round() as u8));
            rgba.push(255);
        }
    }
    TexelImage { width: size, height: size, texels: Texels::Rgba8(rgba) }
}

/// The bump grid of [`bump_height`] as heights, stored as h / 0.4 (a bump's
/// top is 1), `size`² grey texels, rows from the top like a file.
pub fn height_bumps(size: u32, cells: u32) -> TexelImage {
    let mut rgba = Vec::with_capacity((size * size * 4) as usize);
    for y in 0..size {
        for x in 0..size {
            let (u, v) = ((x as f64 + 0.5) / size as f64, 1.0 - (y as f64 + 0.5) / size as f64);
            let h = (bump_height(u, v, cells) / 0.4 * 255.0).round() as u8;
            rgba.extend([h, h, h, 255]);
        }
    }
    TexelImage { width: size, height: size, texels: Texels::Rgba8(rgba) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bumps_are_hemispheres_and_flat_between() {
        assert!((bump_height(0.5, 0.5, 1) - 0.4).abs() < 1e-12);
        assert_eq!(bump_height(0.02, 0.02, 1), 0.0);
        assert_eq!(bump_normal(0.5, 0.5, 1), [0.0, 0.0, 1.0]);
        // Right of a bump's centre the surface falls towards +u: the normal leans to +x.
        let n = bump_normal(0.7, 0.5, 1);
        assert!(n[0] > 0.3 && n[1].abs() < 1e-12, "{n:?}");
        // Above the centre (+v) it leans to +y.
        assert!(bump_normal(0.5, 0.7, 1)[1] > 0.3);
        let img = bump_map(8, 1);
        let Texels::Rgba8(t) = img.texels else { panic!() };
        // Row 0 is the top (v near 1): a texel above centre leans +y, green above 128.
        let at = |x: usize, y: usize| &t[(y * 8 + x) * 4..][..4];
        assert!(at(4, 2)[1] > 150, "{:?}", at(4, 2));
        assert!(at(4, 5)[1] < 110, "{:?}", at(4, 5));
    }
}
