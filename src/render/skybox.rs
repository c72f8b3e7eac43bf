//! The skybox: one full-screen triangle at the far plane, drawn after opaque geometry with a
//! `LESS_OR_EQUAL` test and no depth write, so only pixels no mesh covers are shaded; each turns
//! its view ray into a cube lookup.

use ash::vk;

use super::environment::ENV_SET;
use super::shaders;
use super::uniforms::{EnvironmentUniforms, FrameUniforms};
use super::upload::FRAME_SET;
use crate::gpu::descriptors::PipelineLayout;
use super::pipelines::{graphics, Stages};
use crate::gpu::pipeline::{DepthTest, Pipeline};
use crate::gpu::shader::ShaderModule;
use crate::gpu::{Context, GpuError};

/// The skybox pipeline for one colour format and sample count.
pub struct SkyboxPipeline {
    pub(crate) layout: PipelineLayout,
    pub(crate) pipeline: Pipeline,
    _modules: [ShaderModule; 2],
}

impl SkyboxPipeline {
    /// Compiles it for targets of `format` at `samples`.
    pub fn new(ctx: &Context, format: vk::Format, samples: vk::SampleCountFlags) -> Result<Self, GpuError> {
        let device = ctx.device();
        let vs = ShaderModule::new(device, shaders::get(shaders::Shader::SkyboxVert), ctx.shader_compiler())?;
        let fs = ShaderModule::new(device, shaders::get(shaders::Shader::SkyboxFrag), ctx.shader_compiler())?;
        let layout = PipelineLayout::from_shaders(device, &[&vs, &fs])?;
        layout.expect_uniform(FRAME_SET, super::shaders::binding::FRAME, std::mem::size_of::<FrameUniforms>())?;
        layout.expect_uniform(ENV_SET, super::shaders::binding::ENV_UNIFORM, std::mem::size_of::<EnvironmentUniforms>())?;
        let pipeline = graphics(ctx, Stages { vertex: &vs, fragment: &fs, tessellation: None }, &layout, &[], format, samples, DepthTest::BACKGROUND, false)?;
        let name = format!("ashlar skybox samples={} format={format:?}", samples.as_raw());
        device.set_name(pipeline.raw, &name);
        device.set_name(layout.raw, &format!("{name} layout"));
        device.set_name(vs.raw, "ashlar shader skybox.vert");
        device.set_name(fs.raw, "ashlar shader skybox.frag");
        Ok(Self { layout, pipeline, _modules: [vs, fs] })
    }
}
