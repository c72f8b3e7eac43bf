//! The metrics. FLIP comes from `nv-flip` (NVIDIA's reference C++); SSIM (`ssim.rs`), VTK's
//! Lab SSIM (`vtk_ssim.rs`), the per-pixel and the fuzzy comparisons are written here.

use image::{Rgb, RgbImage};
use rayon::prelude::*;
use serde::Serialize;

use super::output::heat;

/// FLIP results; per-pixel errors are 0..1.
#[derive(Clone, Debug, Serialize)]
pub struct FlipFigures {
    /// Mean FLIP error over the image.
    pub mean: f64,
    /// FLIP's weighted percentiles (its own pooling).
    pub p50: f64,
    /// Weighted 95th percentile.
    pub p95: f64,
    /// Weighted 99th percentile.
    pub p99: f64,
    /// Further weighted percentiles asked for with `--percentile`: (percentile, value).
    pub extra: Vec<(f64, f64)>,
}

/// The side of a FLIP tile's interior; images up to two tiles' area run in one call.
const FLIP_TILE: u32 = 512;

/// How far FLIP reads around a pixel at `ppd`, from nv-flip's own formulas (`sharedflip.h`,
/// `image.h`): its spatial filters reach ⌈3·√(b/(2π²))·ppd⌉ with the largest scale b = 0.04,
/// its edge and point filters ⌈3·½·0.082·ppd⌉ (10 and 9 pixels at 67 ppd). The final error at
/// a pixel combines the two at that pixel, so the larger one is the reach; two pixels more
/// cover rounding in the C++'s own computation of the radii.
fn flip_reach(ppd: f32) -> u32 {
    let pi_sq = std::f32::consts::PI * std::f32::consts::PI;
    let spatial = (3.0 * (0.04f32 / (2.0 * pi_sq)).sqrt() * ppd).ceil();
    let feature = (3.0 * 0.5 * 0.082 * ppd).ceil();
    spatial.max(feature) as u32 + 2
}

/// FLIP's per-pixel errors of one region (x0, y0, w, h) of the images, by nv-flip on its own.
fn flip_region(expected: &RgbImage, actual: &RgbImage, (x0, y0, w, h): (u32, u32, u32, u32), ppd: f32) -> Vec<f32> {
    let crop = |img: &RgbImage| image::imageops::crop_imm(img, x0, y0, w, h).to_image().into_raw();
    let reference = nv_flip::FlipImageRgb8::with_data(w, h, &crop(expected));
    let test = nv_flip::FlipImageRgb8::with_data(w, h, &crop(actual));
    nv_flip::flip(reference, test, ppd).to_vec()
}

/// FLIP's per-pixel errors of the whole image, on all cores. nv-flip's C++ is written for
/// OpenMP but built without it (one thread), so the image is cut into tiles with a halo as
/// wide as FLIP's reach, each tile is run through nv-flip on its own (rayon), and the tiles'
/// interiors are put together. A pixel's error only reads pixels within the reach, so every
/// error is the one the whole image gives (`tests` checks it bit for bit).
fn flip_errors(expected: &RgbImage, actual: &RgbImage, ppd: f32) -> Vec<f32> {
    let (w, h) = expected.dimensions();
    if (w as u64) * (h as u64) <= 2 * (FLIP_TILE as u64).pow(2) {
        return flip_region(expected, actual, (0, 0, w, h), ppd);
    }
    let reach = flip_reach(ppd);
    let tiles: Vec<(u32, u32)> = (0..h.div_ceil(FLIP_TILE)).flat_map(|ty| (0..w.div_ceil(FLIP_TILE)).map(move |tx| (tx * FLIP_TILE, ty * FLIP_TILE))).collect();
    let parts: Vec<((u32, u32), Vec<f32>, (u32, u32, u32, u32))> = tiles
        .into_par_iter()
        .map(|(x, y)| {
            let (x1, y1) = ((x + FLIP_TILE).min(w), (y + FLIP_TILE).min(h));
            let (hx0, hy0) = (x.saturating_sub(reach), y.saturating_sub(reach));
            let (hx1, hy1) = ((x1 + reach).min(w), (y1 + reach).min(h));
            let region = (hx0, hy0, hx1 - hx0, hy1 - hy0);
            ((x, y), flip_region(expected, actual, region, ppd), (x1, y1, hx0, hy0))
        })
        .collect();
    let mut out = vec![0.0f32; (w * h) as usize];
    for ((x, y), errors, (x1, y1, hx0, hy0)) in parts {
        let rw = (((x1 + reach).min(w)) - hx0) as usize;
        for row in y..y1 {
            let src = (row - hy0) as usize * rw + (x - hx0) as usize;
            let dst = (row * w + x) as usize;
            out[dst..dst + (x1 - x) as usize].copy_from_slice(&errors[src..src + (x1 - x) as usize]);
        }
    }
    out
}

