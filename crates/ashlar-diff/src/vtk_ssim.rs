//! f3d's image comparison: VTK's `vtkImageSSIM` in Lab space and the "tight" error of its
//! `ComputeErrorMetrics`, so that f3d's `--reference-threshold` values mean the same here.
//!
//! As VTK 9.7 does it (`Imaging/Core/vtkImageSSIM.cxx`, `Common/Core/vtkMath.cxx`):
//! - 8-bit values scaled by 1/255, then `vtkMath::RGBToXYZ` (the sRGB curve, the D65 matrix with
//!   4-digit coefficients) and `XYZToLab` (white 0.9505, 1, 1.089; the 0.008856 / 7.787 knee);
//! - per pixel and channel, the mean, variance and covariance of the pixels within a circle of
//!   radius 6 (|d|² ≤ 36), with uniform weights, cut at the image border, in two passes;
//! - SSIM = (2·μ₁μ₂ + C1)(2·σ₁₂ + C2) / ((μ₁² + μ₂² + C1)(σ₁² + σ₂² + C2)), with
//!   `SetInputToLab`'s constants C1 = (100, 650.25, 650.25), C2 = (900, 5852.25, 5852.25);
//! - over every pixel, per channel: the Minkowski-1 and -2 means of 1 − SSIM, and the 1- and
//!   2-Wasserstein distances of the SSIM histogram (200 bins over [−1, 1]) from all-ones;
//!   tight = the largest of the channels' Minkowski-2 and 2-Wasserstein, loose the same for 1.
//!
//! The patch sums are direct (113 pixels), not running sums, to keep VTK's arithmetic.

use image::RgbImage;
use rayon::prelude::*;

/// The patch radius VTK uses by default (and f3d keeps).
pub const PATCH_RADIUS: i64 = 6;

/// The smallest side accepted: the patch's diameter.
pub const MIN_SIDE: u32 = 2 * PATCH_RADIUS as u32 + 1;

/// `SetInputToLab`'s (C1, C2) per channel: (L, a, b).
const C: [[f64; 2]; 3] = [[100.0, 900.0], [650.25, 5852.25], [650.25, 5852.25]];

/// Histogram bins over [−1, 1] for the Wasserstein distances.
const BINS: usize = 200;

/// `vtkMath::RGBToLab` on 8-bit sRGB scaled to 0..1.
pub fn lab(p: [u8; 3]) -> [f64; 3] {
    let lin = |c: u8| {
        let c = c as f64 / 255.0;
        if c > 0.04045 { ((c + 0.055) / 1.055).powf(2.4) } else { c / 12.92 }
    };
    let (r, g, b) = (lin(p[0]), lin(p[1]), lin(p[2]));
    let x = r * 0.4124 + g * 0.3576 + b * 0.1805;
    let y = r * 0.2126 + g * 0.7152 + b * 0.0722;
    let z = r * 0.0193 + g * 0.1192 + b * 0.9505;
    let f = |v: f64| if v > 0.008856 { v.powf(1.0 / 3.0) } else { 7.787 * v + 16.0 / 116.0 };
    let (fx, fy, fz) = (f(x / 0.9505), f(y / 1.0), f(z / 1.089));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// The figures of one comparison.
#[derive(Clone, Debug, serde::Serialize)]
pub struct VtkSsim {
    /// max over channels of Minkowski-2 and 2-Wasserstein: f3d's error.
    pub tight: f64,
    /// The same with Minkowski-1 and 1-Wasserstein.
    pub loose: f64,
    /// Per channel (L, a, b): Minkowski-1 mean of 1 − SSIM.
    pub minkowski1: [f64; 3],
    /// Minkowski-2.
    pub minkowski2: [f64; 3],
    /// 1-Wasserstein distance from perfect.
    pub wasserstein1: [f64; 3],
    /// 2-Wasserstein.
    pub wasserstein2: [f64; 3],
    /// Each channel's SSIM map, row-major.
    #[serde(skip)]
    pub maps: [Vec<f64>; 3],
}

/// One channel's map.
fn channel_map(a: &[f64], b: &[f64], w: usize, h: usize, c: [f64; 2]) -> Vec<f64> {
    let r = PATCH_RADIUS;
    let offsets: Vec<(i64, i64)> = (-r..=r).flat_map(|dy| (-r..=r).map(move |dx| (dx, dy))).filter(|(dx, dy)| dx * dx + dy * dy <= r * r).collect();
    let mut out = vec![0.0; w * h];
    out.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        let mut idx = Vec::with_capacity(offsets.len());
        let inner_row = (r as usize..h.saturating_sub(r as usize)).contains(&y);
        for (x, o) in row.iter_mut().enumerate() {
            idx.clear();
            if inner_row && (r as usize..w.saturating_sub(r as usize)).contains(&x) {
                // The whole patch is inside: the same offsets, in the same order, unchecked.
                idx.extend(offsets.iter().map(|&(dx, dy)| ((y as i64 + dy) as usize) * w + (x as i64 + dx) as usize));
            } else {
                idx.extend(offsets.iter().filter_map(|&(dx, dy)| {
                    let (u, v) = (x as i64 + dx, y as i64 + dy);
                    ((0..w as i64).contains(&u) && (0..h as i64).contains(&v)).then_some(v as usize * w + u as usize)
                }));
            }
            let n = idx.len() as f64;
            let (m1, m2) = (idx.iter().map(|&i| a[i]).sum::<f64>() / n, idx.iter().map(|&i| b[i]).sum::<f64>() / n);
            let (mut v1, mut v2, mut cov) = (0.0, 0.0, 0.0);
            for &i in &idx {
                let (d1, d2) = (a[i] - m1, b[i] - m2);
                v1 += d1 * d1;
                v2 += d2 * d2;
                cov += d1 * d2;
            }
            let (v1, v2, cov) = (v1 / n, v2 / n, cov / n);
            *o = (2.0 * (m1 * m2) + c[0]) * (2.0 * cov + c[1]) / ((m1 * m1 + m2 * m2 + c[0]) * (v1 + v2 + c[1]));
        }
    });
    out
}

