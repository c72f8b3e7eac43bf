//! The environment on the GPU: the cube map made from the scene's source, and the descriptor
//! set (set 2) that the skybox and environment-mapped meshes read it through.
//!
//! - Faces and crosses are uploaded as the six layers of a cube: `R8G8B8A8_SRGB` for 8-bit
//!   sources, `R16G16B16A16_SFLOAT` for HDR (linear filtering and blits are mandatory for it;
//!   not for 32-bit floats). Their chain is the texture's: blits, or the CPU fallback.
//! - An equirectangular image is converted on the GPU by `shaders/equirect_to_cube.comp`,
//!   writing level 0 of an RGBA16F cube through a 2D-array view (naga reads no `imageCube`,
//!   and lavapipe gives sRGB formats no storage), then blitted into its chain. Where the device
//!   cannot (or the caller asks), the CPU reference conversion runs instead and is uploaded.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::ibl::{stage_glossy, stage_irradiance, GlossyLobes, GlossyOptions, IblPipelines, MAX_GLOSSY_LOBES};
use super::cube::{cube_sampler, HDR_FORMAT, LDR_FORMAT};
use super::shaders::{self, binding};
use super::uniforms::EnvironmentUniforms;
use crate::gpu::compute::ComputePipeline;
use crate::gpu::descriptors::{write_image, write_sampler, write_uniform, DescriptorPool, PipelineLayout};
use crate::gpu::mips_cpu::{self, Encoding};
use crate::gpu::{can_blit, format_supports, full_mip_count, image_barrier as transition, record_chain_after};
use crate::gpu::{Access, Buffer, Context, Device, GpuError, Image, ImageDesc, ImageKind, MipPath, Pass};
use crate::gpu::{SamplerCache, SamplerInfo, Staging, Texture, TextureDesc, View};
use crate::model::cubemap::{equirect_to_cube, RgbaF32};
use crate::model::{Environment, EnvironmentImage, EnvironmentSource, FaceBytes};
use crate::Result;

/// The descriptor set of the environment (see `shaders/environment.glsl`).
pub const ENV_SET: u32 = binding::SET_ENV;
/// The binding of glossy lobe 0; lobe i is at this plus i.
const GLOSSY_BINDING: u32 = binding::ENV_GLOSSY;
/// The most samples per axis a converted texel averages (as in the CPU reference).
const MAX_SAMPLES: u32 = 16;

/// How a cube's level 0 was made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CubeMade {
    /// Six faces uploaded as they are.
    Uploaded,
    /// Converted from an equirectangular image by the compute pass.
    GpuConverted,
    /// Converted by the CPU reference, then uploaded.
    CpuConverted,
}

/// A cube texture and how it was made.
pub struct Cube {
    /// The cube, `SHADER_SAMPLED` once its batch has run.
    pub texture: Arc<Texture>,
    /// How level 0 was made.
    pub made: CubeMade,
    /// Whether the source was HDR (faces are then written as EXR, else as 8-bit sRGB).
    pub hdr: bool,
}

impl Cube {
    /// Face size of level 0.
    pub fn size(&self) -> u32 {
        self.texture.image.desc().extent.width
    }

    /// Mip levels.
    pub fn levels(&self) -> u32 {
        self.texture.image.desc().mip_levels
    }

    /// One line for the render report.
    pub fn describe(&self) -> String {
        let how = match self.made {
            CubeMade::Uploaded => "uploaded",
            CubeMade::GpuConverted => "converted on the GPU",
            CubeMade::CpuConverted => "converted on the CPU",
        };
        let mips = match self.texture.path {
            MipPath::Blit => "blitted",
            MipPath::Cpu => "CPU",
            MipPath::None | MipPath::Given => "given",
        };
        let d = self.texture.image.desc();
        format!("{}² {:?} cube, {how}, {} levels ({mips})", self.size(), d.format, d.mip_levels)
    }
}

/// Choices about how the cube is made.
#[derive(Clone, Copy, Debug)]
pub struct CubeOptions {
    /// Convert an equirectangular source with the CPU reference even where the GPU could.
    pub cpu_conversion: bool,
    /// Make the chain on the CPU even where blits work.
    pub cpu_mips: bool,
    /// Make a full chain (skybox and reflections minify; a bake may want level 0 only).
    pub mipmaps: bool,
}

impl Default for CubeOptions {
    fn default() -> Self {
        Self { cpu_conversion: false, cpu_mips: false, mipmaps: true }
    }
}

