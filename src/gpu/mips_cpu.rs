//! Mip levels on the CPU: the fallback when a format cannot be blitted, and the references
//! the blit chain is checked against.
//!
//! Written by hand: no image crate offers the exact Vulkan `vkCmdBlitImage` LINEAR filter
//! (needed to verify NPOT levels) or sRGB-correct area-weighted box reduction.

/// How texel bytes encode colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// 8-bit linear values.
    Unorm8,
    /// sRGB transfer on RGB, linear alpha: filtering must happen on decoded values.
    Srgb8,
    /// 32-bit floats, linear.
    Float32,
    /// 16-bit floats, linear (the HDR cube-map format: linear filtering and blits are
    /// mandatory for it, unlike 32-bit floats).
    Float16,
}

use crate::color::{linear_to_srgb, srgb_to_linear};

/// Texel bytes to linear RGBA f32.
pub fn decode(bytes: &[u8], enc: Encoding) -> Vec<f32> {
    match enc {
        Encoding::Float32 => bytes.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect(),
        Encoding::Float16 => bytes.chunks_exact(2).map(|b| half::f16::from_le_bytes([b[0], b[1]]).to_f32()).collect(),
        Encoding::Unorm8 => bytes.iter().map(|&b| b as f32 / 255.0).collect(),
        Encoding::Srgb8 => bytes
            .iter()
            .enumerate()
            .map(|(i, &b)| if i % 4 == 3 { b as f32 / 255.0 } else { srgb_to_linear(b as f32 / 255.0) })
            .collect(),
    }
}

/// Linear RGBA f32 back to texel bytes, rounding to nearest.
pub fn encode(values: &[f32], enc: Encoding) -> Vec<u8> {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    match enc {
        Encoding::Float32 => values.iter().flat_map(|v| v.to_le_bytes()).collect(),
        Encoding::Float16 => values.iter().flat_map(|&v| half::f16::from_f32(v).to_le_bytes()).collect(),
        Encoding::Unorm8 => values.iter().map(|&v| q(v)).collect(),
        Encoding::Srgb8 => values.iter().enumerate().map(|(i, &v)| if i % 4 == 3 { q(v) } else { q(linear_to_srgb(v)) }).collect(),
    }
}

/// A side of mip `level`: `max(1, d >> level)`.
pub fn level_size(d: u32, level: u32) -> u32 {
    (d >> level).max(1)
}

/// Levels in a full 2D chain down to 1×1.
pub fn level_count(w: u32, h: u32) -> u32 {
    32 - w.max(h).max(1).leading_zeros()
}

/// One area-weighted box reduction of linear RGBA: each output texel is the exact average of
/// the source area it covers (a 2×2 average for even sizes).
pub fn box_reduce(src: &[f32], sw: u32, sh: u32, dw: u32, dh: u32) -> Vec<f32> {
    box_reduce3(src, [sw, sh, 1], [dw, dh, 1])
}

/// The source texels along one axis that destination texel `i` covers, with their weights.
fn footprint(i: u32, s: u32, d: u32) -> impl Iterator<Item = (u32, f64)> {
    let f = s as f64 / d as f64;
    let (a, b) = (i as f64 * f, (i + 1) as f64 * f);
    (a.floor() as u32..(b.ceil() as u32).min(s)).map(move |t| (t, (b.min(t as f64 + 1.0) - a.max(t as f64)).max(0.0)))
}

/// [`box_reduce`] in three dimensions: the exact volume average, for 3D mip levels.
pub fn box_reduce3(src: &[f32], s: [u32; 3], d: [u32; 3]) -> Vec<f32> {
    let mut out = vec![0.0f32; (d[0] * d[1] * d[2] * 4) as usize];
    for z in 0..d[2] {
        for y in 0..d[1] {
            for x in 0..d[0] {
                let mut acc = [0.0f64; 4];
                let mut total = 0.0;
                for (sz, wz) in footprint(z, s[2], d[2]) {
                    for (sy, wy) in footprint(y, s[1], d[1]) {
                        for (sx, wx) in footprint(x, s[0], d[0]) {
                            let w = wx * wy * wz;
                            let at = (((sz * s[1] + sy) * s[0] + sx) * 4) as usize;
                            for c in 0..4 {
                                acc[c] += w * src[at + c] as f64;
                            }
                            total += w;
                        }
                    }
                }
                let at = (((z * d[1] + y) * d[0] + x) * 4) as usize;
                for c in 0..4 {
                    out[at + c] = (acc[c] / total) as f32;
                }
            }
        }
    }
    out
}

