//! The renderer's shaders: every variant in the table `shaders/permutations.rs` describes,
//! compiled by both naga and glslang in `build.rs` and embedded here (`include_bytes!` of the
//! SPIR-V files in `OUT_DIR`) with naga's reflection.

use crate::gpu::shader::{AttribFormat, Binding, BindingKind, EmbeddedShader, ImageDim, Reflection, ShaderStage, Spirv, VertexInput};
use crate::gpu::GpuError;

pub use permutations::{binding, FragNormal, MeshFrag, MeshVert, Shader, VoxelizeFormat, SolidFrag, TerrainFrag, TerrainShading, TessEval};

/// The permutation table build.rs compiles from (the same file, included in both).
#[path = "../../shaders/permutations.rs"]
mod permutations;

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));

/// The embedded build of `key`: every key has one, so this cannot fail.
pub fn get(key: Shader) -> &'static EmbeddedShader {
    &SHADERS[key.index()]
}

/// Finds an embedded shader by file name and variant name.
pub fn find(file: &str, variant: &str) -> Result<&'static EmbeddedShader, GpuError> {
    SHADERS
        .iter()
        .find(|s| s.file == file && s.variant == variant)
        .ok_or_else(|| GpuError::NoSuchShader { file: file.to_string(), variant: variant.to_string() })
}

/// The SPIR-V words `compiler` made of `file`'s `variant` (`shaders/permutations.rs` names
/// each), for a host that inspects or caches what ashlar would load. Naga has no build of the
/// stages listed in build.rs's `GLSLANG_ONLY`: asking for one is [`GpuError::NoShaderBuild`],
/// naming the reason.
pub fn embedded_spirv(file: &str, variant: &str, compiler: crate::gpu::ShaderCompiler) -> Result<&'static [u32], GpuError> {
    find(file, variant)?.words(compiler)
}

/// The compute pipeline of an embedded compute shader, labelled `name`.
pub fn compute(ctx: &crate::gpu::Context, key: Shader, name: &str) -> Result<crate::gpu::compute::ComputePipeline, GpuError> {
    let module = crate::gpu::shader::ShaderModule::new(ctx.device(), get(key), ctx.shader_compiler())?;
    crate::gpu::compute::ComputePipeline::new(ctx.device(), &ctx.pipeline_cache, module, name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_finds_its_own_build() {
        let all = Shader::all();
        assert_eq!(all.len(), Shader::COUNT);
        for (i, key) in all.iter().enumerate() {
            assert_eq!(key.index(), i, "{key:?}");
            let s = get(*key);
            assert_eq!((s.file, s.variant), (key.file(), key.variant().as_str()), "{key:?}");
            assert_eq!(s.glslang.words().first(), Some(&0x0723_0203), "{key:?}: SPIR-V magic");
        }
    }

    #[test]
    fn mesh_frag_has_at_most_48_variants() {
        let n = Shader::all().iter().filter(|k| k.file() == "mesh.frag").count();
        assert!(n <= 48, "{n} mesh.frag variants");
    }
}
