//! Sampled textures of any shape: level 0 (or every level) given as bytes, the rest made on the
//! GPU (blits) or the CPU (fallback), whichever the format allows or the caller forces.
//!
//! Creating a texture validates the bytes, makes the image and stages the upload; the copies
//! and blits are recorded with the rest of a scene's uploads (see `staging.rs`).

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::buffer::Buffer;
use super::error::GpuError;
use super::image::{full_mip_count, transition, Access, Image, ImageDesc, ImageKind};
use super::mips::{can_blit, record_blit_chain};
use super::mips_cpu::{self, Encoding};
use super::staging::Staging;
use super::view::View;
use super::Device;

/// How the levels after 0 were made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MipPath {
    /// Level 0 only.
    None,
    /// `vkCmdBlitImage`, level by level.
    Blit,
    /// The CPU box-filter chain, uploaded per level.
    Cpu,
    /// Every level given by the caller.
    Given,
}

/// A texture to upload.
pub struct TextureDesc<'a> {
    /// The shape: D2, D2Array, Cube or D3.
    pub kind: ImageKind,
    /// Width of level 0.
    pub width: u32,
    /// Height of level 0.
    pub height: u32,
    /// Layers (D2Array; 6 for Cube) or depth (D3); 1 for D2.
    pub depth_or_layers: u32,
    /// R8G8B8A8 sRGB or UNORM, R16G16B16A16_SFLOAT or R32G32B32A32_SFLOAT.
    pub format: vk::Format,
    /// Level 0, then optionally further levels (all of them, if any). Each level holds every
    /// layer (or depth slice) in order, rows from the top, texels tightly packed.
    pub levels: &'a [Vec<u8>],
    /// Make a full chain from level 0 when only it is given.
    pub mipmaps: bool,
    /// Use the CPU chain even where blits work (tests, comparison).
    pub force_cpu_mips: bool,
}

impl<'a> TextureDesc<'a> {
    /// A 2D texture from its levels, without a generated chain.
    pub fn d2(width: u32, height: u32, format: vk::Format, levels: &'a [Vec<u8>]) -> Self {
        Self { kind: ImageKind::D2, width, height, depth_or_layers: 1, format, levels, mipmaps: false, force_cpu_mips: false }
    }

    fn image_desc(&self, usage: vk::ImageUsageFlags) -> ImageDesc {
        let (w, h, n) = (self.width, self.height, self.depth_or_layers);
        match self.kind {
            ImageKind::D2 => ImageDesc::d2(self.format, w, h, usage),
            ImageKind::D2Array => ImageDesc::d2_array(self.format, w, h, n, usage),
            ImageKind::Cube => ImageDesc { extent: vk::Extent3D { width: w, height: h, depth: 1 }, ..ImageDesc::cube(self.format, w, usage) },
            ImageKind::D3 => ImageDesc::d3(self.format, w, h, n, usage),
        }
    }
}

/// A texture on the GPU and how its mips were made.
pub struct Texture {
    /// The image, in SHADER_READ_ONLY (for fragment and compute shaders) once its upload has run.
    pub image: Image,
    /// How levels after 0 were made.
    pub path: MipPath,
    /// The view shaders sample when it is not the image's own: a one-channel image shown as
    /// grey (see [`View::swizzled`]). Dropped before the image (fields drop in order).
    pub sampled: Option<View>,
}

/// The encoding and bytes per texel of the texture formats ashlar uploads.
pub fn encoding_of(format: vk::Format) -> Result<(Encoding, usize), GpuError> {
    Ok(match format {
        vk::Format::R8G8B8A8_SRGB => (Encoding::Srgb8, 4),
        vk::Format::R8G8B8A8_UNORM => (Encoding::Unorm8, 4),
        vk::Format::R32G32B32A32_SFLOAT => (Encoding::Float32, 16),
        vk::Format::R16G16B16A16_SFLOAT => (Encoding::Float16, 8),
        // One channel: blitted chains only (the CPU chain reads four channels; callers ask for
        // mips of it only where `can_blit`, which the format's mandatory features make always).
        vk::Format::R8_UNORM => (Encoding::Unorm8, 1),
        f => return Err(GpuError::UnsupportedFormat(f)),
    })
}

/// The CPU chain of a texture of any shape: per layer for arrays and cubes, by volume for 3D.
fn cpu_chain(desc: &ImageDesc, level0: &[u8], enc: Encoding, texel: usize) -> Vec<Vec<u8>> {
    let vk::Extent3D { width: w, height: h, depth: d } = desc.extent;
    if desc.kind == ImageKind::D3 {
        return mips_cpu::chain_volume(level0, w, h, d, enc);
    }
    let layer_bytes = w as usize * h as usize * texel;
    let per_layer: Vec<Vec<Vec<u8>>> =
        level0.chunks(layer_bytes).map(|layer| mips_cpu::chain(layer, w, h, enc, mips_cpu::box_reduce)).collect();
    (0..desc.mip_levels as usize - 1).map(|l| per_layer.iter().flat_map(|layer| layer[l].iter().copied()).collect()).collect()
}

