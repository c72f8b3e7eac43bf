//! SPIR-V embedded in the binary with naga's reflection of it, and shader modules made from it.
//! Which shaders exist is the renderer's business (`render/shaders.rs` holds the list that
//! `build.rs` generates from `shaders/`); this layer knows only their shape.
//!
//! Two compilers build every shader; glslang's words are the default at run time and naga's are
//! chosen with [`ShaderCompiler::Naga`].
//! The reflection is the source of truth for descriptor-set and push-constant layouts
//! (see `descriptors.rs`) and is checked against the Rust vertex layout when a pipeline is made.

use std::fmt;
use std::str::FromStr;

use ash::vk;

use super::error::{GpuError, VkCheck};
use super::Device;

// Mirrors what build.rs can emit; today's shaders use only some variants.
#[allow(dead_code)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShaderStage {
    Vertex,
    Fragment,
    Compute,
    TessControl,
    TessEval,
    Geometry,
}

impl ShaderStage {
    pub fn flags(self) -> vk::ShaderStageFlags {
        match self {
            Self::Vertex => vk::ShaderStageFlags::VERTEX,
            Self::Fragment => vk::ShaderStageFlags::FRAGMENT,
            Self::Compute => vk::ShaderStageFlags::COMPUTE,
            Self::TessControl => vk::ShaderStageFlags::TESSELLATION_CONTROL,
            Self::TessEval => vk::ShaderStageFlags::TESSELLATION_EVALUATION,
            Self::Geometry => vk::ShaderStageFlags::GEOMETRY,
        }
    }
}

// Mirrors what build.rs can emit; today's shaders use only some variants.
#[allow(dead_code)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageDim {
    D1,
    D2,
    D2Array,
    D3,
    Cube,
}

// Mirrors what build.rs can emit; today's shaders use only some variants.
#[allow(dead_code)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BindingKind {
    /// A uniform block; `size` is its std140 size in bytes as naga laid it out.
    UniformBuffer { size: u32 },
    StorageBuffer,
    Sampler,
    SampledImage(ImageDim),
    StorageImage(ImageDim),
}

