//! The metrics. FLIP comes from `nv-flip` (NVIDIA's reference C++); SSIM (`ssim.rs`), VTK's
//! Lab SSIM (`vtk_ssim.rs`), the per-pixel and the fuzzy comparisons are written here.

use image::{Rgb, RgbImage};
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

/// FLIP error map, pooled; `extra` are further percentiles (0..100) to report.
pub fn flip(expected: &RgbImage, actual: &RgbImage, ppd: f32, extra: &[f64]) -> (FlipFigures, RgbImage) {
    let (w, h) = expected.dimensions();
    let reference = nv_flip::FlipImageRgb8::with_data(w, h, expected.as_raw());
    let test = nv_flip::FlipImageRgb8::with_data(w, h, actual.as_raw());
    let errors = nv_flip::flip(reference, test, ppd);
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

/// SSIM results (Wang et al. 2004, as scikit-image computes it: [`super::ssim`]).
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
}