/// FLIP error map, pooled; `extra` are further percentiles (0..100) to report.
pub fn flip(expected: &RgbImage, actual: &RgbImage, ppd: f32, extra: &[f64]) -> (FlipFigures, RgbImage) {
    let (w, h) = expected.dimensions();
    let errors = nv_flip::FlipImageFloat::with_data(w, h, &flip_errors(expected, actual, ppd));
    let magma = errors.apply_color_lut(&nv_flip::magma_lut());
    let map = RgbImage::from_raw(w, h, magma.to_vec()).expect("FLIP's map has the input's size");
    let pool = nv_flip::FlipPool::from_image(&errors);
    let pct = |p: f64| pool.get_weighted_percentile(p / 100.0);
    let f = FlipFigures {
        mean: pool.mean() as f64,
        p50: pct(50.0),
        p95: pct(95.0),
        p99: pct(99.0),
        extra: extra.iter().map(|&p| (p, pct(p))).collect(),
    };
    (f, map)
}

/// SSIM results (Wang et al. 2004, as scikit-image computes it: [`mod@super::ssim`]).
#[derive(Clone, Debug, Serialize)]
pub struct SsimFigures {
    /// Mean SSIM over the channels; 1 for identical images.
    pub ssim: f64,
    /// 1 − `ssim`, the figure held against the threshold.
    pub one_minus_ssim: f64,
    /// Mean SSIM of R, G and B.
    pub channels: [f64; 3],
}

/// The heat map of 1 − SSIM, the worst of three channel maps per pixel.
fn ssim_heat(w: u32, h: u32, maps: &[Vec<f64>; 3]) -> RgbImage {
    RgbImage::from_fn(w, h, |x, y| {
        let i = (y * w + x) as usize;
        let worst = maps.iter().map(|m| 1.0 - m[i]).fold(0.0, f64::max);
        heat(worst.clamp(0.0, 1.0))
    })
}

/// Mean SSIM of the RGB images (each side at least [`super::ssim::MIN_SIDE`]), and a heat map
/// of 1 − SSIM (worst channel).
pub fn ssim(expected: &RgbImage, actual: &RgbImage) -> (SsimFigures, RgbImage) {
    let s = super::ssim::ssim(expected, actual);
    let map = ssim_heat(expected.width(), expected.height(), &s.maps);
    (SsimFigures { ssim: s.mean, one_minus_ssim: 1.0 - s.mean, channels: s.channels }, map)
}

/// VTK's Lab SSIM and f3d's tight error (each side at least [`super::vtk_ssim::MIN_SIDE`]),
/// and a heat map of 1 − SSIM (worst of L, a, b).
pub fn vtk_ssim(expected: &RgbImage, actual: &RgbImage) -> (super::vtk_ssim::VtkSsim, RgbImage) {
    let s = super::vtk_ssim::vtk_ssim(expected, actual);
    let map = ssim_heat(expected.width(), expected.height(), &s.maps);
    (s, map)
}

/// Per-pixel absolute-difference results; differences are 0..1 (1 is 255 levels).
#[derive(Clone, Debug, Serialize)]
pub struct AbsFigures {
    /// Largest per-channel difference, 0..1.
    pub max: f64,
    /// Root-mean-square difference over every channel of every pixel, 0..1.
    pub rmse: f64,
    /// In dB; infinite (serialised as null) for identical images.
    pub psnr: Option<f64>,
    /// The per-channel tolerance used, 0..1.
    pub pixel_tolerance: f64,
    /// Pixels with some channel more than `pixel_tolerance` off.
    pub failing_fraction: f64,
}

