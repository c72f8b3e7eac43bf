//! Height-map files into heights: 8- and 16-bit greyscale (kept exactly: a 16-bit value v is
//! v / 65535 in f32, which holds every such fraction to within half an ulp, no 8-bit round
//! trip), any other image's luminance (Rec. 709 weights on the stored values), and EXR or HDR
//! floats used as they are (1.0 is the full `height_scale`).

use std::path::Path;

use image::DynamicImage;

use super::AssetError;

/// A decoded height map: `width × height` heights, rows from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Heights {
    /// Texels across.
    pub width: u32,
    /// Texels down.
    pub height: u32,
    /// Normalised heights (value / 255 or / 65535; floats as stored), row by row.
    pub values: Vec<f32>,
    /// The source's bits per channel: 8, 16 or 32 (float).
    pub bits: u32,
}

/// The largest height map side accepted.
pub const MAX_SIDE: u32 = 16384;

/// Decodes the height map at `path`. Errors name the file: not an image, narrower or shorter
/// than 2 texels, larger than [`MAX_SIDE`], or a non-finite float.
pub fn load(path: &Path) -> Result<Heights, AssetError> {
    load_in(path, &super::AssetRoot::anywhere())
}

/// As [`load`], opening `path` through `root`'s policy.
/// A map whose decode would pass `root`'s budget is refused from its header, before decoding:
/// up to 8 bytes a texel decoded (16-bit RGBA) plus the 4-byte height.
pub fn load_in(path: &Path, root: &super::AssetRoot) -> Result<Heights, AssetError> {
    let budget = &root.budget;
    let err = |m: String| AssetError::new(path, None, m);
    let size_ok = |w: u32, h: u32| match w < 2 || h < 2 || w > MAX_SIDE || h > MAX_SIDE {
        true => Err(format!("the height map is {w}x{h}; it must be 2..={MAX_SIDE} texels on each side (a grid needs two points an axis)")),
        false => budget.check(format!("the {w}x{h} height map"), &[(w as u64 * h as u64, "texels"), (12, "bytes (decoded + f32 height)")]).map(|_| ()).map_err(|e| e.to_string()),
    };
    let hint = " (a height map is a greyscale PNG, any image, or EXR/HDR)";
    let img = super::image::decode(path, root, "the height map", hint, size_ok, MAX_SIDE, 1 << 31)?;
    let w = img.width();
    let heights = from_dynamic(img);
    if let Some(i) = heights.values.iter().position(|v| !v.is_finite()) {
        return Err(err(format!("height at texel ({}, {}) is {}; heights must be finite", i as u32 % w, i as u32 / w, heights.values[i])));
    }
    Ok(heights)
}

fn luminance(r: f32, g: f32, b: f32) -> f32 {
    0.2126 * r + 0.7152 * g + 0.0722 * b
}

/// Heights of a decoded image, as the module says.
pub fn from_dynamic(img: DynamicImage) -> Heights {
    let (width, height) = (img.width(), img.height());
    let (values, bits): (Vec<f32>, u32) = match img {
        DynamicImage::ImageLuma8(i) => (i.into_raw().into_iter().map(|v| v as f32 / 255.0).collect(), 8),
        DynamicImage::ImageLumaA8(i) => (i.into_raw().chunks_exact(2).map(|p| p[0] as f32 / 255.0).collect(), 8),
        DynamicImage::ImageLuma16(i) => (i.into_raw().into_iter().map(|v| v as f32 / 65535.0).collect(), 16),
        DynamicImage::ImageLumaA16(i) => (i.into_raw().chunks_exact(2).map(|p| p[0] as f32 / 65535.0).collect(), 16),
        DynamicImage::ImageRgb16(_) | DynamicImage::ImageRgba16(_) => {
            let raw = img.into_rgba16().into_raw();
            (raw.chunks_exact(4).map(|p| luminance(p[0] as f32, p[1] as f32, p[2] as f32) / 65535.0).collect(), 16)
        }
        DynamicImage::ImageRgb32F(_) | DynamicImage::ImageRgba32F(_) => {
            let raw = img.into_rgba32f().into_raw();
            (raw.chunks_exact(4).map(|p| luminance(p[0], p[1], p[2])).collect(), 32)
        }
        other => {
            let raw = other.into_rgba8().into_raw();
            (raw.chunks_exact(4).map(|p| luminance(p[0] as f32, p[1] as f32, p[2] as f32) / 255.0).collect(), 8)
        }
    };
    Heights { width, height, values, bits }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sixteen_bit_values_are_kept_exactly() {
        let img = image::ImageBuffer::<image::Luma<u16>, _>::from_raw(2, 2, vec![0u16, 1, 65534, 65535]).unwrap();
        let h = from_dynamic(DynamicImage::ImageLuma16(img));
        assert_eq!(h.bits, 16);
        for (v, want) in h.values.iter().zip([0u16, 1, 65534, 65535]) {
            assert_eq!((*v * 65535.0).round() as u16, want);
            assert!((*v as f64 - want as f64 / 65535.0).abs() < 3e-8);
        }
        assert_eq!((h.values[0], h.values[3]), (0.0, 1.0));
    }
}
