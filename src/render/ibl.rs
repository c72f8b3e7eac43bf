//! Image-based lighting beyond the seed, made only when a material asks for it:
//! - glossy lobes: for each distinct `Ns` of the glossy materials, a cube that is the
//!   environment convolved with the GGX lobe of α = √(2 / (Ns + 2)), at a face size chosen
//!   from α (`shaders/prefilter_cube.comp`): each material reads exactly its own lobe, never
//!   a blend of two;
//! - irradiance: 9 spherical-harmonic coefficients of the environment, convolved with the
//!   cosine lobe (`shaders/sh_irradiance.comp`), written into the environment's uniforms.

use std::sync::Arc;

use ash::vk;

use super::cube::{cube_sampler, HDR_FORMAT};
use super::shaders;
use crate::gpu::compute::ComputePipeline;
use crate::gpu::{record_buffer_barrier, BufferAccess};
use crate::gpu::descriptors::{write_image, write_sampler, DescriptorPool, write_buffer};
use crate::gpu::{image_barrier as transition, Access, Context, Device, GpuError, Image, ImageDesc};
use crate::gpu::{MipPath, Pass, SamplerCache, Staging, Texture, View};
use crate::Result;

/// The most distinct glossy lobes one environment prefilters (set 2's `ENV_GLOSSY` bindings, `shaders/permutations.rs`).
pub const MAX_GLOSSY_LOBES: usize = super::shaders::binding::GLOSSY_LOBES as usize;
/// The SH pass reads the first level at most this wide.
const SH_LEVEL_SIZE: u32 = 32;

/// How the glossy lobes are prefiltered. The defaults are what `ashlar chart cubemaps` (its
/// glossy series, against a brute-force f64 convolution) showed to keep every Ns from 1 to
/// 1000 within 3 % on a real HDRI and on a small bright sun; see the README, "Glossy
/// reflection and irradiance".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlossyOptions {
    /// GGX samples per texel, at most: a lobe that covers fewer of the source's texels takes
    /// one a texel it covers (at least 16), so a near-mirror costs no more than it needs.
    pub samples: u32,
    /// A lobe's face size is the power of two at least this over its α (a GGX lobe of α is
    /// about 2α radians wide, so this many texels per quarter-turn span it): finer for
    /// sharper lobes, no finer than the blur needs.
    pub texels_per_alpha: f32,
    /// The smallest face (bilinear filtering across a face of a few texels is not a lobe).
    pub min_face: u32,
    /// The largest face; never above the environment cube's own.
    pub max_face: u32,
    /// Added to the level each sample reads (filtered importance sampling; Křivánek and
    /// Colbert add 1, which blurs rough lobes visibly more than their α).
    pub lod_bias: f32,
}

impl Default for GlossyOptions {
    fn default() -> Self {
        Self { samples: 1024, texels_per_alpha: 2.5, min_face: 16, max_face: 256, lod_bias: 0.0 }
    }
}

impl GlossyOptions {
    /// The face size of the lobe of `alpha` prefiltered from a cube of `source` texels a side.
    pub fn face(&self, alpha: f32, source: u32) -> u32 {
        let want = (self.texels_per_alpha / alpha.max(1e-4)).ceil().clamp(1.0, 65536.0) as u32;
        want.next_power_of_two().clamp(self.min_face.max(1), self.max_face.max(1)).min(source.max(1))
    }

    /// The samples per texel of the lobe of `alpha` from a cube of `source` texels a side:
    /// [`GlossyOptions::samples`], or the source texels the lobe covers (about π(2α)² over a
    /// texel's 4π / 6n²) where fewer, and never under 16.
    pub fn samples_for(&self, alpha: f32, source: u32) -> u32 {
        // π(2α)² / (4π / 6n²) = 6 (α n)².
        let covered = 6.0 * (alpha as f64 * source as f64).powi(2);
        (covered.ceil().min(u32::MAX as f64) as u32).max(16).min(self.samples.max(1))
    }
}

