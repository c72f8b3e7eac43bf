//! The seed's fractal value noise over a grid, on the GPU (`shaders/noise.comp`) and on the CPU
//! (`model::noise`, in f64), with identical arguments and layouts so that a caller (the
//! `ashlar noise` CLI, the tests) can swap one for the other.
//!
//! A grid is `size` = [W, H, D] samples, x fastest: sample (i, j, k) sits at
//! `origin + (i, j, k) · scale` and is at index `i + W·(j + H·k)`.
//!
//! The GPU writes a grid into a storage buffer ([`noise_on_gpu`]) or into a caller's R32_SFLOAT
//! 2D or 3D storage image ([`NoiseImagePass`], which an upload batch can record; read back by
//! [`noise_image_on_gpu`]). Both shaders call one sample function (`shaders/noise_grid.glsl`),
//! so the two hold the same bits.
//!
//! Large coordinates: with an integer lacunarity the noise is periodic with the period n in
//! every octave, so the origin is reduced modulo n in f64 before anything else. The GPU then
//! receives it, and the scale, as an integer cell (mod n) plus a 64-bit fixed-point fraction, and
//! the shader keeps each octave's coordinate in that form, exactly (see `shaders/noise.glsl`).
//! Only the fraction inside one cell ever becomes an f32, so noise at 1e9 + x matches noise at
//! (1e9 mod n) + x, and the GPU is as precise as the f64 reference at any coordinate.
//! A non-integer lacunarity has no such form ([`noise_gpu_exact`] says which case applies): the
//! GPU then evaluates in plain f32, accurate near the origin only.

use ash::vk;

use std::sync::Arc;

use super::noise_push::{push, Push};
pub use super::noise_push::noise_gpu_exact;
use super::noise_rows::GpuNoiseRows;
use crate::model::noise_grid::{check_grid, show};
use super::shaders;
use crate::gpu::compute::ComputePipeline;
use crate::gpu::descriptors::{write_image, DescriptorPool};
use crate::gpu::format_supports;
use crate::gpu::{Access, Context, Device, GpuError, Image, ImageDesc, ImageKind, Pass, Readback};
use crate::model::noise::Noise;
use crate::Result;

/// The same grid as [`noise_on_cpu`](crate::model::noise_on_cpu) (same arguments, same layout), computed on `ctx`'s device
/// in one submit and read back. See [`noise_gpu_exact`] for when it matches the CPU at any
/// coordinate (integer lacunarity: within ~1e-6 anywhere) and when it is plain f32.
///
/// Errors name the parameter, as [`noise_on_cpu`](crate::model::noise_on_cpu)'s, and also a `size` whose buffer exceeds the
/// device's `maxStorageBufferRange` ([`GpuError::Unsupported`], exit 2 in the CLI).
pub fn noise_on_gpu(ctx: &Context, noise: &Noise, size: [u32; 3], origin: [f64; 3], scale: f64) -> Result<Vec<f32>> {
    let mut grid = GpuNoiseRows::new(ctx, noise, size, origin, scale, u64::MAX)?;
    let rows = grid.band_rows();
    Ok(grid.rows(0, rows)?.to_vec())
}

/// The image [`noise_image_on_gpu`] writes a `size` grid of `dims`-dimensional noise into: 2D
/// for `dims` ≤ 2 with one slice (`size[2]` = 1), 3D otherwise.
pub(crate) fn noise_image_kind(dims: u32, size: [u32; 3]) -> ImageKind {
    if dims <= 2 && size[2] == 1 {
        ImageKind::D2
    } else {
        ImageKind::D3
    }
}

/// The pipeline that writes noise into a 2D or a 3D R32_SFLOAT storage image
/// (`shaders/noise_image2d.comp`, `noise_image3d.comp`; both share `noise_grid.glsl`'s sample
/// with `noise.comp`). Made once, it can fill any number of images of its kind.
pub(crate) struct NoiseImagePipeline {
    kind: ImageKind,
    pipeline: ComputePipeline,
}

impl NoiseImagePipeline {
    /// The pipeline for images of `kind`: [`ImageKind::D2`] or [`ImageKind::D3`].
    pub(crate) fn new(ctx: &Context, kind: ImageKind) -> Result<Self> {
        let file = match kind {
            ImageKind::D2 => shaders::Shader::NoiseImage2d,
            ImageKind::D3 => shaders::Shader::NoiseImage3d,
            other => return Err(GpuError::Unsupported(format!("noise is written into 2D or 3D images, not {other:?}")).into()),
        };
        let pipeline = shaders::compute(ctx, file, &format!("ashlar noise into a {kind:?} image"))?;
        pipeline.layout.expect_push_constant(std::mem::size_of::<Push>())?;
        Ok(Self { kind, pipeline })
    }
}

