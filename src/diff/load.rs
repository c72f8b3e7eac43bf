//! Inputs: PNG (8 or 16 bits, grey, grey+alpha, RGB, RGBA) and JPEG, reduced to 8-bit RGB with
//! alpha composited over a background colour.

use std::path::Path;

use image::{DynamicImage, RgbImage};

use super::DiffError;

/// Reads and decodes an image file as 8-bit RGB, compositing alpha over `background`.
pub fn load(path: &Path, background: [u8; 3]) -> Result<RgbImage, DiffError> {
    let bad = |m: String| DiffError::Unusable { path: path.to_path_buf(), message: m };
    let reader = image::ImageReader::open(path)
        .map_err(|e| bad(format!("cannot read image: {e}")))?
        .with_guessed_format()
        .map_err(|e| bad(format!("cannot read image: {e}")))?;
    let img = reader.decode().map_err(|e| bad(format!("not a readable PNG or JPEG: {e}")))?;
    Ok(composite(img, background))
}

/// 16-bit inputs are rounded to 8 bits; alpha blends towards `background` in sRGB values.
pub fn composite(img: DynamicImage, background: [u8; 3]) -> RgbImage {
    if !img.color().has_alpha() {
        return img.into_rgb8();
    }
    let rgba = img.into_rgba8();
    let mut out = RgbImage::new(rgba.width(), rgba.height());
    for (o, p) in out.pixels_mut().zip(rgba.pixels()) {
        let a = p[3] as u32;
        for c in 0..3 {
            o[c] = ((p[c] as u32 * a + background[c] as u32 * (255 - a) + 127) / 255) as u8;
        }
    }
    out
}