fn max_channel_diff(a: &Rgb<u8>, b: &Rgb<u8>) -> u8 {
    (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap_or(0)
}

/// Per-channel absolute difference, and a heat map of each pixel's largest channel difference.
pub fn abs(expected: &RgbImage, actual: &RgbImage, tolerance: f64) -> (AbsFigures, RgbImage) {
    let (w, h) = expected.dimensions();
    let mut out = RgbImage::new(w, h);
    let (mut max, mut sq, mut failing) = (0u8, 0u64, 0usize);
    let limit = (tolerance * 255.0).round() as u8;
    for ((e, a), o) in expected.pixels().zip(actual.pixels()).zip(out.pixels_mut()) {
        for c in 0..3 {
            let d = e[c].abs_diff(a[c]) as u64;
            sq += d * d;
        }
        let d = max_channel_diff(e, a);
        max = max.max(d);
        if d > limit {
            failing += 1;
        }
        *o = heat(d as f64 / 255.0);
    }
    let n = (w as u64 * h as u64).max(1);
    let rmse = (sq as f64 / (3 * n) as f64).sqrt() / 255.0;
    let psnr = (rmse > 0.0).then(|| 20.0 * (1.0 / rmse).log10());
    let f = AbsFigures { max: max as f64 / 255.0, rmse, psnr, pixel_tolerance: tolerance, failing_fraction: failing as f64 / n as f64 };
    (f, out)
}

/// Results of [`fuzzy`].
#[derive(Clone, Debug, Serialize)]
pub struct FuzzyFigures {
    /// Largest remaining per-channel difference after forgiving one-pixel shifts, 0..1.
    pub max: f64,
    /// The per-channel tolerance used, 0..1.
    pub pixel_tolerance: f64,
    /// Fraction of pixels whose remaining difference exceeds `pixel_tolerance`.
    pub failing_fraction: f64,
}

/// Like VK-GL-CTS `fuzzyCompare`: each pixel is compared with the best match in the other
/// image's 3×3 neighbourhood, both ways, so edges that moved by a pixel are forgiven while a
/// changed colour is not.
pub fn fuzzy(expected: &RgbImage, actual: &RgbImage, tolerance: f64) -> (FuzzyFigures, RgbImage) {
    let (w, h) = expected.dimensions();
    let best = |from: &RgbImage, to: &RgbImage, x: u32, y: u32| -> u8 {
        let p = from.get_pixel(x, y);
        let mut best = u8::MAX;
        for dy in -1i64..=1 {
            for dx in -1i64..=1 {
                let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                    continue;
                }
                best = best.min(max_channel_diff(p, to.get_pixel(nx as u32, ny as u32)));
            }
        }
        best
    };
    let limit = (tolerance * 255.0).round() as u8;
    let mut out = RgbImage::new(w, h);
    let (mut max, mut failing) = (0u8, 0usize);
    for y in 0..h {
        for x in 0..w {
            let d = best(expected, actual, x, y).max(best(actual, expected, x, y));
            max = max.max(d);
            if d > limit {
                failing += 1;
            }
            out.put_pixel(x, y, heat(d as f64 / 255.0));
        }
    }
    let n = (w as u64 * h as u64).max(1) as f64;
    (FuzzyFigures { max: max as f64 / 255.0, pixel_tolerance: tolerance, failing_fraction: failing as f64 / n }, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fuzzy_forgives_a_one_pixel_shift_but_abs_does_not() {
        let edge = |at: u32| RgbImage::from_fn(16, 16, |x, _| if x < at { Rgb([0, 0, 0]) } else { Rgb([255, 255, 255]) });
        let (a, b) = (edge(8), edge(9));
        assert!(abs(&a, &b, 5.0 / 255.0).0.failing_fraction > 0.05);
        assert_eq!(fuzzy(&a, &b, 5.0 / 255.0).0.failing_fraction, 0.0);
        let grey = RgbImage::from_pixel(16, 16, Rgb([128, 128, 128]));
        assert_eq!(fuzzy(&a, &grey, 5.0 / 255.0).0.failing_fraction, 1.0);
    }

    /// Tiles with their halo give every pixel the error of the whole image, bit for bit, on an
    /// image of several tiles whose sides are not multiples of the tile.
    #[test]
    fn tiled_flip_is_the_whole_images_flip() {
        let (w, h) = (1100, 800);
        let mut s = 7u32;
        let mut next = || {
            s = s.wrapping_mul(1664525).wrapping_add(1013904223);
            (s >> 24) as u8
        };
        let a = RgbImage::from_fn(w, h, |x, y| Rgb([((x * 3 + y) % 256) as u8, ((y * 5) % 256) as u8, ((x ^ y) % 256) as u8]));
        let b = RgbImage::from_fn(w, h, |x, y| {
            let p = a.get_pixel(x, y);
            Rgb([p[0].saturating_add(next() % 24), p[1], p[2].saturating_sub(next() % 16)])
        });
        let whole = flip_region(&a, &b, (0, 0, w, h), 67.0);
        let tiled = flip_errors(&a, &b, 67.0);
        let worst = whole.iter().zip(&tiled).map(|(p, q)| (p - q).abs()).fold(0.0f32, f32::max);
        assert_eq!(worst, 0.0, "tiles differ from the whole image by up to {worst}");
        assert!(flip_reach(67.0) >= 11, "{}", flip_reach(67.0));
    }
}
