//! Solid textures on the GPU: the material fields the shaders read, and the 3D images of the
//! stored ones, baked by `shaders/solid_voxelize.comp` (or uploaded from a raw file) with a full
//! mip chain by blits. A procedural solid texture makes no image at all: mesh.frag's `_solid`
//! variant evaluates it per fragment.

use std::sync::Arc;

use ash::vk;
use bytemuck::{Pod, Zeroable};
use gpu_allocator::MemoryLocation;

use super::shaders;
use crate::gpu::compute::ComputePipeline;
use crate::gpu::descriptors::{write_image, write_uniform, DescriptorPool};
use crate::gpu::shader::ShaderModule;
use crate::gpu::{can_blit, format_supports, full_mip_count, image_barrier as transition, record_chain_after, Access, Buffer, Context, Device, GpuError};
use crate::gpu::{Image, ImageDesc, ImageKind, MipPath, Pass, Staging, Texture, TextureDesc, View};
use crate::model::solid::{SolidFrame, SolidStorage, SolidTexture, VolumeFormat};
use crate::model::Mesh;
use crate::Result;

/// How a draw's fragment shader reads its solid texture.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SolidKind {
    /// No solid texture.
    None,
    /// Evaluated per fragment.
    Procedural,
    /// Sampled from a 3D image.
    Stored,
}

impl SolidKind {
    /// The kind of a material's solid texture.
    pub fn of(solid: Option<&SolidTexture>) -> Self {
        match solid.map(|s| &s.storage) {
            None => Self::None,
            Some(SolidStorage::Procedural) => Self::Procedural,
            Some(_) => Self::Stored,
        }
    }
}

/// The solid texture's fields of `MaterialUniforms` (`solid_*` in shaders/material.glsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct SolidUniforms {
    /// x: pattern (0 wood, 1 marble, 2 noise), y: 1 = the volume holds colours (rgba8 raw),
    /// z: 1 = band-limited (terms below the footprint fade).
    pub mode: [u32; 4],
    /// The noise's period, octaves, seed and interpolation.
    pub noise: [u32; 4],
    /// Turbulence, ring scale, noise scale, gain.
    pub params: [f32; 4],
    /// rgb: the colour at v = 0; a: the noise's lacunarity.
    pub color0: [f32; 4],
    /// rgb: the colour at v = 1.
    pub color1: [f32; 4],
    /// xyz: the bounds' centre; w: 1 / the longest half-extent.
    pub center: [f32; 4],
    /// xyz: the bounds' lower corner.
    pub min: [f32; 4],
    /// Per axis, (voxels − 1) / (extent · voxels), 0 on a flat axis: with `offset`, object
    /// space to texture coordinates whose voxel centres span the bounds.
    pub scale: [f32; 4],
    /// Per axis, 0.5 / voxels.
    pub offset: [f32; 4],
}

impl SolidUniforms {
    /// The fields for `s` over `frame`, sampling a volume of `voxels` if it is stored.
    pub fn new(s: &SolidTexture, frame: &SolidFrame, voxels: Option<[u32; 3]>) -> Self {
        let [c0, c1] = s.colors;
        let n = &s.noise;
        let colours = matches!(s.storage, SolidStorage::Raw { format: VolumeFormat::Rgba8, .. });
        let mut u = Self {
            mode: [s.pattern.index(), colours as u32, s.band_limit as u32, 0],
            noise: [n.period, n.octaves, n.seed, n.interp.code()],
            params: [s.turbulence, s.ring_scale, s.noise_scale, n.gain as f32],
            color0: [c0[0], c0[1], c0[2], n.lacunarity as f32],
            color1: [c1[0], c1[1], c1[2], 0.0],
            center: [frame.center[0], frame.center[1], frame.center[2], frame.inv_half],
            min: [frame.min[0], frame.min[1], frame.min[2], 0.0],
            ..Self::zeroed()
        };
        if let Some(v) = voxels {
            for (a, &count) in v.iter().enumerate() {
                let (n, e) = (count as f32, frame.extent[a]);
                u.scale[a] = if count > 1 && e > 0.0 { (n - 1.0) / (e * n) } else { 0.0 };
                u.offset[a] = 0.5 / n;
            }
        }
        u
    }
}

