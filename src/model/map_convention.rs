//! A guess at a normal map's green convention from the height map beside it. A tangent-space
//! normal is (−∂h/∂u, −∂h/∂v, 1) normalised: its red follows −∂h/∂u whatever the convention,
//! its green follows −∂h/∂v for OpenGL-style (+y) maps and +∂h/∂v for DirectX-style (−y)
//! ones. Where red agrees with the heights and green disagrees with the convention the
//! material reads, the map was most likely made for the other one, and a warning says so.
//! Only a warning: a painted normal map need not match its height map at all.

use super::{Material, NormalSpace, TextureSource};
use crate::asset::image::{TexelImage, Texels};

/// Texels sampled along each axis at most: the guess needs the sign of a sum, not every texel.
const SAMPLES: usize = 256;

/// How much stronger (in correlation) red's agreement must be than noise for a guess: the
/// sums are compared to their own total magnitude.
const CLEAR: f64 = 0.2;

/// Warns when `m`'s tangent-space normal map and its height map disagree in the sign of green.
pub(crate) fn warn_if_green_disagrees(m: &Material) {
    let (Some(n), Some(b)) = (&m.normal_map, &m.bump_map) else { return };
    if n.space != NormalSpace::Tangent {
        return;
    }
    let (TextureSource::Image { path: np, image: ni }, TextureSource::Image { image: hi, .. }) = (&n.texture.source, &b.texture.source) else {
        return;
    };
    let Some((x, y)) = correlations(ni, hi) else { return };
    // Heights stored upside down (a negative scale) turn both slopes around.
    let flip = if b.scale < 0.0 { -1.0 } else { 1.0 };
    let (x, y) = (x * flip, y * flip * n.green as f64);
    if x > CLEAR && y < -CLEAR {
        let (looks, set) = if n.green > 0.0 { ("DirectX-style (−y)", "-y") } else { ("OpenGL-style (+y)", "+y") };
        log::warn!(
            "{}: the normal map of material `{}` looks {looks}: its red follows the height map's slope (correlation {x:.2}) but its green runs against it ({y:.2}); if it is, set `normal_map = {{ y = \"{set}\" }}` for this material",
            np.display(),
            m.name
        );
    }
}

/// The normalised correlations of the normal map's red with −∂h/∂x and of its green with
/// −∂h/∂v (+y convention; rows run down, so −∂h/∂v is +∂h/∂row), sampling the height map at
/// each sampled normal texel's position. `None` when either is flat there.
fn correlations(normal: &TexelImage, height: &TexelImage) -> Option<(f64, f64)> {
    let (nw, nh) = (normal.width as usize, normal.height as usize);
    let (hw, hh) = (height.width as usize, height.height as usize);
    if hw < 3 || hh < 3 {
        return None;
    }
    let h = |x: usize, y: usize| texel(height, x.min(hw - 1), y.min(hh - 1))[0];
    let mut sums = [0f64; 2];
    let mut norms = [0f64; 4];
    let step = |n: usize| (n / SAMPLES).max(1);
    for y in (0..nh).step_by(step(nh)) {
        for x in (0..nw).step_by(step(nw)) {
            let (hx, hy) = ((x * hw / nw).clamp(1, hw - 2), (y * hh / nh).clamp(1, hh - 2));
            let dx = -(h(hx + 1, hy) - h(hx - 1, hy));
            let dv = h(hx, hy + 1) - h(hx, hy - 1);
            let t = texel(normal, x, y);
            let (r, g) = (t[0] * 2.0 - 1.0, t[1] * 2.0 - 1.0);
            sums[0] += dx * r;
            sums[1] += dv * g;
            norms[0] += dx * dx;
            norms[1] += r * r;
            norms[2] += dv * dv;
            norms[3] += g * g;
        }
    }
    let (nx, ny) = ((norms[0] * norms[1]).sqrt(), (norms[2] * norms[3]).sqrt());
    (nx > 0.0 && ny > 0.0).then(|| (sums[0] / nx, sums[1] / ny))
}

/// Texel (x, y) as 0..1 values.
fn texel(img: &TexelImage, x: usize, y: usize) -> [f64; 4] {
    let i = (y * img.width as usize + x) * 4;
    match &img.texels {
        Texels::Rgba8(t) => std::array::from_fn(|c| t[i + c] as f64 / 255.0),
        Texels::Rgba32F(t) => std::array::from_fn(|c| t[i + c] as f64),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{bump_map::height_bumps, normal_map::bump_map};

    #[test]
    fn an_opengl_map_agrees_and_its_green_flipped_does_not() {
        let (normal, height) = (bump_map(64, 4), height_bumps(64, 4));
        let (x, y) = correlations(&normal, &height).unwrap();
        assert!(x > 0.5 && y > 0.5, "{x} {y}");
        let mut flipped = normal.clone();
        let Texels::Rgba8(t) = &mut flipped.texels else { panic!() };
        t.chunks_exact_mut(4).for_each(|p| p[1] = 255 - p[1]);
        let (x, y) = correlations(&flipped, &height).unwrap();
        assert!(x > 0.5 && y < -0.5, "{x} {y}");
    }
}
