//! What a comparison writes: heat maps, the expected | diff | actual triptych, JSON.

use std::io::Cursor;
use std::path::Path;

use image::{Rgb, RgbImage};

use super::Report;
use ashlar_files::write_atomic;

/// Black → red → yellow → white as `v` goes 0 → 1 (values are stretched ×4 first, so the small
/// differences that matter in CI are visible).
pub fn heat(v: f64) -> Rgb<u8> {
    let t = (v * 4.0).clamp(0.0, 1.0) * 3.0;
    let ch = |x: f64| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    Rgb([ch(t), ch(t - 1.0), ch(t - 2.0)])
}

/// expected | diff | actual, side by side; ACTUAL is resized to EXPECTED's size if it differs
/// (as `--resize` compared it).
pub fn triptych(expected: &RgbImage, diff: &RgbImage, actual: &RgbImage) -> RgbImage {
    let (w, h) = expected.dimensions();
    let resized;
    let actual = if actual.dimensions() != (w, h) {
        resized = image::imageops::resize(actual, w, h, image::imageops::FilterType::Triangle);
        &resized
    } else {
        actual
    };
    let mut out = RgbImage::new(w * 3, h);
    for (i, img) in [expected, diff, actual].into_iter().enumerate() {
        image::imageops::replace(&mut out, img, (i as u32 * w) as i64, 0);
    }
    out
}

/// Encodes `img` as PNG in memory.
pub fn png_bytes(img: &RgbImage) -> std::io::Result<Vec<u8>> {
    let mut out = Vec::new();
    img.write_to(&mut Cursor::new(&mut out), image::ImageFormat::Png).map_err(std::io::Error::other)?;
    Ok(out)
}

/// Writes `img` as a PNG file at `path`, atomically.
pub fn write_png(path: &Path, img: &RgbImage) -> std::io::Result<()> {
    write_atomic(path, &png_bytes(img)?)
}

/// The JSON object for one comparison: every figure, the thresholds, sizes and the verdict.
pub fn json(report: &Report, expected: &Path, actual: &Path) -> serde_json::Value {
    let mut v = serde_json::to_value(report).expect("a report serialises");
    v["expected"] = expected.display().to_string().into();
    v["actual"] = actual.display().to_string().into();
    v["verdict"] = if report.passed { "pass" } else { "fail" }.into();
    v
}