/// `Bake` in shaders/solid_voxelize.comp.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct VoxelizeUniforms {
    mode: [u32; 4],
    noise: [u32; 4],
    params: [f32; 4],
    color0: [f32; 4],
    center: [f32; 4],
    lower: [f32; 4],
    extent: [f32; 4],
    voxels: [u32; 4],
}

/// The object-space frame of a mesh's solid texture: its bounds (a point at the origin if empty).
pub fn frame_of(mesh: &Mesh) -> SolidFrame {
    match mesh.bounds() {
        Some(b) => SolidFrame::new(b.min.to_array(), b.max.to_array()),
        None => SolidFrame::new([0.0; 3], [0.0; 3]),
    }
}

/// The bake pipelines, made once per renderer when a scene first stores a solid texture: R8
/// where the device can store to it, else RGBA8 (whose storage is mandatory).
pub struct SolidVoxelizer {
    pipeline: ComputePipeline,
    format: vk::Format,
}

impl SolidVoxelizer {
    /// Compiles the variant for this device's formats.
    pub fn new(ctx: &Context) -> Result<Self, GpuError> {
        let device = ctx.device();
        let r8 = format_supports(device, vk::Format::R8_UNORM, vk::FormatFeatureFlags::STORAGE_IMAGE) && can_blit(device, vk::Format::R8_UNORM);
        let (variant, format) = if r8 { (shaders::VoxelizeFormat::R8, vk::Format::R8_UNORM) } else { (shaders::VoxelizeFormat::Rgba8, vk::Format::R8G8B8A8_UNORM) };
        let module = ShaderModule::new(device, shaders::get(shaders::Shader::SolidVoxelizer(variant)), ctx.shader_compiler())?;
        let pipeline = ComputePipeline::new(device, &ctx.pipeline_cache, module, &format!("ashlar solid voxelize {variant:?}"))?;
        pipeline.layout.expect_uniform(0, 0, std::mem::size_of::<VoxelizeUniforms>())?;
        Ok(Self { pipeline, format })
    }
}

/// A stored solid texture's image and its report line.
pub struct Volume {
    /// The 3D image, sampled once the batch has run.
    pub texture: Arc<Texture>,
    /// What was made, with its bytes.
    pub note: String,
}

