//! Image files into texels: PNG, JPEG, GIF, BMP, TGA as 8-bit RGBA; HDR and EXR as f32 RGBA.
//!
//! The header is read first, so an absurd size is refused before anything is decoded, and
//! decoding runs under `image::Limits`, so a decompression bomb is an error, not an abort.
//! 1-, 2- and 3-channel images are expanded to 4 channels (lavapipe cannot blit RGB formats).

use std::path::Path;

use image::{DynamicImage, ImageDecoder, ImageReader, Limits};

use super::{AssetError, AssetRoot};

/// The texel data of a [`TexelImage`], always four channels.
#[derive(Clone, Debug, PartialEq)]
pub enum Texels {
    /// Four bytes per texel, rows from the top.
    Rgba8(Vec<u8>),
    /// Four f32 per texel, rows from the top (HDR, EXR).
    Rgba32F(Vec<f32>),
}

/// A decoded image: its size and RGBA texels.
#[derive(Clone, Debug, PartialEq)]
pub struct TexelImage {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// `width × height` RGBA texels, row by row.
    pub texels: Texels,
}

impl TexelImage {
    /// Mirrors the rows: the seed's `UNPACK_FLIP_Y_WEBGL`.
    pub fn flip_rows(&mut self) {
        let (w, h) = (self.width as usize, self.height as usize);
        fn flip<T>(data: &mut [T], row: usize, h: usize) {
            for y in 0..h / 2 {
                let (top, bottom) = data.split_at_mut((h - 1 - y) * row);
                top[y * row..(y + 1) * row].swap_with_slice(&mut bottom[..row]);
            }
        }
        match &mut self.texels {
            Texels::Rgba8(d) => flip(d, w * 4, h),
            Texels::Rgba32F(d) => flip(d, w * 4, h),
        }
    }
}

/// Bytes a decoder may allocate: 1 GiB covers a 16384² RGBA f32 image.
const MAX_ALLOC: u64 = 1 << 30;

/// Decodes `path`, refusing images wider or taller than `max_dim` (the device's limit).
pub fn load(path: &Path, max_dim: u32) -> Result<TexelImage, AssetError> {
    load_in(path, max_dim, &AssetRoot::anywhere())
}

/// As [`load`], opening `path` through `root`'s policy.
pub fn load_in(path: &Path, max_dim: u32, root: &AssetRoot) -> Result<TexelImage, AssetError> {
    let size_ok = |w: u32, h: u32| match w == 0 || h == 0 || w > max_dim || h > max_dim {
        true => Err(format!("the image is {w}x{h}; textures must be 1..={max_dim} on each side on this device")),
        // Decoded (up to 16 bytes a texel, f32 RGBA) and widened to four channels (16 more).
        false => root
            .budget
            .check(format!("the {w}x{h} image"), &[(w as u64 * h as u64, "texels"), (32, "bytes (decoded and widened to RGBA)")])
            .map(|_| ())
            .map_err(|e| e.to_string()),
    };
    let err = |m: String| AssetError::new(path, None, m);
    let mut file = std::io::BufReader::new(root.open(path).map_err(|e| err(format!("cannot read texture: {e}")))?);
    if is_exr(&mut file).map_err(|e| err(format!("cannot read texture: {e}")))? {
        return load_exr(path, file, size_ok);
    }
    let img = decode_opened(path, file, "texture", "", size_ok, max_dim, MAX_ALLOC)?;
    Ok(from_dynamic(img))
}

/// Whether the file starts with OpenEXR's magic number (the position is kept).
fn is_exr(file: &mut std::io::BufReader<std::fs::File>) -> std::io::Result<bool> {
    use std::io::BufRead;
    Ok(file.fill_buf()?.starts_with(&[0x76, 0x2f, 0x31, 0x01]))
}