/// The equirectangular-to-cube compute pipeline, made once per renderer when a scene needs it.
pub struct Converter {
    pipeline: ComputePipeline,
}

impl Converter {
    /// Compiles the conversion pipeline.
    pub fn new(ctx: &Context) -> Result<Self, GpuError> {
        Ok(Self { pipeline: shaders::compute(ctx, shaders::Shader::EquirectToCube, "ashlar equirect to cube")? })
    }
}

/// The file an environment came from, for messages.
fn source_name(env: &Environment) -> String {
    match &env.source {
        EnvironmentSource::Equirect(p) | EnvironmentSource::Cross(p) => p.display().to_string(),
        EnvironmentSource::Faces(p) => p[0].parent().map_or_else(|| "faces".into(), |d| format!("{} (faces)", d.display())),
        EnvironmentSource::TestPattern(n) => format!("test pattern {n}"),
    }
}

/// Stages `env`'s cube into `staging`: uploads, and the conversion pass where one is needed.
/// `converter` is called only when the GPU conversion runs.
pub fn stage_cube(
    device: &Device,
    converter: impl FnOnce() -> Result<Arc<Converter>, GpuError>,
    samplers: &Arc<SamplerCache>,
    staging: &mut Staging,
    env: &Environment,
    options: &CubeOptions,
) -> Result<Cube> {
    let what = source_name(env);
    let image = env.image.as_ref().ok_or_else(|| super::RenderError::EnvironmentNotDecoded { what: what.to_string() })?;
    let max = device.limits().max_image_dimension_cube;
    let size = env.face_size().unwrap_or(1);
    if size > max {
        return Err(super::RenderError::CubeFaceTooLarge { what: what.to_string(), size, max }.into());
    }
    let name = format!("ashlar environment {what}");
    match &**image {
        EnvironmentImage::Faces(faces) => {
            let texture = upload_faces(device, staging, &name, faces, options)?;
            Ok(Cube { texture, made: CubeMade::Uploaded, hdr: faces.hdr })
        }
        EnvironmentImage::Equirect { image, hdr } => {
            let mips = options.mipmaps && size > 1;
            let gpu = !options.cpu_conversion
                && format_supports(device, HDR_FORMAT, vk::FormatFeatureFlags::STORAGE_IMAGE | vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR)
                && (!mips || (can_blit(device, HDR_FORMAT) && !options.cpu_mips));
            if !gpu {
                let linear = if *hdr { image.clone() } else { linearize(image) };
                let faces = FaceBytes::from_f32(&equirect_to_cube(&linear, size), true);
                let texture = upload_faces(device, staging, &name, &faces, options)?;
                return Ok(Cube { texture, made: CubeMade::CpuConverted, hdr: *hdr });
            }
            let texture = stage_conversion(device, converter()?, samplers, staging, &name, image, *hdr, size, mips)?;
            Ok(Cube { texture, made: CubeMade::GpuConverted, hdr: *hdr })
        }
    }
}

/// 8-bit values (sRGB-encoded, /255) to linear light; alpha stays.
fn linearize(image: &RgbaF32) -> RgbaF32 {
    let texels = image.texels.iter().enumerate().map(|(i, &v)| if i % 4 == 3 { v } else { crate::color::srgb_to_linear(v) }).collect();
    RgbaF32 { texels, ..*image }
}

/// The bytes of texels in `format`: 8-bit values as they are, HDR as half floats.
fn texel_bytes(texels: &[f32], hdr: bool) -> Vec<u8> {
    if hdr {
        mips_cpu::encode(texels, Encoding::Float16)
    } else {
        texels.iter().map(|&v| (v.clamp(0.0, 1.0) * 255.0).round() as u8).collect()
    }
}

/// Uploads the faces from the bytes they are held in: no copy but the staging buffer's.
fn upload_faces(device: &Device, staging: &mut Staging, name: &str, faces: &FaceBytes, options: &CubeOptions) -> Result<Arc<Texture>> {
    let format = if faces.hdr { HDR_FORMAT } else { LDR_FORMAT };
    let levels = std::slice::from_ref(&faces.bytes);
    let desc = TextureDesc {
        kind: ImageKind::Cube,
        depth_or_layers: 6,
        mipmaps: options.mipmaps && faces.size > 1,
        force_cpu_mips: options.cpu_mips,
        ..TextureDesc::d2(faces.size, faces.size, format, levels)
    };
    Ok(Texture::create(device, staging, name, &desc)?)
}

