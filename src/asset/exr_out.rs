//! f32 OpenEXR written straight from a pixel function into a staged output. The image crate's
//! EXR encoder wants the whole f32 image and encodes into memory; this asks each pixel of its
//! source as the blocks are written, so an EXR output costs the encoder's few blocks, not
//! twice its own size.

use std::path::Path;

use exr::prelude::{Image, SpecificChannels, Vec2, WritableImage};

use super::{OutputError, Outputs};

/// The channels written: RGB, or RGBA.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExrChannels {
    /// R, G, B (the pixel's fourth value is ignored).
    Rgb,
    /// R, G, B, A.
    Rgba,
}

/// Stages `dest` as a `width`×`height` f32 EXR whose pixel (x, y), rows from the top, is
/// `pixel(x, y)`; pixels are asked in any order.
pub fn stage_exr(outputs: &mut Outputs, dest: &Path, size: (u32, u32), channels: ExrChannels, pixel: impl Fn(usize, usize) -> [f32; 4] + Sync) -> Result<(), OutputError> {
    let size = (size.0 as usize, size.1 as usize);
    outputs.stage_with(dest, |out| {
        let written = match channels {
            ExrChannels::Rgb => {
                let rgb = SpecificChannels::rgb(|Vec2(x, y)| {
                    let p = pixel(x, y);
                    (p[0], p[1], p[2])
                });
                Image::from_channels(size, rgb).write().non_parallel().to_buffered(out)
            }
            ExrChannels::Rgba => {
                let rgba = SpecificChannels::rgba(|Vec2(x, y)| {
                    let p = pixel(x, y);
                    (p[0], p[1], p[2], p[3])
                });
                Image::from_channels(size, rgba).write().non_parallel().to_buffered(out)
            }
        };
        written.map_err(std::io::Error::other)
    })
}
