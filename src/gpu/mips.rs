//! Mip chains made with `vkCmdBlitImage`: level i−1 → i with `VK_FILTER_LINEAR`, for any size
//! (NPOT, odd, non-square, 1×N), each level `max(1, d >> i)`, with a barrier per level.
//!
//! Before blitting, the format is checked for BLIT_SRC, BLIT_DST and linear filtering; where
//! any is missing the caller uses the CPU chain (`mips_cpu.rs`) instead.

use ash::vk;

use super::image::{transition, Access, Image};
use super::mips_cpu::level_size;
use super::Device;

/// Whether this device can make `format`'s mips by blitting.
pub fn can_blit(device: &Device, format: vk::Format) -> bool {
    let p = unsafe { device.instance.raw.get_physical_device_format_properties(device.adapter.raw, format) };
    p.optimal_tiling_features.contains(
        vk::FormatFeatureFlags::BLIT_SRC | vk::FormatFeatureFlags::BLIT_DST | vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR,
    )
}

fn level(image: &Image, l: u32) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default().aspect_mask(image.aspect).base_mip_level(l).level_count(1).layer_count(1)
}

fn corner(w: u32, h: u32) -> [vk::Offset3D; 2] {
    [vk::Offset3D::default(), vk::Offset3D { x: w as i32, y: h as i32, z: 1 }]
}

/// Records the chain. Expects every level in TRANSFER_DST with level 0 written; leaves every
/// level in SHADER_READ_ONLY for fragment shaders.
pub fn record_blit_chain(device: &Device, cmd: vk::CommandBuffer, image: &Image) {
    let levels = image.desc.mip_levels;
    let vk::Extent2D { width: w, height: h } = image.desc.extent;
    for l in 1..levels {
        // Level l−1 has been written (copy or blit): make it the source.
        transition(device, cmd, &[(image, level(image, l - 1), Access::TRANSFER_DST, Access::TRANSFER_SRC)]);
        let blit = vk::ImageBlit::default()
            .src_subresource(vk::ImageSubresourceLayers::default().aspect_mask(image.aspect).mip_level(l - 1).layer_count(1))
            .src_offsets(corner(level_size(w, l - 1), level_size(h, l - 1)))
            .dst_subresource(vk::ImageSubresourceLayers::default().aspect_mask(image.aspect).mip_level(l).layer_count(1))
            .dst_offsets(corner(level_size(w, l), level_size(h, l)));
        unsafe {
            device.raw.cmd_blit_image(
                cmd,
                image.raw,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                image.raw,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[blit],
                vk::Filter::LINEAR,
            );
        }
    }
    let mut to_shader = Vec::new();
    if levels > 1 {
        let sources = vk::ImageSubresourceRange::default().aspect_mask(image.aspect).level_count(levels - 1).layer_count(1);
        to_shader.push((image, sources, Access::TRANSFER_SRC, Access::FRAGMENT_SAMPLED));
    }
    to_shader.push((image, level(image, levels - 1), Access::TRANSFER_DST, Access::FRAGMENT_SAMPLED));
    transition(device, cmd, &to_shader);
}