/// Uploads the equirectangular image and adds the pass that converts it into a new cube.
#[allow(clippy::too_many_arguments)]
fn stage_conversion(
    device: &Device,
    converter: Arc<Converter>,
    samplers: &Arc<SamplerCache>,
    staging: &mut Staging,
    name: &str,
    image: &RgbaF32,
    hdr: bool,
    size: u32,
    mips: bool,
) -> Result<Arc<Texture>> {
    let format = if hdr { HDR_FORMAT } else { LDR_FORMAT };
    let levels = [texel_bytes(&image.texels, hdr)];
    let source = Texture::create(device, staging, &format!("{name} equirect"), &TextureDesc::d2(image.width, image.height, format, &levels))?;
    let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC | vk::ImageUsageFlags::TRANSFER_DST;
    let levels = if mips { full_mip_count(size, size, 1) } else { 1 };
    let cube = Image::new(device, name, ImageDesc::cube(HDR_FORMAT, size, usage).with_mips(levels))?;
    let storage = View::level_array(device, &cube, 0, &format!("{name} level 0 storage"))?;
    let layout = &converter.pipeline.layout;
    let pool = DescriptorPool::new(device, layout, &[(0, 1)])?;
    let set = pool.allocate(layout, 0)?;
    // Longitude wraps, latitude clamps at the poles, as in the CPU reference.
    let info = SamplerInfo {
        mipmap: vk::SamplerMipmapMode::NEAREST,
        address: [vk::SamplerAddressMode::REPEAT, vk::SamplerAddressMode::CLAMP_TO_EDGE, vk::SamplerAddressMode::CLAMP_TO_EDGE],
        ..SamplerInfo::default()
    };
    let sampler = samplers.get(&info, "ashlar equirect sampler")?;
    write_image(device, set, 0, vk::DescriptorType::SAMPLED_IMAGE, source.image.view(), vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
    write_sampler(device, set, 1, sampler);
    write_image(device, set, 2, vk::DescriptorType::STORAGE_IMAGE, storage.raw(), vk::ImageLayout::GENERAL);
    let path = if levels > 1 { MipPath::Blit } else { MipPath::None };
    let cube = Arc::new(Texture::from_image(cube, path));
    staging.push_pass(Box::new(ConvertPass {
        push: [size, image.width, image.height, MAX_SAMPLES],
        set,
        _pool: pool,
        _storage: storage,
        _source: source,
        cube: cube.clone(),
        converter,
        _samplers: samplers.clone(),
    }));
    Ok(cube)
}

/// The recorded conversion, owning what its commands use until the batch has executed.
struct ConvertPass {
    push: [u32; 4],
    set: vk::DescriptorSet,
    // Drop order: the set's pool, the view, then the images it shows.
    _pool: DescriptorPool,
    _storage: View,
    _source: Arc<Texture>,
    cube: Arc<Texture>,
    converter: Arc<Converter>,
    _samplers: Arc<SamplerCache>,
}

impl Pass for ConvertPass {
    fn record(&self, device: &Device, cmd: vk::CommandBuffer) {
        let image = &self.cube.image;
        transition(device, cmd, &[(image, image.level_range(0), Access::UNDEFINED, Access::COMPUTE_WRITE)]);
        let n = self.push[0];
        // SAFETY: `cmd` is recording outside a render pass (staging records passes after its
        // copies); the set and pipeline are owned by this pass, which the batch keeps until
        // it has executed.
        unsafe { self.converter.pipeline.dispatch(cmd, &[self.set], bytemuck::bytes_of(&self.push), [n, n, 6], [8, 8, 1]) };
        record_chain_after(device, cmd, image, Access::COMPUTE_WRITE);
    }
}

/// What the materials reading an environment need beyond its cube.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EnvNeeds {
    /// The Phong exponents of the glossy materials: a lobe is prefiltered for each.
    pub glossy: Vec<f32>,
    /// Some material is lit by the environment: project it onto SH.
    pub irradiance: bool,
}

/// The environment's descriptor set: its cube, a trilinear sampler, its uniforms and, where
/// asked for, the glossy lobes and the SH irradiance.
pub struct GpuEnvironment {
    pub(crate) set: vk::DescriptorSet,
    _cube: Cube,
    /// Each lobe's cube and samples a texel.
    glossy: Vec<(Arc<Texture>, u32)>,
    /// The lobes `glossy` holds, by slot.
    pub(crate) lobes: GlossyLobes,
    _uniform: Buffer,
    _pool: DescriptorPool,
}

