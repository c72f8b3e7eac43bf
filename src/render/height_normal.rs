//! A bump map's height field turned into a tangent-space normal map on the GPU, when the scene
//! is prepared (`shaders/height_to_normal.comp`): the heights are uploaded, one compute pass
//! writes the normals into an RGBA8 UNORM image, and its chain is blitted.

use std::sync::Arc;

use ash::vk;

use super::shaders;
use crate::gpu::compute::ComputePipeline;
use crate::gpu::descriptors::{write_image, write_sampler, DescriptorPool};
use crate::gpu::{can_blit, full_mip_count, image_barrier as transition, record_chain_after, Access, Context, Device, GpuError, Image, ImageDesc};
use crate::gpu::{MipPath, Pass, SamplerCache, SamplerInfo, Staging, Texture};
use crate::Result;

/// The format of generated normal maps: storage and blits are mandatory for it.
const FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;

/// The conversion pipeline, made once per renderer when a scene first needs it.
pub struct HeightToNormal {
    pipeline: ComputePipeline,
}

impl HeightToNormal {
    /// Compiles it.
    pub fn new(ctx: &Context) -> Result<Self, GpuError> {
        Ok(Self { pipeline: shaders::compute(ctx, shaders::Shader::HeightToNormal, "ashlar height to normal")? })
    }
}

/// Stages the normal map of `heights` (uploaded in the same batch) with `scale`.
pub fn stage(device: &Device, conv: Arc<HeightToNormal>, samplers: &Arc<SamplerCache>, staging: &mut Staging, name: &str, heights: Arc<Texture>, scale: f32) -> Result<Arc<Texture>> {
    let e = heights.image.desc().extent;
    let mips = can_blit(device, FORMAT);
    let levels = if mips { full_mip_count(e.width, e.height, 1) } else { 1 };
    let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC | vk::ImageUsageFlags::TRANSFER_DST;
    let image = Image::new(device, name, ImageDesc::d2(FORMAT, e.width, e.height, usage).with_mips(levels))?;
    let storage = crate::gpu::View::new(device, &image, vk::ImageViewType::TYPE_2D, image.level_range(0), &format!("{name} storage"))?;
    let layout = &conv.pipeline.layout;
    let pool = DescriptorPool::new(device, layout, &[(0, 1)])?;
    let set = pool.allocate(layout, 0)?;
    let sampler = samplers.get(&SamplerInfo { mipmap: vk::SamplerMipmapMode::NEAREST, ..SamplerInfo::default() }, "ashlar height sampler")?;
    write_image(device, set, 0, vk::DescriptorType::SAMPLED_IMAGE, heights.image.view(), vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
    write_sampler(device, set, 1, sampler);
    write_image(device, set, 2, vk::DescriptorType::STORAGE_IMAGE, storage.raw(), vk::ImageLayout::GENERAL);
    let path = if levels > 1 { MipPath::Blit } else { MipPath::None };
    let out = Arc::new(Texture::from_image(image, path));
    let mut push = [0u8; 32];
    push[..16].copy_from_slice(bytemuck::bytes_of(&[e.width, e.height, 0, 0]));
    push[16..].copy_from_slice(bytemuck::bytes_of(&[scale, 0.0f32, 0.0, 0.0]));
    staging.push_pass(Box::new(NormalPass { push, set, _pool: pool, _storage: storage, _heights: heights, out: out.clone(), conv, _samplers: samplers.clone() }));
    Ok(out)
}

struct NormalPass {
    push: [u8; 32],
    set: vk::DescriptorSet,
    // Drop order: the set's pool, the view, then the images.
    _pool: DescriptorPool,
    _storage: crate::gpu::View,
    _heights: Arc<Texture>,
    out: Arc<Texture>,
    conv: Arc<HeightToNormal>,
    _samplers: Arc<SamplerCache>,
}

impl Pass for NormalPass {
    fn record(&self, device: &Device, cmd: vk::CommandBuffer) {
        let image = &self.out.image;
        let e = image.desc().extent;
        transition(device, cmd, &[(image, image.level_range(0), Access::UNDEFINED, Access::COMPUTE_WRITE)]);
        // SAFETY: `cmd` is recording outside a render pass; what the dispatch uses is owned by
        // this pass, which the batch keeps until it has executed.
        unsafe { self.conv.pipeline.dispatch(cmd, &[self.set], &self.push, [e.width, e.height, 1], [8, 8, 1]) };
        record_chain_after(device, cmd, image, Access::COMPUTE_WRITE);
    }
}
