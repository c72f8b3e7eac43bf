//! Image-based lighting beyond the seed, made only when a material asks for it:
//! - the glossy chain: a cube whose level l is the environment convolved with the GGX lobe of
//!   perceptual roughness l / last (`shaders/prefilter_cube.comp`); a material's `Ns` picks
//!   its level through α = sqrt(2 / (Ns + 2)) (see `uniforms::glossy_level`);
//! - irradiance: 9 spherical-harmonic coefficients of the environment, convolved with the
//!   cosine lobe (`shaders/sh_irradiance.comp`), written into the environment's uniforms.

use std::sync::Arc;

use ash::vk;

use super::environment::cube_sampler;
use super::shaders;
use crate::gpu::compute::ComputePipeline;
use crate::gpu::{record_buffer_barrier, BufferAccess};
use crate::gpu::descriptors::{write_image, write_sampler, DescriptorPool, write_buffer};
use crate::gpu::{full_mip_count, image_barrier as transition, Access, Context, Device, GpuError, Image, ImageDesc};
use crate::gpu::{MipPath, Pass, SamplerCache, Staging, Texture, View};
use crate::Result;

/// The largest face of the glossy chain: its sharpest level is already a lobe, so it needs
/// less resolution than the environment, and each level costs samples × texels.
pub const MAX_GLOSSY_SIZE: u32 = 128;
/// GGX samples per glossy texel (filtered importance sampling keeps so few smooth).
const GLOSSY_SAMPLES: u32 = 64;
/// The SH pass reads the first level at most this wide.
const SH_LEVEL_SIZE: u32 = 32;

/// The two compute pipelines, made once per renderer when a scene first needs either.
pub struct IblPipelines {
    prefilter: ComputePipeline,
    sh: ComputePipeline,
}

impl IblPipelines {
    /// Compiles both.
    pub fn new(ctx: &Context) -> Result<Self, GpuError> {
        Ok(Self {
            prefilter: shaders::compute(ctx, "prefilter_cube.comp", "ashlar glossy prefilter")?,
            sh: shaders::compute(ctx, "sh_irradiance.comp", "ashlar SH irradiance")?,
        })
    }
}

