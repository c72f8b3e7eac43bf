//! Mip chains made with `vkCmdBlitImage`: level i−1 → i with `VK_FILTER_LINEAR`, for any size
//! (NPOT, odd, non-square, 1×N) and any shape: every layer of an array or cube in one blit per
//! level, and 3D levels halving depth too. Each level is `max(1, d >> i)`, with a barrier per
//! level.
//!
//! Before blitting, the format is checked for BLIT_SRC, BLIT_DST and linear filtering; where
//! any is missing the caller uses the CPU chain (`mips_cpu.rs`) instead.

use ash::vk;

use super::image::{transition, Access, Image};
use super::Device;

/// Whether optimally tiled images of `format` have every one of `features` on this device.
pub fn format_supports(device: &Device, format: vk::Format, features: vk::FormatFeatureFlags) -> bool {
    // SAFETY: the physical device belongs to the device's instance.
    let p = unsafe { device.instance.raw.get_physical_device_format_properties(device.adapter.raw, format) };
    p.optimal_tiling_features.contains(features)
}

/// Whether this device can make `format`'s mips by blitting.
pub fn can_blit(device: &Device, format: vk::Format) -> bool {
    format_supports(
        device,
        format,
        vk::FormatFeatureFlags::BLIT_SRC | vk::FormatFeatureFlags::BLIT_DST | vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR,
    )
}

fn corner(e: vk::Extent3D) -> [vk::Offset3D; 2] {
    [vk::Offset3D::default(), vk::Offset3D { x: e.width as i32, y: e.height as i32, z: e.depth as i32 }]
}

/// Records the chain of an image whose level 0 was just written in `level0` (a compute pass's
/// [`Access::COMPUTE_WRITE`]) and whose other levels hold nothing yet: level 0 becomes the
/// chain's first source, the rest its destinations, then [`record_blit_chain`]. A one-level
/// image goes straight to SHADER_READ_ONLY.
pub(crate) fn record_chain_after(device: &Device, cmd: vk::CommandBuffer, image: &Image, level0: Access) {
    let levels = image.desc().mip_levels;
    let mut to_blit = vec![(image, image.level_range(0), level0, Access::TRANSFER_DST)];
    if levels > 1 {
        to_blit.push((image, image.range().base_mip_level(1).level_count(levels - 1), Access::UNDEFINED, Access::TRANSFER_DST));
    }
    transition(device, cmd, &to_blit);
    record_blit_chain(device, cmd, image);
}

/// Records the chain. Expects every level in TRANSFER_DST with level 0 written; leaves every
/// level in SHADER_READ_ONLY for fragment and compute shaders (and the image's tracked state so).
pub(crate) fn record_blit_chain(device: &Device, cmd: vk::CommandBuffer, image: &Image) {
    let desc = *image.desc();
    let (levels, layers) = (desc.mip_levels, desc.layers);
    for l in 1..levels {
        // Level l−1 has been written (copy or blit): make it the source.
        transition(device, cmd, &[(image, image.level_range(l - 1), Access::TRANSFER_DST, Access::TRANSFER_SRC)]);
        let blit = vk::ImageBlit::default()
            .src_subresource(image.layers(l - 1, 0, layers))
            .src_offsets(corner(desc.level_extent(l - 1)))
            .dst_subresource(image.layers(l, 0, layers))
            .dst_offsets(corner(desc.level_extent(l)));
        // SAFETY: `cmd` is recording; the two levels are distinct, in the layouts named, and
        // the format was checked for blits with `can_blit`.
        unsafe {
            device.raw.cmd_blit_image(
                cmd,
                image.raw(),
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                image.raw(),
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[blit],
                vk::Filter::LINEAR,
            );
        }
    }
    let mut to_shader = Vec::new();
    if levels > 1 {
        let sources = image.range().level_count(levels - 1);
        to_shader.push((image, sources, Access::TRANSFER_SRC, Access::SHADER_SAMPLED));
    }
    to_shader.push((image, image.level_range(levels - 1), Access::TRANSFER_DST, Access::SHADER_SAMPLED));
    transition(device, cmd, &to_shader);
    image.set_state(Access::SHADER_SAMPLED);
}
