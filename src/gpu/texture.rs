//! Sampled 2D textures: staging upload of one or every mip level, and the chain made on the
//! GPU (blits) or the CPU (fallback), whichever the format allows or the caller forces.

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::buffer::Buffer;
use super::error::GpuError;
use super::image::{transition, Access, Image, ImageDesc};
use super::mips::{can_blit, record_blit_chain};
use super::mips_cpu::{self, level_count, level_size, Encoding};
use super::Device;

/// How the levels after 0 were made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MipPath {
    /// Level 0 only.
    None,
    Blit,
    /// The CPU box-filter chain, uploaded per level.
    Cpu,
    /// Every level given by the caller.
    Given,
}

pub struct TextureDesc<'a> {
    pub width: u32,
    pub height: u32,
    pub format: vk::Format,
    /// Level 0, then optionally further levels (all of them, if any).
    pub levels: &'a [Vec<u8>],
    /// Make a full chain from level 0 when only it is given.
    pub mipmaps: bool,
    /// Use the CPU chain even where blits work (tests, comparison).
    pub force_cpu_mips: bool,
}

pub struct Texture {
    pub image: Image,
    pub path: MipPath,
}

pub fn encoding_of(format: vk::Format) -> Result<(Encoding, usize), GpuError> {
    Ok(match format {
        vk::Format::R8G8B8A8_SRGB => (Encoding::Srgb8, 4),
        vk::Format::R8G8B8A8_UNORM => (Encoding::Unorm8, 4),
        vk::Format::R32G32B32A32_SFLOAT => (Encoding::Float32, 16),
        f => return Err(GpuError::Config(format!("texture format {f:?} is not supported"))),
    })
}

impl Texture {
    pub fn upload(device: &Device, name: &str, desc: &TextureDesc) -> Result<Self, GpuError> {
        let (enc, texel) = encoding_of(desc.format)?;
        let (w, h) = (desc.width, desc.height);
        let full = level_count(w, h);
        let given = desc.levels.len() as u32;
        if given == 0 || (given > 1 && given != full) {
            return Err(GpuError::Config(format!("{name}: {given} levels given; expected 1 or all {full} for {w}x{h}")));
        }
        for (l, bytes) in desc.levels.iter().enumerate() {
            let want = level_size(w, l as u32) as usize * level_size(h, l as u32) as usize * texel;
            if bytes.len() != want {
                return Err(GpuError::Config(format!("{name}: level {l} has {} bytes, expected {want}", bytes.len())));
            }
        }
        let path = match (given, desc.mipmaps) {
            (1, false) => MipPath::None,
            (1, true) if !desc.force_cpu_mips && can_blit(device, desc.format) => MipPath::Blit,
            (1, true) => MipPath::Cpu,
            _ => MipPath::Given,
        };
        let cpu_levels;
        let levels: Vec<&[u8]> = match path {
            MipPath::Cpu => {
                cpu_levels = mips_cpu::chain(&desc.levels[0], w, h, enc, mips_cpu::box_reduce);
                std::iter::once(&desc.levels[0][..]).chain(cpu_levels.iter().map(|l| &l[..])).collect()
            }
            _ => desc.levels.iter().map(|l| &l[..]).collect(),
        };
        let mip_levels = if path == MipPath::None { 1 } else { full };
        let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::TRANSFER_SRC;
        let image = Image::new(
            device,
            name,
            ImageDesc { format: desc.format, extent: vk::Extent2D { width: w, height: h }, usage, samples: vk::SampleCountFlags::TYPE_1, mip_levels },
        )?;
        let staging_bytes: Vec<u8> = levels.concat();
        let staging = Buffer::with_data(device, name, &staging_bytes, vk::BufferUsageFlags::TRANSFER_SRC, MemoryLocation::CpuToGpu)?;
        device.one_shot(|cmd| {
            transition(device, cmd, &[(&image, image.range(), Access::UNDEFINED, Access::TRANSFER_DST)]);
            let mut offset = 0u64;
            let regions: Vec<vk::BufferImageCopy> = levels
                .iter()
                .enumerate()
                .map(|(l, bytes)| {
                    let r = vk::BufferImageCopy::default()
                        .buffer_offset(offset)
                        .image_subresource(vk::ImageSubresourceLayers::default().aspect_mask(image.aspect).mip_level(l as u32).layer_count(1))
                        .image_extent(vk::Extent3D { width: level_size(w, l as u32), height: level_size(h, l as u32), depth: 1 });
                    offset += bytes.len() as u64;
                    r
                })
                .collect();
            unsafe {
                device.raw.cmd_copy_buffer_to_image(cmd, staging.raw, image.raw, vk::ImageLayout::TRANSFER_DST_OPTIMAL, &regions);
            }
            if path == MipPath::Blit {
                record_blit_chain(device, cmd, &image);
            } else {
                transition(device, cmd, &[(&image, image.range(), Access::TRANSFER_DST, Access::FRAGMENT_SAMPLED)]);
            }
            Ok(())
        })?;
        Ok(Self { image, path })
    }
}
