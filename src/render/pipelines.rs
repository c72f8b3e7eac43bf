//! The mesh pipelines a scene needs: one permutation per texture-unit count that some
//! material uses, and no others.

use std::collections::BTreeMap;

use ash::vk;

use super::target::{COLOR_FORMAT, DEPTH_FORMAT};
use super::uniforms::{FrameUniforms, MaterialUniforms, ObjectPush, MAX_UNITS};
use super::upload::{FRAME_SET, MATERIAL_SET};
use crate::gpu::descriptors::PipelineLayout;
use crate::gpu::pipeline::{GraphicsDesc, Pipeline, VertexStream};
use crate::gpu::shader::{self, ShaderModule};
use crate::gpu::{Context, GpuError};

pub struct MeshPipeline {
    pub layout: PipelineLayout,
    pub pipeline: Pipeline,
    pub uses_uv: bool,
    _modules: [ShaderModule; 2],
}

const POSITION: VertexStream = VertexStream { location: 0, format: vk::Format::R32G32B32_SFLOAT, stride: 12 };
const NORMAL: VertexStream = VertexStream { location: 1, format: vk::Format::R32G32B32_SFLOAT, stride: 12 };
const UV: VertexStream = VertexStream { location: 2, format: vk::Format::R32G32_SFLOAT, stride: 8 };

impl MeshPipeline {
    pub fn new(ctx: &Context, units: u32, samples: vk::SampleCountFlags) -> Result<Self, GpuError> {
        let device = &ctx.device;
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
        let vs = ShaderModule::new(device, shader::find("mesh.vert", if uses_uv { "uv" } else { "plain" })?, ctx.shader_compiler)?;
        let fs = ShaderModule::new(device, shader::find("mesh.frag", &format!("units{units}"))?, ctx.shader_compiler)?;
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
                color_format: COLOR_FORMAT,
                depth_format: DEPTH_FORMAT,
                samples,
                // OBJ files disagree about winding; draw both sides and let depth sort it out.
                cull_mode: vk::CullModeFlags::NONE,
            },
        )?;
        Ok(Self { layout, pipeline, uses_uv, _modules: [vs, fs] })
    }
}

/// Pipelines by unit count, made only for the counts in `used`.
pub fn for_units(
    ctx: &Context,
    used: impl IntoIterator<Item = u32>,
    samples: vk::SampleCountFlags,
) -> Result<BTreeMap<u32, MeshPipeline>, GpuError> {
    let mut map = BTreeMap::new();
    for units in used {
        if let std::collections::btree_map::Entry::Vacant(e) = map.entry(units) {
            e.insert(MeshPipeline::new(ctx, units, samples)?);
        }
    }
    Ok(map)
}
