//! A scene's `{ noise = {...} }` texture source, made on the GPU as the scene uploads: the
//! noise fills an R32_SFLOAT image (`noise::NoiseImagePass`, the same bits as `ashlar noise
//! --gpu`), one blit converts it into level 0 of an R8_UNORM image, and the chain is blitted.
//! The texture is sampled through an (R, R, R, 1) view, so a unit reads grey at a quarter of
//! RGBA8's memory; its values are the noise itself, linear, in either colour space.
//!
//! One period spans the texture, so it tiles under `repeat`: texel (i, j) is N(i·n/size,
//! j·n/size) (see `model::TextureSource::Noise`, and `model::texture::noise_texels` for the CPU
//! twin the tests compare against).

use std::sync::Arc;

use ash::vk;

use super::noise::{row_bands, NoiseImagePass, NoiseImagePipeline};
use crate::gpu::{can_blit, full_mip_count, image_barrier as transition, record_blit_chain, Access, Device, GpuError, Image, ImageDesc};
use crate::gpu::{MipPath, Pass, Staging, Texture, View};
use crate::model::noise::Noise;
use crate::model::noise_extent;
use crate::Result;

/// The sampled format: blits and linear filtering are mandatory for it.
const FORMAT: vk::Format = vk::Format::R8_UNORM;

/// Stages the noise texture of `noise` at `size`, named `name`, with a full chain if `mipmaps`.
pub fn stage(device: &Device, pipeline: Arc<NoiseImagePipeline>, staging: &mut Staging, name: &str, noise: &Noise, size: u32, mipmaps: bool) -> Result<Arc<Texture>> {
    let (w, h) = noise_extent(noise, size);
    let max = device.limits().max_image_dimension2_d;
    if w.max(h) > max {
        return Err(GpuError::Unsupported(format!("{name}: noise `size` {size} exceeds this device's maxImageDimension2D of {max}")).into());
    }
    let values = Arc::new(Image::new(
        device,
        &format!("{name} values"),
        ImageDesc::d2(vk::Format::R32_SFLOAT, w, h, vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC),
    )?);
    // Band by band, so a large texture's upload can report progress between bands.
    let scale = noise.period as f64 / size as f64;
    let mut fills = Vec::new();
    for rows in row_bands(w, h) {
        fills.push(NoiseImagePass::band(device, pipeline.clone(), values.clone(), noise, [0.0; 3], scale, rows)?);
    }
    let levels = if mipmaps && can_blit(device, FORMAT) { full_mip_count(w, h, 1) } else { 1 };
    let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::TRANSFER_SRC;
    let image = Image::new(device, name, ImageDesc::d2(FORMAT, w, h, usage).with_mips(levels))?;
    let r = vk::ComponentSwizzle::R;
    let grey = vk::ComponentMapping { r, g: r, b: r, a: vk::ComponentSwizzle::ONE };
    let view = View::swizzled(device, &image, grey, &format!("{name} grey view"))?;
    let path = if levels > 1 { MipPath::Blit } else { MipPath::None };
    let texture = Arc::new(Texture { image, path, sampled: Some(view) });
    for fill in fills {
        staging.push_pass(Box::new(fill));
    }
    staging.push_pass(Box::new(Convert { values, out: texture.clone() }));
    Ok(texture)
}

/// R32_SFLOAT level 0 → R8_UNORM level 0 (a same-size NEAREST blit converts, clamping and
/// rounding to 8 bits), then the chain.
struct Convert {
    values: Arc<Image>,
    out: Arc<Texture>,
}

impl Pass for Convert {
    fn record(&self, device: &Device, cmd: vk::CommandBuffer) {
        let (src, dst) = (&*self.values, &self.out.image);
        let e = src.desc().extent;
        // The fill left `src` in COMPUTE_WRITE (GENERAL), tracked.
        transition(device, cmd, &[(src, src.range(), src.state(), Access::TRANSFER_SRC), (dst, dst.range(), Access::UNDEFINED, Access::TRANSFER_DST)]);
        src.set_state(Access::TRANSFER_SRC);
        let corner = [vk::Offset3D::default(), vk::Offset3D { x: e.width as i32, y: e.height as i32, z: 1 }];
        let blit = vk::ImageBlit::default().src_subresource(src.layers(0, 0, 1)).src_offsets(corner).dst_subresource(dst.layers(0, 0, 1)).dst_offsets(corner);
        // SAFETY: `cmd` is recording outside a render pass; both images are alive (this pass
        // owns them until the batch has executed), in the layouts named, and both formats have
        // the mandatory BLIT_SRC / BLIT_DST features.
        unsafe {
            device.raw.cmd_blit_image(cmd, src.raw(), vk::ImageLayout::TRANSFER_SRC_OPTIMAL, dst.raw(), vk::ImageLayout::TRANSFER_DST_OPTIMAL, &[blit], vk::Filter::NEAREST);
        }
        // Every level is in TRANSFER_DST: the chain (or, for one level, the move to sampling).
        record_blit_chain(device, cmd, dst);
    }
}
