//! Graphics pipelines for dynamic rendering, and a `VkPipelineCache` persisted on disk.
//!
//! Lavapipe compiles every pipeline through LLVM, which dominates a cold render; the cache file
//! (keyed by the device's `pipelineCacheUUID`) makes the second run skip that. It is read and
//! written only in the folder the caller names; with none, the cache lives in memory.

use std::path::PathBuf;

use ash::vk;

use super::descriptors::PipelineLayout;
use super::error::{GpuError, VkCheck};
use super::shader::{ShaderModule, ShaderStage};
use super::Device;

pub struct PipelineCache {
    device: Device,
    pub raw: vk::PipelineCache,
    path: Option<PathBuf>,
    /// Bytes loaded from disk: a warm start, when non-zero.
    pub loaded_bytes: usize,
}

impl PipelineCache {
    pub fn open(device: &Device, dir: Option<PathBuf>) -> Result<Self, GpuError> {
        let uuid: String = device.adapter.properties.pipeline_cache_uuid.iter().map(|b| format!("{b:02x}")).collect();
        let path = dir.map(|d| d.join(format!("pipelines-{uuid}.bin")));
        // The driver checks the header (vendor, device, UUID) and ignores data that does not fit.
        let data = path.as_deref().map(read_cache).unwrap_or_default();
        let info = vk::PipelineCacheCreateInfo::default().initial_data(&data);
        // SAFETY: a valid device; the driver checks the initial data's header and rejects what does not fit.
        let raw = match unsafe { device.raw.create_pipeline_cache(&info, None) } {
            Ok(c) => c,
            Err(_) if !data.is_empty() => {
                log::warn!("ignoring an unusable pipeline cache file");
                let empty = vk::PipelineCacheCreateInfo::default();
                // SAFETY: a valid device and an empty create info.
                unsafe { device.raw.create_pipeline_cache(&empty, None) }.check("vkCreatePipelineCache")?
            }
            Err(e) => return Err(GpuError::Vk { call: "vkCreatePipelineCache", result: e }),
        };
        Ok(Self { device: device.clone(), raw, path, loaded_bytes: data.len() })
    }

    /// Writes the cache atomically (temp file, then rename), so concurrent runs never see half.
    pub fn save(&self) {
        let Some(path) = &self.path else { return };
        // SAFETY: the cache belongs to this device and no pipeline is being created from it now.
        let data = match unsafe { self.device.raw.get_pipeline_cache_data(self.raw) } {
            Ok(d) => d,
            Err(e) => return log::warn!("reading pipeline cache: {e}"),
        };
        let tmp = path.with_extension(format!("tmp{}", std::process::id()));
        let result = path
            .parent()
            .map_or(Ok(()), std::fs::create_dir_all)
            .and_then(|_| std::fs::write(&tmp, &data))
            .and_then(|_| std::fs::rename(&tmp, path));
        if let Err(e) = result {
            let _ = std::fs::remove_file(&tmp);
            log::warn!("saving pipeline cache to {}: {e}", path.display());
        }
    }
}

/// The largest pipeline cache file read; lavapipe's for every permutation is a few MB.
pub const MAX_CACHE_BYTES: u64 = 256 << 20;

/// The cache file's bytes, or none (a miss, with a warning) when it is not a regular file or is
/// larger than [`MAX_CACHE_BYTES`]: a cache is an optimisation, never a reason to hang or to
/// read gigabytes.
fn read_cache(path: &std::path::Path) -> Vec<u8> {
    use std::io::Read;
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // Not blocking on a FIFO in the cache's place.
        options.custom_flags(libc::O_NONBLOCK);
    }
    let Ok(mut file) = options.open(path) else { return Vec::new() };
    let meta = match file.metadata() {
        Ok(m) if m.is_file() && m.len() <= MAX_CACHE_BYTES => m,
        Ok(m) => {
            let why = if m.is_file() { format!("it is {} bytes, above the {MAX_CACHE_BYTES}-byte cap", m.len()) } else { "it is not a regular file".into() };
            log::warn!("ignoring the pipeline cache {}: {why}", path.display());
            return Vec::new();
        }
        Err(_) => return Vec::new(),
    };
    let mut data = Vec::with_capacity(meta.len() as usize);
    match file.by_ref().take(MAX_CACHE_BYTES).read_to_end(&mut data) {
        Ok(_) => data,
        Err(e) => {
            log::warn!("ignoring the pipeline cache {}: {e}", path.display());
            Vec::new()
        }
    }
}

impl Drop for PipelineCache {
    fn drop(&mut self) {
        self.save();
        // SAFETY: ashlar created the cache; pipelines made from it do not need it any more.
        unsafe { self.device.raw.destroy_pipeline_cache(self.raw, None) };
    }
}

