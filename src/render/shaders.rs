//! The renderer's shaders: every file and variant in `shaders/`, compiled by both naga and
//! glslang in `build.rs` and embedded here with naga's reflection.

use crate::gpu::shader::{AttribFormat, Binding, BindingKind, EmbeddedShader, ImageDim, Reflection, ShaderStage, VertexInput};
use crate::gpu::GpuError;

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));

/// Finds an embedded shader by file name and variant.
pub fn find(file: &str, variant: &str) -> Result<&'static EmbeddedShader, GpuError> {
    SHADERS
        .iter()
        .find(|s| s.file == file && s.variant == variant)
        .ok_or_else(|| GpuError::Config(format!("no embedded shader {file} (variant {variant})")))
}

/// The compute pipeline of an embedded compute shader's default variant, labelled `name`.
pub fn compute(ctx: &crate::gpu::Context, file: &str, name: &str) -> Result<crate::gpu::compute::ComputePipeline, GpuError> {
    let module = crate::gpu::shader::ShaderModule::new(ctx.device(), find(file, "default")?, ctx.shader_compiler())?;
    crate::gpu::compute::ComputePipeline::new(ctx.device(), &ctx.pipeline_cache, module, name)
}
