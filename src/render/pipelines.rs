//! The mesh pipelines a scene needs: one permutation per texture-unit count that some
//! material uses, for the target's colour format and sample count, and no others.

use std::collections::BTreeMap;
use std::sync::Arc;

use ash::vk;

use super::target::DEPTH_FORMAT;
use super::uniforms::{FrameUniforms, MaterialUniforms, ObjectPush, MAX_UNITS};
use super::upload::{FRAME_SET, MATERIAL_SET};
use crate::gpu::descriptors::PipelineLayout;
use crate::gpu::pipeline::{GraphicsDesc, Pipeline, VertexStream};
use crate::gpu::shader::ShaderModule;
use super::shaders;
use crate::gpu::{Context, GpuError};

/// What a mesh pipeline is made for: its permutation and its target.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct PipelineKey {
    /// Texture units the fragment shader reads.
    pub units: u32,
    /// The colour attachment's format, as its raw value.
    pub format: i32,
    /// The sample count, as its raw value.
    pub samples: u32,
}

/// One permutation's pipeline, layout and shader modules.
pub struct MeshPipeline {
    pub(crate) layout: PipelineLayout,
    pub(crate) pipeline: Pipeline,
    pub(crate) uses_uv: bool,
    _modules: [ShaderModule; 2],
}

const POSITION: VertexStream = VertexStream { location: 0, format: vk::Format::R32G32B32_SFLOAT, stride: 12 };
const NORMAL: VertexStream = VertexStream { location: 1, format: vk::Format::R32G32B32_SFLOAT, stride: 12 };
const UV: VertexStream = VertexStream { location: 2, format: vk::Format::R32G32_SFLOAT, stride: 8 };

impl MeshPipeline {
    /// Compiles the permutation for `units` texture units, drawing into `format` at `samples`.
    pub fn new(ctx: &Context, units: u32, format: vk::Format, samples: vk::SampleCountFlags) -> Result<Self, GpuError> {
        let device = ctx.device();
        if units as usize > MAX_UNITS {
            return Err(GpuError::Unsupported(format!("{units} texture units; at most {MAX_UNITS} are supported")));
        }
        let limits = device.limits();
        if units > limits.max_per_stage_descriptor_sampled_images || units > limits.max_per_stage_descriptor_samplers {
            return Err(GpuError::Unsupported(format!(
                "{units} texture units exceed this device's {} sampled images / {} samplers per stage",
                limits.max_per_stage_descriptor_sampled_images, limits.max_per_stage_descriptor_samplers
            )));
        }
        let uses_uv = units > 0;
        let vs = ShaderModule::new(device, shaders::find("mesh.vert", if uses_uv { "uv" } else { "plain" })?, ctx.shader_compiler())?;
        let fs = ShaderModule::new(device, shaders::find("mesh.frag", &format!("units{units}"))?, ctx.shader_compiler())?;
        let layout = PipelineLayout::from_shaders(device, &[&vs, &fs])?;
        layout.expect_uniform(FRAME_SET, 0, std::mem::size_of::<FrameUniforms>())?;
        layout.expect_uniform(MATERIAL_SET, 0, std::mem::size_of::<MaterialUniforms>())?;
        layout.expect_push_constant(std::mem::size_of::<ObjectPush>())?;
        let streams: &[VertexStream] = if uses_uv { &[POSITION, NORMAL, UV] } else { &[POSITION, NORMAL] };
        let pipeline = Pipeline::graphics(
            device,
            &ctx.pipeline_cache,
            &GraphicsDesc {
                vertex: &vs,
                fragment: &fs,
                layout: &layout,
                streams,
                color_format: format,
                depth_format: DEPTH_FORMAT,
                samples,
                // OBJ files disagree about winding; draw both sides and let depth sort it out.
                cull_mode: vk::CullModeFlags::NONE,
            },
        )?;
        let name = format!("ashlar pipeline units={units} samples={} format={format:?}", samples.as_raw());
        device.set_name(pipeline.raw, &name);
        device.set_name(layout.raw, &format!("{name} layout"));
        device.set_name(vs.raw, &format!("ashlar shader mesh.vert {}", if uses_uv { "uv" } else { "plain" }));
        device.set_name(fs.raw, &format!("ashlar shader mesh.frag units{units}"));
        Ok(Self { layout, pipeline, uses_uv, _modules: [vs, fs] })
    }
}

/// Pipelines already made, shared by every scene a renderer prepares.
#[derive(Default)]
pub struct PipelineSet {
    made: std::sync::Mutex<BTreeMap<PipelineKey, Arc<MeshPipeline>>>,
}

impl PipelineSet {
    /// The pipelines for each unit count in `used`, drawing into `format` at `samples`: made
    /// where missing, shared where already made. Returns them by unit count.
    pub fn for_units(
        &self,
        ctx: &Context,
        used: impl IntoIterator<Item = u32>,
        format: vk::Format,
        samples: vk::SampleCountFlags,
    ) -> Result<BTreeMap<u32, Arc<MeshPipeline>>, GpuError> {
        let mut out = BTreeMap::new();
        let mut made = self.made.lock().map_err(|_| GpuError::Config("pipeline set lock poisoned".into()))?;
        for units in used {
            let key = PipelineKey { units, format: format.as_raw(), samples: samples.as_raw() };
            let p = match made.get(&key) {
                Some(p) => p.clone(),
                None => {
                    let p = Arc::new(MeshPipeline::new(ctx, units, format, samples)?);
                    made.insert(key, p.clone());
                    p
                }
            };
            out.insert(units, p);
        }
        Ok(out)
    }

    /// How many pipelines have been made.
    pub fn len(&self) -> usize {
        self.made.lock().map(|m| m.len()).unwrap_or(0)
    }
}