/// A fill of a caller's R32_SFLOAT image with fractal noise, ready to be recorded into any
/// command buffer (as a [`Pass`] of an upload batch, or by hand): texel (i, j, k) of level 0
/// gets the sample [`noise_on_cpu`](crate::model::noise_on_cpu) puts at index i + W·(j + H·k), for the grid of the image's
/// extent, `origin` and `scale`. The same bits as [`noise_on_gpu`]'s buffer.
///
/// The image must be [`ImageKind::D2`] or [`ImageKind::D3`] (the pipeline's kind),
/// `R32_SFLOAT`, with `STORAGE` usage, one level and one layer. A 2D image holds the k = 0
/// slice of any noise; a 3D one holds every slice.
///
/// Layouts (see [`Pass::record`]): at entry the image may be in whatever state its tracking
/// says ([`Image::state`]: UNDEFINED for a new image); the pass first records one barrier from
/// that state to [`Access::COMPUTE_WRITE`] (GENERAL layout, COMPUTE_SHADER stage,
/// SHADER_STORAGE_WRITE access), which also orders earlier reads of the image before the writes,
/// then the dispatch. At exit the image is in [`Access::COMPUTE_WRITE`] and tracked so: the
/// caller's next barrier (`Image::transition_to`, e.g. to TRANSFER_SRC for a blit or a
/// [`crate::gpu::Readback`]) must start from COMPUTE_SHADER / SHADER_STORAGE_WRITE in GENERAL.
pub(crate) struct NoiseImagePass {
    push: Push,
    set: vk::DescriptorSet,
    groups: [u32; 3],
    local: [u32; 3],
    // Drop order: the set's pool, then the image its set shows, then the pipeline.
    _pool: DescriptorPool,
    image: Arc<Image>,
    pipeline: Arc<NoiseImagePipeline>,
}

impl NoiseImagePass {
    /// The fill of `rows` of `image` (see the type's requirements; all of a 3D image) with
    /// `noise` from `origin` at spacing `scale`: the grid is the image's extent, so a large
    /// texture made band by band holds the same bits as one made whole. Errors name the
    /// parameter, as [`noise_on_cpu`](crate::model::noise_on_cpu)'s, and an image of the wrong shape, format or usage.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn band(device: &Device, pipeline: Arc<NoiseImagePipeline>, image: Arc<Image>, noise: &Noise, origin: [f64; 3], scale: f64, rows: std::ops::Range<u32>) -> Result<Self> {
        let desc = *image.desc();
        let e = desc.extent;
        let size = [e.width, e.height, e.depth];
        let wrong = |why: String| -> Result<Self> { Err(GpuError::Unsupported(format!("noise into a {} image: {why}", show(size))).into()) };
        if desc.kind != pipeline.kind {
            return wrong(format!("a {:?} image for the {:?} pipeline", desc.kind, pipeline.kind));
        }
        if desc.format != vk::Format::R32_SFLOAT {
            return wrong(format!("format {:?}, not R32_SFLOAT", desc.format));
        }
        if !desc.usage.contains(vk::ImageUsageFlags::STORAGE) {
            return wrong("no STORAGE usage".into());
        }
        if desc.mip_levels != 1 || desc.layers != 1 {
            return wrong(format!("{} levels and {} layers; a storage view has one of each", desc.mip_levels, desc.layers));
        }
        check_grid(noise, size, origin, scale)?;
        let d2 = desc.kind == ImageKind::D2;
        if d2 && (rows.start >= rows.end || rows.end > size[1]) {
            return wrong(format!("rows {rows:?} are not a band of its {}", size[1]));
        }
        let local = if d2 { [8, 8, 1] } else { [4, 4, 4] };
        let extent = if d2 { [size[0], rows.len() as u32, 1] } else { size };
        let groups = [0, 1, 2].map(|a| extent[a].div_ceil(local[a]));
        let max = device.limits().max_compute_work_group_count;
        if (0..3).any(|a| groups[a] > max[a]) {
            return Err(GpuError::Unsupported(format!(
                "`size` {}: needs {}x{}x{} workgroups, above this device's maxComputeWorkGroupCount",
                show(size),
                groups[0],
                groups[1],
                groups[2]
            ))
            .into());
        }
        let layout = &pipeline.pipeline.layout;
        let pool = DescriptorPool::new(device, layout, &[(0, 1)])?;
        let set = pool.allocate(layout, 0)?;
        write_image(device, set, 0, vk::DescriptorType::STORAGE_IMAGE, image.view(), vk::ImageLayout::GENERAL);
        // The image variants read their grid from the push constants like noise.comp and
        // ignore the row length (grid.w).
        let mut push = push(noise, size, origin, scale, size[0]);
        push.lac[2] = rows.start;
        push.lac[3] = rows.len() as u32;
        Ok(Self { push, set, groups, local, _pool: pool, image, pipeline })
    }
}

