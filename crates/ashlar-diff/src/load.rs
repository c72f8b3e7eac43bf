//! Inputs: PNG (8 or 16 bits, grey, grey+alpha, RGB, RGBA) and JPEG, reduced to 8-bit RGB with
//! alpha composited over a background colour.

use std::path::Path;

use image::{DynamicImage, RgbImage};

use super::DiffError;

/// Host bytes one pixel of one image of a pair costs at the peak of a comparison: the decode
/// (up to 8, 16-bit RGBA), its 8-bit RGB (3), its share of the diff image (3) and of FLIP's
/// working planes (f32, about 24 a pixel for the pair, in tiles).
pub const BYTES_PER_PIXEL: u64 = 32;

/// The largest side read: anything `ashlar render` can write (the renderer's
/// `model::MAX_SIZE`; its tests check the two agree).
pub const MAX_SIDE: u32 = 16384;

/// Reads and decodes an image file as 8-bit RGB, compositing alpha over `background`.
pub fn load(path: &Path, background: [u8; 3]) -> Result<RgbImage, DiffError> {
    load_with(path, &super::DiffOptions { background, ..Default::default() })
}

/// As [`load`], with the options' background, refusing from the header what the options'
/// budget cannot hold.
pub fn load_with(path: &Path, options: &super::DiffOptions) -> Result<RgbImage, DiffError> {
    let bad = |m: String| DiffError::Unusable { path: path.to_path_buf(), message: m };
    let file = ashlar_files::open_regular(path).map_err(|e| bad(format!("cannot read image: {e}")))?;
    let reader = image::ImageReader::new(std::io::BufReader::new(file)).with_guessed_format().map_err(|e| bad(format!("cannot read image: {e}")))?;
    let mut decoder = reader.into_decoder().map_err(|e| bad(format!("not a readable PNG or JPEG: {e}")))?;
    let (w, h) = image::ImageDecoder::dimensions(&decoder);
    if w > MAX_SIDE || h > MAX_SIDE {
        return Err(bad(format!("the image is {w}x{h}; images up to {MAX_SIDE} a side are compared")));
    }
    options.budget.check(format!("the {w}x{h} image"), &[(w as u64 * h as u64, "pixels"), (BYTES_PER_PIXEL, "bytes")]).map_err(|e| bad(e.to_string()))?;
    // Whatever `render` writes, `diff` reads: the decoder's own cap is the size it was given.
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    limits.max_alloc = Some(w as u64 * h as u64 * 8 + (1 << 20));
    image::ImageDecoder::set_limits(&mut decoder, limits).map_err(|e| bad(format!("cannot decode: {e}")))?;
    let img = image::DynamicImage::from_decoder(decoder).map_err(|e| bad(format!("not a readable PNG or JPEG: {e}")))?;
    Ok(composite(img, options.background))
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