/// (Minkowski-1, Minkowski-2) of 1 − SSIM over `map`.
fn minkowski(map: &[f64]) -> (f64, f64) {
    let n = map.len() as f64;
    let m1 = map.iter().map(|s| 1.0 - s).sum::<f64>() / n;
    let m2 = (map.iter().map(|s| (1.0 - s) * (1.0 - s)).sum::<f64>() / n).sqrt();
    (m1, m2)
}

/// (1-, 2-Wasserstein) of the SSIM histogram from all-ones, in VTK's integer arithmetic.
fn wasserstein(map: &[f64]) -> (f64, f64) {
    let mut hist = [0u64; BINS];
    for &s in map {
        let bucket = (((s + 1.0) / 2.0) * (BINS - 1) as f64).round().clamp(0.0, (BINS - 1) as f64) as usize;
        hist[bucket] += 1;
    }
    let n = map.len() as u64;
    let (mut cfd, mut w1, mut w2) = (0u64, 0u64, 0u64);
    for &count in &hist[..BINS - 1] {
        cfd += count;
        w1 += cfd;
        w2 += cfd * cfd;
    }
    let w1 = w1 as f64 / (n * (BINS as u64 - 1)) as f64;
    let w2 = (w2 as f64 / (n * n * (BINS as u64 - 1)) as f64).sqrt();
    (w1, w2)
}

/// VTK's Lab SSIM of two images of the same size, each side at least [`MIN_SIDE`].
pub fn vtk_ssim(expected: &RgbImage, actual: &RgbImage) -> VtkSsim {
    let (w, h) = (expected.width() as usize, expected.height() as usize);
    let to_lab = |img: &RgbImage| img.as_raw().par_chunks_exact(3).map(|p| lab([p[0], p[1], p[2]])).collect::<Vec<[f64; 3]>>();
    let (la, lb) = (to_lab(expected), to_lab(actual));
    let maps: [Vec<f64>; 3] = [0, 1, 2].map(|c| {
        let (a, b): (Vec<f64>, Vec<f64>) = la.iter().zip(&lb).map(|(p, q)| (p[c], q[c])).unzip();
        channel_map(&a, &b, w, h, C[c])
    });
    let (mut m1, mut m2, mut w1, mut w2) = ([0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3]);
    for c in 0..3 {
        (m1[c], m2[c]) = minkowski(&maps[c]);
        (w1[c], w2[c]) = wasserstein(&maps[c]);
    }
    let max = |v: [f64; 3]| v[0].max(v[1]).max(v[2]);
    VtkSsim { tight: max(m2).max(max(w2)), loose: max(m1).max(max(w1)), minkowski1: m1, minkowski2: m2, wasserstein1: w1, wasserstein2: w2, maps }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn white_is_lab_100_and_identical_images_have_no_error() {
        let l = lab([255, 255, 255]);
        assert!((l[0] - 100.0).abs() < 0.01 && l[1].abs() < 0.1 && l[2].abs() < 0.1, "{l:?}");
        let img = RgbImage::from_fn(20, 15, |x, y| image::Rgb([(x * 11) as u8, (y * 17) as u8, 90]));
        let s = vtk_ssim(&img, &img);
        assert!(s.tight.abs() < 1e-12 && s.loose.abs() < 1e-12, "{s:?}");
    }
}