/// `vkCmdBlitImage` with `VK_FILTER_LINEAR` over whole levels, as the spec defines it: each
/// destination texel centre maps to a source coordinate, sampled bilinearly with edge clamping.
pub fn blit_linear(src: &[f32], sw: u32, sh: u32, dw: u32, dh: u32) -> Vec<f32> {
    let mut out = vec![0.0f32; (dw * dh * 4) as usize];
    let at = |x: i64, y: i64, c: usize| {
        let x = x.clamp(0, sw as i64 - 1) as u32;
        let y = y.clamp(0, sh as i64 - 1) as u32;
        src[((y * sw + x) * 4) as usize + c] as f64
    };
    for y in 0..dh {
        let v = (y as f64 + 0.5) * sh as f64 / dh as f64 - 0.5;
        let (y0, ty) = (v.floor() as i64, v - v.floor());
        for x in 0..dw {
            let u = (x as f64 + 0.5) * sw as f64 / dw as f64 - 0.5;
            let (x0, tx) = (u.floor() as i64, u - u.floor());
            for c in 0..4 {
                let top = at(x0, y0, c) * (1.0 - tx) + at(x0 + 1, y0, c) * tx;
                let bottom = at(x0, y0 + 1, c) * (1.0 - tx) + at(x0 + 1, y0 + 1, c) * tx;
                out[((y * dw + x) * 4) as usize + c] = (top * (1.0 - ty) + bottom * ty) as f32;
            }
        }
    }
    out
}

/// Every level after 0, from level-0 bytes, by `reduce` (`box_reduce` or `blit_linear`),
/// each level made from the one above, like the GPU chain.
pub fn chain(level0: &[u8], w: u32, h: u32, enc: Encoding, reduce: fn(&[f32], u32, u32, u32, u32) -> Vec<f32>) -> Vec<Vec<u8>> {
    let mut levels = Vec::new();
    let mut cur = decode(level0, enc);
    for l in 1..level_count(w, h) {
        let (pw, ph) = (level_size(w, l - 1), level_size(h, l - 1));
        let next = reduce(&cur, pw, ph, level_size(w, l), level_size(h, l));
        // Each level is stored in the texture's format, and the next is made from what was stored.
        let bytes = encode(&next, enc);
        cur = decode(&bytes, enc);
        levels.push(bytes);
    }
    levels
}

/// Every level after 0 of a `w`×`h`×`d` volume by [`box_reduce3`], each from the one above.
pub fn chain_volume(level0: &[u8], w: u32, h: u32, d: u32, enc: Encoding) -> Vec<Vec<u8>> {
    let mut levels = Vec::new();
    let mut cur = decode(level0, enc);
    let size = |l: u32| [level_size(w, l), level_size(h, l), level_size(d, l)];
    let count = 32 - w.max(h).max(d).max(1).leading_zeros();
    for l in 1..count {
        let bytes = encode(&box_reduce3(&cur, size(l - 1), size(l)), enc);
        cur = decode(&bytes, enc);
        levels.push(bytes);
    }
    levels
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_sizes() {
        assert_eq!(level_count(1, 1), 1);
        assert_eq!(level_count(64, 64), 7);
        assert_eq!(level_count(5, 3), 3);
        assert_eq!(level_count(1, 300), 9);
        assert_eq!((level_size(5, 2), level_size(3, 2)), (1, 1));
    }

    #[test]
    fn srgb_checker_averages_in_linear_space() {
        // 2x2 black/white: the average of 0 and 1 in linear light is sRGB ~188, not 128.
        let px = |v: u8| [v, v, v, 255];
        let level0: Vec<u8> = [px(0), px(255), px(255), px(0)].concat();
        let l1 = &chain(&level0, 2, 2, Encoding::Srgb8, box_reduce)[0];
        assert!((187..=189).contains(&l1[0]), "{l1:?}");
        let l1 = &chain(&level0, 2, 2, Encoding::Unorm8, box_reduce)[0];
        assert!((127..=128).contains(&l1[0]), "{l1:?}");
    }

    #[test]
    fn volume_reduction_averages_slices() {
        // 2x1x2: two slices of two texels; one level down is their mean.
        let src: Vec<f32> = [0.0, 0.2, 0.4, 1.0].iter().flat_map(|&v| [v, v, v, 1.0]).collect();
        let out = box_reduce3(&src, [2, 1, 2], [1, 1, 1]);
        assert!((out[0] - 0.4).abs() < 1e-6 && (out[3] - 1.0).abs() < 1e-6, "{out:?}");
        assert_eq!(chain_volume(&[0u8; 4 * 4 * 2 * 8], 4, 2, 8, Encoding::Unorm8).len(), 3);
    }

    #[test]
    fn blit_of_even_halving_is_a_box() {
        let src: Vec<f32> = (0..4 * 4 * 4).map(|i| (i % 7) as f32 / 7.0).collect();
        let a = blit_linear(&src, 4, 4, 2, 2);
        let b = box_reduce(&src, 4, 4, 2, 2);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-6);
        }
    }
}