impl Texture {
    /// An image made by some pass, sampled through its own view.
    pub fn from_image(image: Image, path: MipPath) -> Self {
        Self { image, path, sampled: None }
    }

    /// The view shaders sample: [`Texture::sampled`] if set, else the image's own.
    pub fn view(&self) -> vk::ImageView {
        self.sampled.as_ref().map_or_else(|| self.image.view(), View::raw)
    }

    /// Makes the texture and stages its upload into `staging`; it is sampled once
    /// `staging` has been submitted (or recorded and executed).
    pub(crate) fn create(device: &Device, staging: &mut Staging, name: &str, desc: &TextureDesc) -> Result<std::sync::Arc<Self>, GpuError> {
        let (enc, texel) = encoding_of(desc.format)?;
        let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::TRANSFER_SRC;
        let base = desc.image_desc(usage);
        base.validate().map_err(|problem| GpuError::InvalidImage { name: name.to_string(), problem: problem.to_string() })?;
        let full = full_mip_count(base.extent.width, base.extent.height, base.extent.depth);
        let given = desc.levels.len() as u32;
        if given == 0 || (given > 1 && given != full) {
            let e = base.extent;
            return Err(GpuError::LevelCount { name: name.to_string(), given, full, extent: [e.width, e.height, e.depth.max(base.layers)] });
        }
        let with_levels = base.with_mips(full);
        for (l, bytes) in desc.levels.iter().enumerate() {
            let want = with_levels.level_texels(l as u32) as usize * texel;
            if bytes.len() != want {
                return Err(GpuError::LevelBytes { name: name.to_string(), level: l as u32, bytes: bytes.len(), expected: want });
            }
        }
        let path = match (given, desc.mipmaps) {
            (1, false) => MipPath::None,
            (1, true) if !desc.force_cpu_mips && can_blit(device, desc.format) => MipPath::Blit,
            (1, true) if texel == 1 => return Err(GpuError::Unsupported(format!("{name}: {:?} mips need blits, which this device lacks for it", desc.format))),
            (1, true) => MipPath::Cpu,
            _ => MipPath::Given,
        };
        let image_desc = if path == MipPath::None { base } else { with_levels };
        let cpu_levels = match path {
            MipPath::Cpu => cpu_chain(&image_desc, &desc.levels[0], enc, texel),
            _ => Vec::new(),
        };
        let levels: Vec<&[u8]> = match path {
            MipPath::Cpu => std::iter::once(&desc.levels[0][..]).chain(cpu_levels.iter().map(|l| &l[..])).collect(),
            _ => desc.levels.iter().map(|l| &l[..]).collect(),
        };
        let image = Image::new(device, name, image_desc)?;
        let mut offset = 0u64;
        let regions: Vec<vk::BufferImageCopy> = levels
            .iter()
            .enumerate()
            .map(|(l, bytes)| {
                let r = vk::BufferImageCopy::default()
                    .buffer_offset(offset)
                    .image_subresource(image.layers(l as u32, 0, image_desc.layers))
                    .image_extent(image_desc.level_extent(l as u32));
                offset += bytes.len() as u64;
                r
            })
            .collect();
        let bytes: Vec<u8> = levels.concat();
        let src = Buffer::with_data(device, &format!("{name} staging"), &bytes, vk::BufferUsageFlags::TRANSFER_SRC, MemoryLocation::CpuToGpu)?;
        let texture = std::sync::Arc::new(Self::from_image(image, path));
        staging.push_texture(src, texture.clone(), regions);
        Ok(texture)
    }

    /// Makes the texture and uploads it in a submit of its own.
    pub fn upload(device: &Device, name: &str, desc: &TextureDesc) -> Result<std::sync::Arc<Self>, GpuError> {
        let mut staging = Staging::new(device);
        let t = Self::create(device, &mut staging, name, desc)?;
        staging.finish()?;
        Ok(t)
    }

    /// Records the upload: every level copied from `src`, then the blit chain or a transition.
    pub(crate) fn record_upload(&self, device: &Device, cmd: vk::CommandBuffer, src: &Buffer, regions: &[vk::BufferImageCopy]) {
        let image = &self.image;
        transition(device, cmd, &[(image, image.range(), Access::UNDEFINED, Access::TRANSFER_DST)]);
        // SAFETY: `cmd` is recording; the regions lie inside both the buffer and the image,
        // which is in TRANSFER_DST.
        unsafe {
            device.raw.cmd_copy_buffer_to_image(cmd, src.raw(), image.raw(), vk::ImageLayout::TRANSFER_DST_OPTIMAL, regions);
        }
        if self.path == MipPath::Blit {
            record_blit_chain(device, cmd, image);
        } else {
            transition(device, cmd, &[(image, image.range(), Access::TRANSFER_DST, Access::SHADER_SAMPLED)]);
        }
        image.set_state(Access::SHADER_SAMPLED);
    }
}