/// Stages the glossy chain of `source` (a cube in `SHADER_SAMPLED` by the time the pass runs).
pub fn stage_glossy(device: &Device, ibl: &Arc<IblPipelines>, samplers: &Arc<SamplerCache>, staging: &mut Staging, source: &Arc<Texture>) -> Result<Arc<Texture>> {
    let src = source.image.desc();
    let size = src.extent.width.min(MAX_GLOSSY_SIZE);
    let levels = full_mip_count(size, size, 1);
    let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::STORAGE;
    let image = Image::new(device, "ashlar glossy chain", ImageDesc::cube(super::environment::HDR_FORMAT, size, usage).with_mips(levels))?;
    let layout = &ibl.prefilter.layout;
    let pool = DescriptorPool::new(device, layout, &[(0, levels)])?;
    let sampler = cube_sampler(samplers)?;
    let mut views = Vec::new();
    let mut sets = Vec::new();
    for l in 0..levels {
        let view = View::level_array(device, &image, l, &format!("ashlar glossy level {l} storage"))?;
        let set = pool.allocate(layout, 0)?;
        write_image(device, set, 0, vk::DescriptorType::SAMPLED_IMAGE, source.image.view(), vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
        write_sampler(device, set, 1, sampler);
        write_image(device, set, 2, vk::DescriptorType::STORAGE_IMAGE, view.raw(), vk::ImageLayout::GENERAL);
        views.push(view);
        sets.push(set);
    }
    let glossy = Arc::new(Texture::from_image(image, MipPath::Given));
    staging.push_pass(Box::new(GlossyPass {
        sets,
        source_size: src.extent.width,
        source_last: (src.mip_levels - 1) as f32,
        _pool: pool,
        _views: views,
        _source: source.clone(),
        glossy: glossy.clone(),
        ibl: ibl.clone(),
        _samplers: samplers.clone(),
    }));
    Ok(glossy)
}

struct GlossyPass {
    sets: Vec<vk::DescriptorSet>,
    source_size: u32,
    source_last: f32,
    // Drop order: sets' pool, views, then the images.
    _pool: DescriptorPool,
    _views: Vec<View>,
    _source: Arc<Texture>,
    glossy: Arc<Texture>,
    ibl: Arc<IblPipelines>,
    _samplers: Arc<SamplerCache>,
}

impl Pass for GlossyPass {
    fn record(&self, device: &Device, cmd: vk::CommandBuffer) {
        let image = &self.glossy.image;
        transition(device, cmd, &[(image, image.range(), Access::UNDEFINED, Access::COMPUTE_WRITE)]);
        let last = (self.sets.len() - 1).max(1) as f32;
        for (l, set) in self.sets.iter().enumerate() {
            let n = image.desc().level_extent(l as u32).width;
            let r = l as f32 / last;
            let alpha = if self.sets.len() == 1 { 0.0 } else { r * r };
            let mut push = [0u8; 32];
            push[..16].copy_from_slice(bytemuck::bytes_of(&[n, GLOSSY_SAMPLES, self.source_size, 0]));
            push[16..].copy_from_slice(bytemuck::bytes_of(&[alpha, self.source_last, 0.0, 0.0]));
            // SAFETY: `cmd` is recording outside a render pass; the set, views and images are
            // owned by this pass, which the batch keeps until it has executed.
            unsafe { self.ibl.prefilter.dispatch(cmd, &[*set], &push, [n, n, 6], [8, 8, 1]) };
        }
        transition(device, cmd, &[(image, image.range(), Access::COMPUTE_WRITE, Access::SHADER_SAMPLED)]);
        image.set_state(Access::SHADER_SAMPLED);
    }
}

/// Stages the SH projection of `source` into the first 144 bytes of `uniforms` (the
/// environment's uniform buffer, which must have `STORAGE_BUFFER` usage).
pub fn stage_irradiance(device: &Device, ibl: &Arc<IblPipelines>, samplers: &Arc<SamplerCache>, staging: &mut Staging, source: &Arc<Texture>, uniforms: vk::Buffer) -> Result<()> {
    let desc = source.image.desc();
    // The first level no wider than SH_LEVEL_SIZE: enough for three bands, cheap to read.
    let level = (0..desc.mip_levels).find(|&l| desc.level_extent(l).width <= SH_LEVEL_SIZE).unwrap_or(desc.mip_levels - 1);
    let layout = &ibl.sh.layout;
    let pool = DescriptorPool::new(device, layout, &[(0, 1)])?;
    let set = pool.allocate(layout, 0)?;
    write_image(device, set, 0, vk::DescriptorType::SAMPLED_IMAGE, source.image.view(), vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
    write_sampler(device, set, 1, cube_sampler(samplers)?);
    // The set was just allocated; the buffer outlives it (the environment owns both).
    write_buffer(device, set, 2, vk::DescriptorType::STORAGE_BUFFER, uniforms, 0, SH_BYTES);
    staging.push_pass(Box::new(ShPass {
        set,
        push: [desc.level_extent(level).width, level, 0, 0],
        buffer: uniforms,
        _pool: pool,
        _source: source.clone(),
        ibl: ibl.clone(),
        _samplers: samplers.clone(),
    }));
    Ok(())
}

/// Bytes of the 9 RGB(A) coefficients.
pub const SH_BYTES: u64 = 9 * 16;

struct ShPass {
    set: vk::DescriptorSet,
    push: [u32; 4],
    buffer: vk::Buffer,
    _pool: DescriptorPool,
    _source: Arc<Texture>,
    ibl: Arc<IblPipelines>,
    _samplers: Arc<SamplerCache>,
}

impl Pass for ShPass {
    fn record(&self, device: &Device, cmd: vk::CommandBuffer) {
        // SAFETY: as for the glossy pass; one workgroup reduces the whole level.
        unsafe { self.ibl.sh.dispatch(cmd, &[self.set], bytemuck::bytes_of(&self.push), [64, 1, 1], [64, 1, 1]) };
        let uniform_read = BufferAccess { stage: vk::PipelineStageFlags2::FRAGMENT_SHADER, access: vk::AccessFlags2::UNIFORM_READ };
        // SAFETY: `cmd` is recording outside a render pass; the environment owns the buffer.
        unsafe { record_buffer_barrier(device, cmd, self.buffer, SH_BYTES, BufferAccess::COMPUTE_WRITE, uniform_read) };
    }
}