/// GGX α of a Phong exponent: Walter et al.'s Phong–Beckmann correspondence, α = √(2 / (Ns + 2)).
pub fn ggx_alpha(shininess: f32) -> f32 {
    (2.0 / (shininess.max(0.0) + 2.0)).sqrt()
}

/// The lobes an environment prefilters, one per distinct Ns of the glossy materials reading it,
/// by ascending α; a material reads the slot of its own α (or, past [`MAX_GLOSSY_LOBES`]
/// distinct values, the nearest in log α of that many spread over their range).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GlossyLobes {
    alphas: Vec<f32>,
}

impl GlossyLobes {
    /// The lobes for materials of these Phong exponents.
    pub fn for_shininess(ns: &[f32]) -> Self {
        let mut alphas: Vec<f32> = ns.iter().map(|&n| ggx_alpha(n)).collect();
        alphas.sort_by(f32::total_cmp);
        alphas.dedup();
        if alphas.len() > MAX_GLOSSY_LOBES {
            let (lo, hi) = (alphas[0].ln(), alphas[alphas.len() - 1].ln());
            let step = (hi - lo) / (MAX_GLOSSY_LOBES - 1) as f32;
            alphas = (0..MAX_GLOSSY_LOBES).map(|i| (lo + step * i as f32).exp()).collect();
        }
        Self { alphas }
    }

    /// The α of each slot.
    pub fn alphas(&self) -> &[f32] {
        &self.alphas
    }

    /// The slot a material of `shininess` reads: its α's, or the nearest in log terms.
    pub fn slot(&self, shininess: f32) -> u32 {
        let a = ggx_alpha(shininess).ln();
        let nearest = self.alphas.iter().enumerate().min_by(|(_, x), (_, y)| (x.ln() - a).abs().total_cmp(&(y.ln() - a).abs()));
        nearest.map_or(0, |(i, _)| i as u32)
    }
}

/// The two compute pipelines, made once per renderer when a scene first needs either.
pub struct IblPipelines {
    prefilter: ComputePipeline,
    sh: ComputePipeline,
}

impl IblPipelines {
    /// Compiles both.
    pub fn new(ctx: &Context) -> Result<Self, GpuError> {
        Ok(Self {
            prefilter: shaders::compute(ctx, shaders::Shader::PrefilterCube, "ashlar glossy prefilter")?,
            sh: shaders::compute(ctx, shaders::Shader::ShIrradiance, "ashlar SH irradiance")?,
        })
    }
}

/// One prefiltered lobe: its cube (one level) and what its dispatch writes through.
struct Lobe {
    set: vk::DescriptorSet,
    alpha: f32,
    samples: u32,
    _view: View,
    cube: Arc<Texture>,
}

