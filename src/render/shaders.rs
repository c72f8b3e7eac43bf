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

/// The SPIR-V words `compiler` made of `file`'s `variant` (build.rs names each), for a host
/// that inspects or caches what ashlar would load. Naga has no build of the stages listed in
/// build.rs's `GLSLANG_ONLY`: asking for one is an error naming the reason.
pub fn embedded_spirv(file: &str, variant: &str, compiler: crate::gpu::ShaderCompiler) -> Result<&'static [u32], GpuError> {
    let s = find(file, variant)?;
    match compiler {
        crate::gpu::ShaderCompiler::Glslang => Ok(s.glslang),
        crate::gpu::ShaderCompiler::Naga => s.naga.ok_or_else(|| GpuError::Unsupported(format!("{file}: {}", s.glslang_only.unwrap_or("no naga build")))),
    }
}

/// The compute pipeline of an embedded compute shader's default variant, labelled `name`.
pub fn compute(ctx: &crate::gpu::Context, file: &str, name: &str) -> Result<crate::gpu::compute::ComputePipeline, GpuError> {
    let module = crate::gpu::shader::ShaderModule::new(ctx.device(), find(file, "default")?, ctx.shader_compiler())?;
    crate::gpu::compute::ComputePipeline::new(ctx.device(), &ctx.pipeline_cache, module, name)
}