/// Stages the 3D image of stored solid texture `s` over `frame`, named `name`.
pub fn stage_volume(device: &Device, bake: &dyn Fn() -> Result<Arc<SolidVoxelizer>, GpuError>, staging: &mut Staging, name: &str, s: &SolidTexture, frame: &SolidFrame) -> Result<Volume> {
    let max = device.limits().max_image_dimension3_d;
    let check = |voxels: [u32; 3], what: &str| -> Result<(), GpuError> {
        match voxels.iter().max() {
            Some(&m) if m > max => Err(GpuError::Unsupported(format!(
                "{name}: {what} {}x{}x{} exceeds this device's maxImageDimension3D of {max} (core Vulkan guarantees 256)",
                voxels[0], voxels[1], voxels[2]
            ))),
            _ => Ok(()),
        }
    };
    match &s.storage {
        SolidStorage::Procedural => Err(super::RenderError::NoVolume { name: name.to_string() }.into()),
        SolidStorage::Voxels { resolution } => {
            let voxels = frame.voxels(*resolution);
            check(voxels, &format!("`resolution = {resolution}` needs a volume of"))?;
            let bake = bake()?;
            let format = bake.format;
            let levels = if can_blit(device, format) { full_mip_count(voxels[0], voxels[1], voxels[2]) } else { 1 };
            let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC | vk::ImageUsageFlags::TRANSFER_DST;
            let image = Image::new(device, name, ImageDesc::d3(format, voxels[0], voxels[1], voxels[2], usage).with_mips(levels))?;
            let storage = View::new(device, &image, vk::ImageViewType::TYPE_3D, image.level_range(0), &format!("{name} storage"))?;
            let longest = frame.extent.iter().fold(0.0f32, |m, &e| m.max(e));
            let steps = voxels.iter().max().map_or(1, |&v| v.max(2) - 1) as f32;
            let base = SolidUniforms::new(s, frame, None);
            let uniforms = VoxelizeUniforms {
                mode: base.mode,
                noise: base.noise,
                params: base.params,
                color0: base.color0,
                center: base.center,
                lower: base.min,
                // The voxel spacing along the longest axis, in pattern units (where it is 2).
                extent: [frame.extent[0], frame.extent[1], frame.extent[2], if s.band_limit { longest / steps * frame.inv_half } else { 0.0 }],
                voxels: [voxels[0], voxels[1], voxels[2], 0],
            };
            let buffer = Buffer::with_data(device, &format!("{name} uniforms"), bytemuck::bytes_of(&uniforms), vk::BufferUsageFlags::UNIFORM_BUFFER, MemoryLocation::CpuToGpu)?;
            let layout = &bake.pipeline.layout;
            let pool = DescriptorPool::new(device, layout, &[(0, 1)])?;
            let set = pool.allocate(layout, 0)?;
            write_uniform(device, set, 0, &buffer, 0, std::mem::size_of::<VoxelizeUniforms>() as u64);
            write_image(device, set, 1, vk::DescriptorType::STORAGE_IMAGE, storage.raw(), vk::ImageLayout::GENERAL);
            let path = if levels > 1 { MipPath::Blit } else { MipPath::None };
            let texture = Arc::new(Texture::from_image(image, path));
            let note = describe(name, "voxelised on the GPU", voxels, format, &texture);
            staging.push_pass(Box::new(VoxelizePass { set, _pool: pool, _storage: storage, _buffer: buffer, out: texture.clone(), bake }));
            Ok(Volume { texture, note })
        }
        SolidStorage::Raw { path, size, format, bytes } => {
            check(*size, &format!("{} is", path.display()))?;
            let vk_format = match format {
                VolumeFormat::R8 => vk::Format::R8_UNORM,
                VolumeFormat::Rgba8 => vk::Format::R8G8B8A8_SRGB,
            };
            // Blits and linear filtering are mandatory for both formats; a device without them
            // would get level 0 alone rather than a CPU chain (which reads four channels).
            let mipmaps = can_blit(device, vk_format);
            let levels = [bytes.to_vec()];
            let desc = TextureDesc { kind: ImageKind::D3, depth_or_layers: size[2], mipmaps, ..TextureDesc::d2(size[0], size[1], vk_format, &levels) };
            let texture = Texture::create(device, staging, name, &desc)?;
            let file = path.file_name().map_or_else(|| path.display().to_string(), |f| f.to_string_lossy().into_owned());
            let note = describe(name, &format!("uploaded from {file}"), *size, vk_format, &texture);
            Ok(Volume { texture, note })
        }
    }
}

/// "NAME: 3D image WxHxD FORMAT, N levels, B bytes, HOW".
fn describe(name: &str, how: &str, voxels: [u32; 3], format: vk::Format, texture: &Texture) -> String {
    let desc = texture.image.desc();
    let texel = if format == vk::Format::R8_UNORM { 1 } else { 4 };
    let bytes: u64 = (0..desc.mip_levels).map(|l| desc.level_texels(l) * texel).sum();
    format!("{name}: 3D image {}x{}x{} {format:?}, {} levels, {bytes} bytes, {how}", voxels[0], voxels[1], voxels[2], desc.mip_levels)
}

struct VoxelizePass {
    set: vk::DescriptorSet,
    // Drop order: the set's pool, the view, the uniforms, then the image.
    _pool: DescriptorPool,
    _storage: View,
    _buffer: Buffer,
    out: Arc<Texture>,
    bake: Arc<SolidVoxelizer>,
}

impl Pass for VoxelizePass {
    fn record(&self, device: &Device, cmd: vk::CommandBuffer) {
        let image = &self.out.image;
        let e = image.desc().extent;
        transition(device, cmd, &[(image, image.level_range(0), Access::UNDEFINED, Access::COMPUTE_WRITE)]);
        // SAFETY: `cmd` is recording outside a render pass; what the dispatch uses is owned by
        // this pass, which the batch keeps until it has executed.
        unsafe { self.bake.pipeline.dispatch(cmd, &[self.set], &[], [e.width, e.height, e.depth], [4, 4, 4]) };
        record_chain_after(device, cmd, image, Access::COMPUTE_WRITE);
    }
}