impl GpuEnvironment {
    /// Makes the set for `cube` from set [`ENV_SET`] of `layout` (every pipeline that reads the
    /// environment defines it identically), rotated by `rotation` (map to world) and scaled by
    /// `exposure_scale`, staging the passes `needs` asks for.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        device: &Device,
        layout: &PipelineLayout,
        samplers: &Arc<SamplerCache>,
        staging: &mut Staging,
        ibl: impl FnOnce() -> Result<Arc<IblPipelines>, GpuError>,
        cube: Cube,
        needs: &EnvNeeds,
        glossy_options: &GlossyOptions,
        rotation: glam::DMat3,
        exposure_scale: f32,
    ) -> Result<Self> {
        layout.expect_uniform(ENV_SET, binding::ENV_UNIFORM, std::mem::size_of::<EnvironmentUniforms>())?;
        let pool = DescriptorPool::new(device, layout, &[(ENV_SET, 1)])?;
        let set = pool.allocate(layout, ENV_SET)?;
        let size = std::mem::size_of::<EnvironmentUniforms>() as u64;
        let usage = vk::BufferUsageFlags::UNIFORM_BUFFER | vk::BufferUsageFlags::STORAGE_BUFFER;
        let mut uniform = Buffer::new(device, "ashlar environment uniforms", size, usage, MemoryLocation::CpuToGpu)?;
        let ibl = if !needs.glossy.is_empty() || needs.irradiance { Some(ibl()?) } else { None };
        let lobes = GlossyLobes::for_shininess(&needs.glossy);
        let glossy = match &ibl {
            Some(p) if !needs.glossy.is_empty() => stage_glossy(device, p, samplers, staging, &cube.texture, &lobes, glossy_options)?,
            _ => Vec::new(),
        };
        if let (Some(p), true) = (&ibl, needs.irradiance) {
            stage_irradiance(device, p, samplers, staging, &cube.texture, uniform.raw())?;
        }
        let u = EnvironmentUniforms {
            sh: [[0.0; 4]; 9],
            // World to map: the inverse (transpose) of the rotation.
            rotation: glam::Mat4::from_mat3(rotation.transpose().as_mat3()).to_cols_array_2d(),
            params: [exposure_scale, 0.0, needs.irradiance as u32 as f32, 0.0],
        };
        // The SH pass writes bytes 0..144 later, on the GPU; the host writes the rest now.
        let tail = std::mem::offset_of!(EnvironmentUniforms, rotation);
        uniform.write(tail, &bytemuck::bytes_of(&u)[tail..])?;
        if !needs.irradiance {
            uniform.write(0, &bytemuck::bytes_of(&u)[..tail])?;
        }
        let sampler = cube_sampler(samplers)?;
        let read = vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL;
        write_image(device, set, binding::ENV_MAP, vk::DescriptorType::SAMPLED_IMAGE, cube.texture.image.view(), read);
        write_sampler(device, set, binding::ENV_MAP + 1, sampler);
        write_uniform(device, set, binding::ENV_UNIFORM, &uniform, 0, size);
        // Every binding is written: slots no material reads hold the environment itself.
        for slot in 0..MAX_GLOSSY_LOBES {
            let texture = glossy.get(slot).map_or(&cube.texture, |g| &g.0);
            write_image(device, set, GLOSSY_BINDING + slot as u32, vk::DescriptorType::SAMPLED_IMAGE, texture.image.view(), read);
        }
        device.set_name(set, "ashlar environment set");
        Ok(Self { set, _cube: cube, glossy, lobes, _uniform: uniform, _pool: pool })
    }

    /// Lines for the render report: the glossy lobes and irradiance, made or not.
    pub fn describe_extras(&self, needs: &EnvNeeds) -> String {
        let glossy = match self.glossy.is_empty() {
            true => "no glossy lobes".to_string(),
            false => {
                let each: Vec<String> = self.lobes.alphas().iter().zip(&self.glossy).map(|(a, (g, n))| format!("α {a:.3} {}² {n} samples", g.image.desc().extent.width)).collect();
                format!("glossy lobes (GGX) {}", each.join(", "))
            }
        };
        let sh = if needs.irradiance { "SH irradiance (9 coefficients)" } else { "no irradiance" };
        format!("{glossy}, {sh}")
    }
}