/// Stages one cube per lobe of `lobes`, each `source` (a cube in `SHADER_SAMPLED` by the time
/// the pass runs) convolved with that GGX lobe; returns them in slot order, with the samples
/// each texel takes.
pub fn stage_glossy(
    device: &Device,
    ibl: &Arc<IblPipelines>,
    samplers: &Arc<SamplerCache>,
    staging: &mut Staging,
    source: &Arc<Texture>,
    lobes: &GlossyLobes,
    options: &GlossyOptions,
) -> Result<Vec<(Arc<Texture>, u32)>> {
    let src = source.image.desc();
    let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::STORAGE;
    let layout = &ibl.prefilter.layout;
    let pool = DescriptorPool::new(device, layout, &[(0, lobes.alphas.len().max(1) as u32)])?;
    let sampler = cube_sampler(samplers)?;
    let mut made = Vec::new();
    for (i, &alpha) in lobes.alphas.iter().enumerate() {
        let face = options.face(alpha, src.extent.width);
        let image = Image::new(device, &format!("ashlar glossy lobe {i}"), ImageDesc::cube(HDR_FORMAT, face, usage))?;
        let view = View::level_array(device, &image, 0, &format!("ashlar glossy lobe {i} storage"))?;
        let set = pool.allocate(layout, 0)?;
        write_image(device, set, 0, vk::DescriptorType::SAMPLED_IMAGE, source.image.view(), vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
        write_sampler(device, set, 1, sampler);
        write_image(device, set, 2, vk::DescriptorType::STORAGE_IMAGE, view.raw(), vk::ImageLayout::GENERAL);
        let samples = options.samples_for(alpha, src.extent.width);
        made.push(Lobe { set, alpha, samples, _view: view, cube: Arc::new(Texture::from_image(image, MipPath::Given)) });
    }
    let cubes = made.iter().map(|l| (l.cube.clone(), l.samples)).collect();
    staging.push_pass(Box::new(GlossyPass {
        lobes: made,
        lod_bias: options.lod_bias,
        source_size: src.extent.width,
        source_last: (src.mip_levels - 1) as f32,
        _pool: pool,
        _source: source.clone(),
        ibl: ibl.clone(),
        _samplers: samplers.clone(),
    }));
    Ok(cubes)
}

struct GlossyPass {
    // Drop order: the lobes' sets and views before their pool and images.
    lobes: Vec<Lobe>,
    lod_bias: f32,
    source_size: u32,
    source_last: f32,
    _pool: DescriptorPool,
    _source: Arc<Texture>,
    ibl: Arc<IblPipelines>,
    _samplers: Arc<SamplerCache>,
}

impl Pass for GlossyPass {
    fn record(&self, device: &Device, cmd: vk::CommandBuffer) {
        let begin: Vec<_> = self.lobes.iter().map(|l| (&l.cube.image, l.cube.image.range(), Access::UNDEFINED, Access::COMPUTE_WRITE)).collect();
        transition(device, cmd, &begin);
        for lobe in &self.lobes {
            let n = lobe.cube.image.desc().extent.width;
            let mut push = [0u8; 32];
            push[..16].copy_from_slice(bytemuck::bytes_of(&[n, lobe.samples, self.source_size, 0]));
            push[16..].copy_from_slice(bytemuck::bytes_of(&[lobe.alpha, self.source_last, self.lod_bias, 0.0]));
            // SAFETY: `cmd` is recording outside a render pass; the set, views and images are
            // owned by this pass, which the batch keeps until it has executed.
            unsafe { self.ibl.prefilter.dispatch(cmd, &[lobe.set], &push, [n, n, 6], [8, 8, 1]) };
        }
        let end: Vec<_> = self.lobes.iter().map(|l| (&l.cube.image, l.cube.image.range(), Access::COMPUTE_WRITE, Access::SHADER_SAMPLED)).collect();
        transition(device, cmd, &end);
        for lobe in &self.lobes {
            lobe.cube.image.set_state(Access::SHADER_SAMPLED);
        }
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


#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_lobes_are_the_sizes_the_readme_states() {
        let o = GlossyOptions::default();
        let lobe = |ns: f32| (o.face(ggx_alpha(ns), 256), o.samples_for(ggx_alpha(ns), 256));
        assert_eq!([lobe(1.0), lobe(20.0), lobe(100.0), lobe(1000.0), lobe(1e5)], [(16, 1024), (16, 1024), (32, 1024), (64, 785), (256, 16)]);
    }

    #[test]
    fn past_eight_distinct_ns_each_material_reads_the_nearest_of_eight_lobes() {
        let ns: Vec<f32> = (0..20).map(|i| i as f32 * 50.0).collect();
        let lobes = GlossyLobes::for_shininess(&ns);
        assert_eq!(lobes.alphas().len(), MAX_GLOSSY_LOBES);
        assert_eq!(lobes.slot(0.0) as usize, MAX_GLOSSY_LOBES - 1, "the roughest lobe is the last slot");
        assert_eq!(lobes.slot(950.0), 0);
        let exact = GlossyLobes::for_shininess(&[20.0, 1.0, 20.0]);
        assert_eq!((exact.alphas().len(), exact.slot(1.0), exact.slot(20.0)), (2, 1, 0));
    }
}