/// One vertex attribute in its own tightly packed stream (binding = location). Separate streams
/// let a permutation that needs no UVs bind and upload none.
#[derive(Clone, Copy, Debug)]
pub struct VertexStream {
    pub location: u32,
    pub format: vk::Format,
    pub stride: u32,
}

pub struct GraphicsDesc<'a> {
    pub vertex: &'a ShaderModule,
    pub fragment: &'a ShaderModule,
    pub layout: &'a PipelineLayout,
    pub streams: &'a [VertexStream],
    pub color_format: vk::Format,
    pub depth_format: vk::Format,
    pub samples: vk::SampleCountFlags,
    pub cull_mode: vk::CullModeFlags,
    /// The depth test; [`DepthTest::OPAQUE`] for meshes.
    pub depth: DepthTest,
    /// Blends over the target with straight alpha (colour `src·α + dst·(1 − α)`, alpha
    /// `α + dst·(1 − α)`, so the result's alpha is its coverage) rather than replacing it.
    pub blend: bool,
    /// Tessellation stages between the vertex and fragment stages; `None` draws triangle lists.
    pub tessellation: Option<Tessellation<'a>>,
}

/// The tessellation part of a [`GraphicsDesc`]: the pipeline then draws patch lists of
/// `patch_control_points` vertices each.
#[derive(Clone, Copy)]
pub struct Tessellation<'a> {
    pub control: &'a ShaderModule,
    pub evaluation: &'a ShaderModule,
    pub patch_control_points: u32,
}

/// How a pipeline tests and writes depth.
#[derive(Clone, Copy, Debug)]
pub struct DepthTest {
    pub compare: vk::CompareOp,
    pub write: bool,
}

impl DepthTest {
    /// Nearest wins, and is written.
    pub const OPAQUE: DepthTest = DepthTest { compare: vk::CompareOp::LESS, write: true };
    /// Drawn where nothing nearer than the far plane was: a background after opaque geometry.
    pub const BACKGROUND: DepthTest = DepthTest { compare: vk::CompareOp::LESS_OR_EQUAL, write: false };
    /// Tested against opaque geometry but not written: blended surfaces drawn back to front,
    /// so a nearer one does not hide a farther one drawn after it.
    pub const TRANSLUCENT: DepthTest = DepthTest { compare: vk::CompareOp::LESS, write: false };
}

pub struct Pipeline {
    device: Device,
    pub raw: vk::Pipeline,
}

impl Pipeline {
    pub fn graphics(device: &Device, cache: &PipelineCache, desc: &GraphicsDesc) -> Result<Self, GpuError> {
        check_vertex_inputs(desc)?;
        if let Some(t) = &desc.tessellation {
            check_tessellation(device, desc.layout, t)?;
        }
        let stage = |flags, module: &ShaderModule| {
            vk::PipelineShaderStageCreateInfo::default().stage(flags).module(module.raw).name(c"main")
        };
        let mut stages = vec![stage(vk::ShaderStageFlags::VERTEX, desc.vertex)];
        if let Some(t) = &desc.tessellation {
            stages.push(stage(vk::ShaderStageFlags::TESSELLATION_CONTROL, t.control));
            stages.push(stage(vk::ShaderStageFlags::TESSELLATION_EVALUATION, t.evaluation));
        }
        stages.push(stage(vk::ShaderStageFlags::FRAGMENT, desc.fragment));
        let bindings: Vec<_> = desc
            .streams
            .iter()
            .map(|s| vk::VertexInputBindingDescription { binding: s.location, stride: s.stride, input_rate: vk::VertexInputRate::VERTEX })
            .collect();
        let attributes: Vec<_> = desc
            .streams
            .iter()
            .map(|s| vk::VertexInputAttributeDescription { location: s.location, binding: s.location, format: s.format, offset: 0 })
            .collect();
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes);
        let topology = match desc.tessellation {
            Some(_) => vk::PrimitiveTopology::PATCH_LIST,
            None => vk::PrimitiveTopology::TRIANGLE_LIST,
        };
        let assembly = vk::PipelineInputAssemblyStateCreateInfo::default().topology(topology);
        // Lower-left is OpenGL's domain origin, under which an evaluation shader's `ccw` with
        // p = u·p0 + v·p1 + w·p2 keeps the patch's own winding (Vulkan's default flips it; the
        // tessellation tests draw a patch with back faces culled to hold this).
        let mut domain = vk::PipelineTessellationDomainOriginStateCreateInfo::default()
            .domain_origin(vk::TessellationDomainOrigin::LOWER_LEFT);
        let points = desc.tessellation.map_or(0, |t| t.patch_control_points);
        let tessellation = vk::PipelineTessellationStateCreateInfo::default().patch_control_points(points).push_next(&mut domain);
        let viewport = vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(desc.cull_mode)
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .line_width(1.0);
        let multisample = vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(desc.samples);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(true)
            .depth_write_enable(desc.depth.write)
            .depth_compare_op(desc.depth.compare);
        let mut attachment = vk::PipelineColorBlendAttachmentState::default().color_write_mask(vk::ColorComponentFlags::RGBA);
        if desc.blend {
            attachment = attachment
                .blend_enable(true)
                .src_color_blend_factor(vk::BlendFactor::SRC_ALPHA)
                .dst_color_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
                .color_blend_op(vk::BlendOp::ADD)
                .src_alpha_blend_factor(vk::BlendFactor::ONE)
                .dst_alpha_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
                .alpha_blend_op(vk::BlendOp::ADD);
        }
        let blend_attachments = [attachment];
        let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
        let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let color_formats = [desc.color_format];
        let mut rendering = vk::PipelineRenderingCreateInfo::default()
            .color_attachment_formats(&color_formats)
            .depth_attachment_format(desc.depth_format);
        let mut info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&assembly)
            .viewport_state(&viewport)
            .rasterization_state(&raster)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&blend)
            .dynamic_state(&dynamic)
            .layout(desc.layout.raw)
            .push_next(&mut rendering);
        if desc.tessellation.is_some() {
            info = info.tessellation_state(&tessellation);
        }
        // SAFETY: every pointer in `info` refers to locals and modules alive for the call.
        let raw = unsafe { device.raw.create_graphics_pipelines(cache.raw, &[info], None) }
            .map_err(|(_, e)| GpuError::Vk { call: "vkCreateGraphicsPipelines", result: e })?[0];
        Ok(Self { device: device.clone(), raw })
    }
}

