//! Writing frames as PNG, atomically (see `asset::atomic`).

use std::io;
use std::path::Path;

use image::codecs::png::PngEncoder;
use image::{ExtendedColorType, ImageEncoder};

use super::renderer::Frame;
use crate::asset::write_atomic;

/// The frame as PNG bytes (RGBA8).
pub fn encode(frame: &Frame) -> io::Result<Vec<u8>> {
    let mut out = Vec::new();
    PngEncoder::new(&mut out)
        .write_image(&frame.rgba, frame.width, frame.height, ExtendedColorType::Rgba8)
        .map_err(io::Error::other)?;
    Ok(out)
}

/// Writes the frame as a PNG, atomically: a failure leaves no file.
pub fn write_png(path: &Path, frame: &Frame) -> io::Result<()> {
    write_atomic(path, &encode(frame)?)
}
