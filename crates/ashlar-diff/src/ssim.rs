//! SSIM as Wang, Bovik, Sheikh and Simoncelli (2004) define it, computed as scikit-image's
//! `structural_similarity(a, b, channel_axis=2, data_range=255, gaussian_weights=True,
//! sigma=1.5, use_sample_covariance=False)` does, so its figures carry over:
//! - each channel of the sRGB-encoded 8-bit values, scaled to 0..1 (data range 1);
//! - local means, variances and covariance under a Gaussian window of σ = 1.5, truncated at
//!   3.5σ (radius 5, 11×11), applied separably in f64;
//! - population covariance, K1 = 0.01, K2 = 0.03;
//! - the mean of the SSIM map over the pixels whose whole window lies inside the image
//!   (scikit-image crops 5 pixels at each border before averaging), then over the channels.
//!
//! Hand-written because no crate computes this one: `image-compare` (which ashlar used before)
//! takes 8×8 uniform windows, which made its figure differ from the paper's by up to 0.12 on a
//! blur. The map outside the cropped interior (for the heat image) reads the border mirrored,
//! as scipy's `reflect` mode does; it does not enter the mean. Rows run on all cores (rayon).

use image::RgbImage;
use rayon::prelude::*;

/// σ of the Gaussian window.
pub const SIGMA: f64 = 1.5;
/// The window's radius: ⌊3.5·σ + ½⌋ (scipy's truncation at 3.5σ), so an 11×11 window.
pub const RADIUS: usize = 5;
const C1: f64 = 0.01 * 0.01;
const C2: f64 = 0.03 * 0.03;

/// The smallest side SSIM accepts: the window's.
pub const MIN_SIDE: u32 = 2 * RADIUS as u32 + 1;

fn kernel() -> [f64; 2 * RADIUS + 1] {
    let mut k = [0.0; 2 * RADIUS + 1];
    for (i, w) in k.iter_mut().enumerate() {
        let x = i as f64 - RADIUS as f64;
        *w = (-0.5 * x * x / (SIGMA * SIGMA)).exp();
    }
    let sum: f64 = k.iter().sum();
    k.map(|w| w / sum)
}

/// scipy's `reflect`: (d c b a | a b c d | d c b a).
fn reflect(i: isize, n: usize) -> usize {
    let n = n as isize;
    let period = 2 * n;
    let m = i.rem_euclid(period);
    (if m < n { m } else { period - 1 - m }) as usize
}

/// The Gaussian-filtered plane (`w` × `h`, row-major), separably: rows, then columns. Each
/// row is mirrored into a padded copy once, and the column pass runs along whole rows, so
/// the inner loops are plain multiply-adds over contiguous memory.
fn blur(plane: &[f64], w: usize, h: usize, k: &[f64]) -> Vec<f64> {
    let r = RADIUS;
    let mut rows = vec![0.0; w * h];
    rows.par_chunks_mut(w).enumerate().for_each(|(y, out)| {
        let src = &plane[y * w..(y + 1) * w];
        let padded: Vec<f64> = (0..w + 2 * r).map(|i| src[reflect(i as isize - r as isize, w)]).collect();
        for (x, o) in out.iter_mut().enumerate() {
            let mut acc = 0.0;
            for (j, &kj) in k.iter().enumerate() {
                acc += kj * padded[x + j];
            }
            *o = acc;
        }
    });
    let mut out = vec![0.0; w * h];
    out.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        for (j, &kj) in k.iter().enumerate() {
            let src = &rows[reflect(y as isize + j as isize - r as isize, h) * w..][..w];
            for (o, &v) in row.iter_mut().zip(src) {
                *o += kj * v;
            }
        }
    });
    out
}

/// One channel's SSIM map.
fn channel_map(a: &[f64], b: &[f64], w: usize, h: usize) -> Vec<f64> {
    let k = kernel();
    let prod = |f: &dyn Fn(f64, f64) -> f64| a.iter().zip(b).map(|(&x, &y)| f(x, y)).collect::<Vec<f64>>();
    let (ux, uy) = (blur(a, w, h, &k), blur(b, w, h, &k));
    let uxx = blur(&prod(&|x, _| x * x), w, h, &k);
    let uyy = blur(&prod(&|_, y| y * y), w, h, &k);
    let uxy = blur(&prod(&|x, y| x * y), w, h, &k);
    (0..w * h)
        .into_par_iter()
        .map(|i| {
            let (mx, my) = (ux[i], uy[i]);
            let (vx, vy, vxy) = (uxx[i] - mx * mx, uyy[i] - my * my, uxy[i] - mx * my);
            ((2.0 * mx * my + C1) * (2.0 * vxy + C2)) / ((mx * mx + my * my + C1) * (vx + vy + C2))
        })
        .collect()
}

/// SSIM per channel (R, G, B) and their mean, with the per-pixel maps.
pub struct Ssim {
    /// Mean SSIM of each channel over the interior.
    pub channels: [f64; 3],
    /// Their mean: the figure scikit-image reports.
    pub mean: f64,
    /// Each channel's map, row-major, over the whole image.
    pub maps: [Vec<f64>; 3],
}

/// SSIM of two images of the same size, each side at least [`MIN_SIDE`] (the caller checks).
pub fn ssim(expected: &RgbImage, actual: &RgbImage) -> Ssim {
    let (w, h) = (expected.width() as usize, expected.height() as usize);
    let plane = |img: &RgbImage, c: usize| img.as_raw().chunks_exact(3).map(|p| p[c] as f64 / 255.0).collect::<Vec<f64>>();
    let maps: [Vec<f64>; 3] = [0, 1, 2].map(|c| channel_map(&plane(expected, c), &plane(actual, c), w, h));
    let interior = |m: &Vec<f64>| {
        let (mut sum, mut n) = (0.0, 0usize);
        for y in RADIUS..h - RADIUS {
            for x in RADIUS..w - RADIUS {
                sum += m[y * w + x];
                n += 1;
            }
        }
        sum / n as f64
    };
    let channels = [interior(&maps[0]), interior(&maps[1]), interior(&maps[2])];
    Ssim { channels, mean: channels.iter().sum::<f64>() / 3.0, maps }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_images_score_one_and_the_kernel_is_scipys() {
        let k = kernel();
        assert!((k.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert!((k[RADIUS] / k[0] - (12.5 / (SIGMA * SIGMA)).exp()).abs() < 1e-9);
        let img = RgbImage::from_fn(16, 13, |x, y| image::Rgb([(x * 13) as u8, (y * 19) as u8, ((x + y) * 7) as u8]));
        let s = ssim(&img, &img);
        assert!((s.mean - 1.0).abs() < 1e-12, "{}", s.mean);
        assert_eq!(reflect(-1, 5), 0);
        assert_eq!(reflect(-2, 5), 1);
        assert_eq!(reflect(5, 5), 4);
        assert_eq!(reflect(6, 5), 3);
    }
}