/// An EXR's first RGBA layer (alpha 1 where it has none) read straight into the f32 RGBA
/// texels kept: the image crate's decoder would hold its own copy (RGB, then widened), about
/// twice the image at the peak. The header's size is checked by `size_ok` first.
fn load_exr(path: &Path, mut file: std::io::BufReader<std::fs::File>, size_ok: impl FnOnce(u32, u32) -> Result<(), String>) -> Result<TexelImage, AssetError> {
    use exr::prelude::{read, ReadChannels, ReadLayers};
    use std::io::Seek;
    let err = |m: String| AssetError::new(path, None, m);
    let meta = exr::meta::MetaData::read_from_buffered(&mut file, false).map_err(|e| err(format!("not a readable image: {e}")))?;
    let size = meta.headers.first().map(|h| h.layer_size).ok_or_else(|| err("not a readable image: an EXR with no layer".into()))?;
    let (w, h) = (u32::try_from(size.0).unwrap_or(u32::MAX), u32::try_from(size.1).unwrap_or(u32::MAX));
    size_ok(w, h).map_err(err)?;
    // The reader allocates for the first layer with RGBA channels, which need not be the first
    // layer: a file whose other layers differ in size is refused before anything is allocated.
    if let Some(other) = meta.headers.iter().find(|l| l.layer_size != size) {
        return Err(err(format!("not a readable image: its layers differ in size ({}x{} and {}x{}); one size for all is read", size.0, size.1, other.layer_size.0, other.layer_size.1)));
    }
    file.rewind().map_err(|e| err(format!("cannot read texture: {e}")))?;
    let width = w as usize;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .rgba_channels(
            |size, _| vec![0f32; size.0 * size.1 * 4],
            move |texels: &mut Vec<f32>, at: exr::prelude::Vec2<usize>, (r, g, b, a): (f32, f32, f32, f32)| {
                let i = (at.1 * width + at.0) * 4;
                texels[i..i + 4].copy_from_slice(&[r, g, b, a]);
            },
        )
        .first_valid_layer()
        .all_attributes()
        .non_parallel()
        .from_buffered(file)
        .map_err(|e| err(format!("cannot decode texture: {e}")))?;
    let layer = image.layer_data;
    if layer.size != size {
        return Err(err(format!("cannot decode texture: its first RGBA layer is {}x{}, not the header's {w}x{h}", layer.size.0, layer.size.1)));
    }
    Ok(TexelImage { width: w, height: h, texels: Texels::Rgba32F(layer.channel_data.pixels) })
}

/// Decodes `path` (a `what`), with its header's size checked by `size_ok` before anything is
/// decoded and the decoder limited to `max_side` a side and `max_alloc` bytes, so an absurd
/// size or a decompression bomb is an error naming the file, not an abort. `hint` follows
/// "not a readable image" when the file is not one.
pub(crate) fn decode(
    path: &Path,
    root: &AssetRoot,
    what: &str,
    hint: &str,
    size_ok: impl FnOnce(u32, u32) -> Result<(), String>,
    max_side: u32,
    max_alloc: u64,
) -> Result<DynamicImage, AssetError> {
    let file = root.open(path).map_err(|e| AssetError::new(path, None, format!("cannot read {what}: {e}")))?;
    decode_opened(path, std::io::BufReader::new(file), what, hint, size_ok, max_side, max_alloc)
}

/// As [`decode`], from a file already opened through the policy.
fn decode_opened(
    path: &Path,
    file: std::io::BufReader<std::fs::File>,
    what: &str,
    hint: &str,
    size_ok: impl FnOnce(u32, u32) -> Result<(), String>,
    max_side: u32,
    max_alloc: u64,
) -> Result<DynamicImage, AssetError> {
    let err = |m: String| AssetError::new(path, None, m);
    let mut reader = ImageReader::new(file);
    // The format is told by the content, as a renamed file deserves; the name is the fallback.
    if let Ok(f) = image::ImageFormat::from_path(path) {
        reader.set_format(f);
    }
    let mut decoder = reader
        .with_guessed_format()
        .map_err(|e| err(format!("cannot read {what}: {e}")))?
        .into_decoder()
        .map_err(|e| err(format!("not a readable image{hint}: {e}")))?;
    let (w, h) = decoder.dimensions();
    size_ok(w, h).map_err(err)?;
    let mut limits = Limits::default();
    limits.max_image_width = Some(max_side);
    limits.max_image_height = Some(max_side);
    limits.max_alloc = Some(max_alloc);
    decoder.set_limits(limits).map_err(|e| err(format!("cannot decode {what}: {e}")))?;
    DynamicImage::from_decoder(decoder).map_err(|e| err(format!("cannot decode {what}: {e}")))
}

fn from_dynamic(img: DynamicImage) -> TexelImage {
    let (width, height) = (img.width(), img.height());
    let float = matches!(img, DynamicImage::ImageRgb32F(_) | DynamicImage::ImageRgba32F(_));
    let texels = if float { Texels::Rgba32F(img.into_rgba32f().into_raw()) } else { Texels::Rgba8(img.into_rgba8().into_raw()) };
    TexelImage { width, height, texels }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flip_rows_mirrors() {
        let mut i = TexelImage { width: 1, height: 3, texels: Texels::Rgba8((0..12).collect()) };
        i.flip_rows();
        assert_eq!(i.texels, Texels::Rgba8(vec![8, 9, 10, 11, 4, 5, 6, 7, 0, 1, 2, 3]));
    }
}