impl BindingKind {
    pub fn descriptor_type(self) -> vk::DescriptorType {
        match self {
            Self::UniformBuffer { .. } => vk::DescriptorType::UNIFORM_BUFFER,
            Self::StorageBuffer => vk::DescriptorType::STORAGE_BUFFER,
            Self::Sampler => vk::DescriptorType::SAMPLER,
            Self::SampledImage(_) => vk::DescriptorType::SAMPLED_IMAGE,
            Self::StorageImage(_) => vk::DescriptorType::STORAGE_IMAGE,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Binding {
    pub set: u32,
    pub binding: u32,
    pub name: &'static str,
    pub kind: BindingKind,
}

/// Scalar kind and component count of a vertex input, as naga sees the GLSL declaration.
// Mirrors what build.rs can emit; today's shaders use only some variants.
#[allow(dead_code, clippy::enum_variant_names)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AttribFormat {
    Float1,
    Float2,
    Float3,
    Float4,
    Sint1,
    Sint2,
    Sint3,
    Sint4,
    Uint1,
    Uint2,
    Uint3,
    Uint4,
    Unknown,
}

impl AttribFormat {
    /// The Vulkan format the Rust side must use to feed this input.
    pub fn vk_format(self) -> Option<vk::Format> {
        Some(match self {
            Self::Float1 => vk::Format::R32_SFLOAT,
            Self::Float2 => vk::Format::R32G32_SFLOAT,
            Self::Float3 => vk::Format::R32G32B32_SFLOAT,
            Self::Float4 => vk::Format::R32G32B32A32_SFLOAT,
            Self::Sint1 => vk::Format::R32_SINT,
            Self::Sint2 => vk::Format::R32G32_SINT,
            Self::Sint3 => vk::Format::R32G32B32_SINT,
            Self::Sint4 => vk::Format::R32G32B32A32_SINT,
            Self::Uint1 => vk::Format::R32_UINT,
            Self::Uint2 => vk::Format::R32G32_UINT,
            Self::Uint3 => vk::Format::R32G32B32_UINT,
            Self::Uint4 => vk::Format::R32G32B32A32_UINT,
            Self::Unknown => return None,
        })
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VertexInput {
    pub location: u32,
    pub name: &'static str,
    pub format: AttribFormat,
}

#[derive(Clone, Copy, Debug)]
pub struct Reflection {
    pub bindings: &'static [Binding],
    pub push_constant_size: u32,
    pub vertex_inputs: &'static [VertexInput],
}

#[allow(dead_code)] // EMPTY is for interfaces described by hand; build.rs reflects every stage.
impl Reflection {
    /// No bindings, push constants or inputs: the pipeline must describe its interface by hand.
    pub const EMPTY: Reflection = Reflection { bindings: &[], push_constant_size: 0, vertex_inputs: &[] };

    pub fn binding(&self, set: u32, binding: u32) -> Option<&Binding> {
        self.bindings.iter().find(|b| b.set == set && b.binding == binding)
    }
}

/// SPIR-V bytes embedded with `include_bytes!`, aligned so they can be read as words.
#[repr(C, align(4))]
pub struct Spirv<B: ?Sized = [u8]>(pub B);

impl Spirv {
    /// The words. build.rs writes whole little-endian words and the type aligns them, so the
    /// cast cannot fail; were it ever to, the empty module is refused by Vulkan, not a panic.
    pub fn words(&self) -> &[u32] {
        bytemuck::try_cast_slice(&self.0).unwrap_or(&[])
    }
}

pub struct EmbeddedShader {
    pub file: &'static str,
    pub variant: &'static str,
    pub stage: ShaderStage,
    pub glslang: &'static Spirv,
    /// `None` for stages naga cannot compile (listed in build.rs's `GLSLANG_ONLY`).
    pub naga: Option<&'static Spirv>,
    /// Why naga has no build (the `GLSLANG_ONLY` reason); `None` when it has one. The
    /// reflection of such a shader is read from glslang's SPIR-V.
    pub glslang_only: Option<&'static str>,
    pub reflection: Reflection,
}

/// Which compiler's SPIR-V to load.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ShaderCompiler {
    #[default]
    /// glslang's SPIR-V (the default).
    Glslang,
    /// naga's SPIR-V.
    Naga,
}

impl FromStr for ShaderCompiler {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "glslang" => Ok(Self::Glslang),
            "naga" => Ok(Self::Naga),
            other => Err(format!("unknown shader compiler `{other}`; expected `glslang` or `naga`")),
        }
    }
}

impl fmt::Display for ShaderCompiler {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Glslang => "glslang",
            Self::Naga => "naga",
        })
    }
}

impl EmbeddedShader {
    /// The SPIR-V `compiler` made of this shader, or `None` where it made none (naga, for a
    /// glslang-only stage): the caller's cue to fall back to another technique or compiler.
    pub fn spirv(&self, compiler: ShaderCompiler) -> Option<&'static [u32]> {
        match compiler {
            ShaderCompiler::Glslang => Some(self.glslang.words()),
            ShaderCompiler::Naga => self.naga.map(Spirv::words),
        }
    }

    /// As [`Self::spirv`], with [`GpuError::NoShaderBuild`] where there is none.
    pub fn words(&self, compiler: ShaderCompiler) -> Result<&'static [u32], GpuError> {
        self.spirv(compiler).ok_or(GpuError::NoShaderBuild {
            file: self.file,
            variant: self.variant,
            compiler,
            reason: self.glslang_only.unwrap_or("not built"),
        })
    }
}

/// A `VkShaderModule` that destroys itself.
pub struct ShaderModule {
    device: Device,
    pub raw: vk::ShaderModule,
    pub stage: ShaderStage,
    pub reflection: Reflection,
}

impl ShaderModule {
    pub fn new(device: &Device, shader: &EmbeddedShader, compiler: ShaderCompiler) -> Result<Self, GpuError> {
        let words = shader.words(compiler)?;
        let info = vk::ShaderModuleCreateInfo::default().code(words);
        // SAFETY: the words are SPIR-V from build.rs's compilers (validated at build time).
        let raw = unsafe { device.raw.create_shader_module(&info, None) }.check("vkCreateShaderModule")?;
        Ok(Self { device: device.clone(), raw, stage: shader.stage, reflection: shader.reflection })
    }
}

impl Drop for ShaderModule {
    fn drop(&mut self) {
        // SAFETY: ashlar created the module; pipelines made from it do not need it.
        unsafe { self.device.raw.destroy_shader_module(self.raw, None) };
    }
}
