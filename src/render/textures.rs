//! A scene's textures on the GPU: each distinct texture uploaded once, with its mips, staged
//! with the rest of the scene's uploads.

use std::sync::Arc;

use ash::vk;

use crate::asset::image::Texels;
use crate::gpu::Staging;
use crate::gpu::{Texture as GpuTexture, TextureDesc};
use crate::gpu::{Device, GpuError};
use super::noise::NoiseImagePipeline;
use crate::model::{load_source, ColorSpace, Texture, TextureSource};
use crate::Error;

/// A name for debuggers and validation messages: the file's name, or the procedural source.
pub fn label(texture: &Texture) -> String {
    match &texture.source {
        TextureSource::File(p) | TextureSource::Image { path: p, .. } => {
            p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| p.display().to_string())
        }
        TextureSource::Checkerboard { size, rows, cols } => format!("checkerboard {size} {rows}x{cols}"),
        TextureSource::Solid(c) => format!("color {c:?}"),
        TextureSource::NormalBumps { size, cells } => format!("normal bumps {size} {cells}x{cells}"),
        TextureSource::HeightBumps { size, cells } => format!("height bumps {size} {cells}x{cells}"),
        TextureSource::Texels { width, height, .. } => format!("texels {width}x{height}"),
        TextureSource::Noise { noise, size } => format!("noise {}D {size} period {} octaves {}", noise.dims, noise.period, noise.octaves),
    }
}

/// Stages `texture`'s upload, as `name`; `mipmaps` when its sampler uses them. A noise source
/// is made on the GPU by `noise`'s pipeline (see `noise_texture.rs`).
pub fn stage(
    device: &Device,
    staging: &mut Staging,
    name: &str,
    texture: &Texture,
    mipmaps: bool,
    force_cpu_mips: bool,
    noise: &dyn Fn() -> Result<Arc<NoiseImagePipeline>, GpuError>,
) -> Result<Arc<GpuTexture>, Error> {
    if let TextureSource::Noise { noise: n, size } = &texture.source {
        if !texture.levels.is_empty() {
            return Err(super::RenderError::TextureLevels { what: name.to_string(), problem: "a noise source makes its own mip levels; give it no `levels`".into() }.into());
        }
        return super::noise_texture::stage(device, noise()?, staging, name, n, *size, mipmaps);
    }
    let max = device.limits().max_image_dimension2_d;
    let base = load_source(&texture.source, texture.flip_y, texture.color_space, max)?;
    let (format, to_bytes): (vk::Format, fn(Texels) -> Vec<u8>) = match (&base.texels, texture.color_space) {
        (Texels::Rgba32F(_), _) => (vk::Format::R32G32B32A32_SFLOAT, float_bytes),
        (Texels::Rgba8(_), ColorSpace::Srgb) => (vk::Format::R8G8B8A8_SRGB, rgba8_bytes),
        (Texels::Rgba8(_), ColorSpace::Linear) => (vk::Format::R8G8B8A8_UNORM, rgba8_bytes),
    };
    let (w, h) = (base.width, base.height);
    let mut levels = vec![to_bytes(base.texels)];
    for (i, src) in texture.levels.iter().enumerate() {
        let l = load_source(src, texture.flip_y, texture.color_space, max)?;
        let want = ((w >> (i + 1)).max(1), (h >> (i + 1)).max(1));
        if (l.width, l.height) != want {
            let what = match src.path() {
                Some(p) => p.display().to_string(),
                None => label(texture),
            };
            return Err(super::RenderError::TextureLevels { what, problem: format!(
                "mip level {} is {}x{}; level {} of a {w}x{h} texture must be {}x{}",
                i + 1,
                l.width,
                l.height,
                i + 1,
                want.0,
                want.1
            ) }
            .into());
        }
        levels.push(to_bytes(l.texels));
    }
    let desc = TextureDesc { mipmaps, force_cpu_mips, ..TextureDesc::d2(w, h, format, &levels) };
    Ok(GpuTexture::create(device, staging, name, &desc)?)
}

fn rgba8_bytes(t: Texels) -> Vec<u8> {
    match t {
        Texels::Rgba8(v) => v,
        Texels::Rgba32F(_) => unreachable!("chosen by format"),
    }
}

fn float_bytes(t: Texels) -> Vec<u8> {
    match t {
        Texels::Rgba32F(v) => v.iter().flat_map(|f| f.to_le_bytes()).collect(),
        Texels::Rgba8(_) => unreachable!("chosen by format"),
    }
}