/// The device must have tessellation enabled, the modules must be the stages they are given
/// as, the patch size within the device's limit, and the layout must have been made with them
/// (every binding they use visible to their stage).
fn check_tessellation(device: &Device, layout: &PipelineLayout, t: &Tessellation) -> Result<(), GpuError> {
    if !device.supports_tessellation() {
        return Err(GpuError::Unsupported("this device has no tessellationShader feature enabled".into()));
    }
    for (module, want) in [(t.control, ShaderStage::TessControl), (t.evaluation, ShaderStage::TessEval)] {
        if module.stage != want {
            return Err(GpuError::Interface(format!("a {:?} module was given as the {want:?} stage", module.stage)));
        }
        for b in module.reflection.bindings {
            let seen = layout.bindings.iter().find(|(l, _)| l.set == b.set && l.binding == b.binding);
            if !seen.is_some_and(|(_, stages)| stages.contains(want.flags())) {
                return Err(GpuError::Interface(format!(
                    "set {} binding {} (`{}`) of the {want:?} stage is not in the pipeline layout for that stage",
                    b.set, b.binding, b.name
                )));
            }
        }
    }
    let max = device.limits().max_tessellation_patch_size;
    if t.patch_control_points == 0 || t.patch_control_points > max {
        return Err(GpuError::Unsupported(format!("{} control points per patch (the device allows 1..={max})", t.patch_control_points)));
    }
    Ok(())
}

/// The streams must feed exactly the inputs the vertex shader declares, with matching formats.
fn check_vertex_inputs(desc: &GraphicsDesc) -> Result<(), GpuError> {
    let declared = desc.vertex.reflection.vertex_inputs;
    if desc.vertex.reflection.bindings.is_empty() && declared.is_empty() && !desc.streams.is_empty() {
        // A glslang-only stage has no reflection; nothing to check against.
        return Ok(());
    }
    for input in declared {
        let stream = desc.streams.iter().find(|s| s.location == input.location).ok_or_else(|| {
            GpuError::Interface(format!("vertex input `{}` (location {}) has no stream", input.name, input.location))
        })?;
        if input.format.vk_format() != Some(stream.format) {
            return Err(GpuError::Interface(format!(
                "vertex input `{}` (location {}) is {:?} but its stream is {:?}",
                input.name, input.location, input.format, stream.format
            )));
        }
    }
    if let Some(extra) = desc.streams.iter().find(|s| !declared.iter().any(|i| i.location == s.location)) {
        return Err(GpuError::Interface(format!("stream at location {} feeds no vertex input", extra.location)));
    }
    Ok(())
}

impl Drop for Pipeline {
    fn drop(&mut self) {
        // SAFETY: ashlar created the pipeline; every submit using it was waited for.
        unsafe { self.device.raw.destroy_pipeline(self.raw, None) };
    }
}