impl Pass for NoiseImagePass {
    /// Records the barrier into GENERAL and the dispatch; see [`NoiseImagePass`] for the
    /// layouts, stages and accesses at entry and exit.
    fn record(&self, _device: &Device, cmd: vk::CommandBuffer) {
        // The image records its barrier on its own device (the one the pass was made on).
        self.image.transition_to(cmd, Access::COMPUTE_WRITE);
        let grid = [0, 1, 2].map(|a| self.groups[a] * self.local[a]);
        // SAFETY: `Pass::record` is handed a command buffer recording outside a render pass; the
        // set, the image it shows and the pipeline are owned by this pass, which its holder keeps
        // until the commands have executed.
        unsafe { self.pipeline.pipeline.dispatch(cmd, &[self.set], bytemuck::bytes_of(&self.push), grid, self.local) };
    }
}

/// The same grid as [`noise_on_cpu`](crate::model::noise_on_cpu) and [`noise_on_gpu`] (same arguments, same x-fastest
/// layout, the same bits as [`noise_on_gpu`]), computed on `ctx`'s device into an R32_SFLOAT
/// storage image (2D for `dims` ≤ 2 and one slice, else 3D), copied into
/// a host-visible buffer in the same submit and read back.
///
/// Errors name the parameter, as [`noise_on_cpu`](crate::model::noise_on_cpu)'s, and also a `size` above the device's
/// `maxImageDimension2D` or `maxImageDimension3D` ([`GpuError::Unsupported`], exit 2 in the
/// CLI): core Vulkan guarantees only 4096 and 256.
pub fn noise_image_on_gpu(ctx: &Context, noise: &Noise, size: [u32; 3], origin: [f64; 3], scale: f64) -> Result<Vec<f32>> {
    check_grid(noise, size, origin, scale)?;
    let device = ctx.device();
    let limits = device.limits();
    let kind = noise_image_kind(noise.dims, size);
    let (limit, name) = match kind {
        ImageKind::D2 => (limits.max_image_dimension2_d, "maxImageDimension2D"),
        _ => (limits.max_image_dimension3_d, "maxImageDimension3D"),
    };
    if size.iter().any(|&s| s > limit) {
        return Err(GpuError::Unsupported(format!("`size` {} exceeds this device's {name} of {limit}", show(size))).into());
    }
    let format = vk::Format::R32_SFLOAT;
    if !format_supports(device, format, vk::FormatFeatureFlags::STORAGE_IMAGE) {
        return Err(GpuError::Unsupported("this device cannot write R32_SFLOAT storage images".into()).into());
    }
    let usage = vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC;
    let desc = match kind {
        ImageKind::D2 => ImageDesc::d2(format, size[0], size[1], usage),
        _ => ImageDesc::d3(format, size[0], size[1], size[2], usage),
    };
    let image = Arc::new(Image::new(device, "ashlar noise image", desc)?);
    let pipeline = Arc::new(NoiseImagePipeline::new(ctx, kind)?);
    // A 2D image is filled band by band, as noise textures are; a 3D one in one pass.
    let bands: Vec<std::ops::Range<u32>> = match kind {
        ImageKind::D2 => row_bands(size[0], size[1]).collect(),
        // One band, the whole image (a 3D pass ignores its rows).
        _ => std::iter::once(0..size[1]).collect(),
    };
    let passes = bands.into_iter().map(|rows| NoiseImagePass::band(device, pipeline.clone(), image.clone(), noise, origin, scale, rows)).collect::<Result<Vec<_>>>()?;
    let readback = Readback::layer(device, &image, 0, 0, 4)?;
    device.one_shot(|cmd| {
        for pass in &passes {
            pass.record(device, cmd);
        }
        // SAFETY: `one_shot` hands a recording command buffer of this device outside a render
        // pass and waits for it; the readback was made for `image`, and both outlive the wait.
        unsafe { readback.record(device, cmd, &image) };
        Ok(())
    })?;
    let values = readback.bytes()?.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    // Drop order: the passes (each its pool, then its share of the image and the pipeline),
    // the readback's buffer, then the image.
    drop(passes);
    drop(readback);
    drop(image);
    Ok(values)
}

/// Texels one 2D image fill pass makes at most: a large noise texture is made in bands of
/// rows, so an upload can report progress between them (the bits are those of one fill).
const BAND_TEXELS: u64 = 1 << 22;

/// The bands of rows a `w`×`h` 2D image is filled in, top to bottom.
pub(crate) fn row_bands(w: u32, h: u32) -> impl Iterator<Item = std::ops::Range<u32>> {
    let band = (BAND_TEXELS / w.max(1) as u64).clamp(1, h.max(1) as u64) as u32;
    (0..h).step_by(band as usize).map(move |first| first..(first + band).min(h))
}

/// The baseline of `ashlar bench noise` on the GPU: the grid [`noise_on_gpu`] would make, with
/// the same buffer, workgroup size, dispatch shape, submit and readback, but computed by
/// `shaders/noise_fill.comp`, which writes a trivial value per sample (its index's low byte
/// / 255) instead of noise. Errors as [`noise_on_gpu`]'s for `size`.
pub fn fill_on_gpu(ctx: &Context, size: [u32; 3]) -> Result<Vec<f32>> {
    let mut grid = GpuNoiseRows::fill(ctx, size)?;
    let rows = grid.band_rows();
    Ok(grid.rows(0, rows)?.to_vec())
}
