//! The mesh pipelines a scene needs: one per permutation (textured or not, environment lookup,
//! normal perturbation, alpha, solid texture, terrain) that some draw uses, for the target's
//! colour format and sample count, and no others. Each names its shaders by their typed key in
//! `shaders/permutations.rs`.

use std::collections::BTreeMap;
use std::sync::Arc;

use ash::vk;

use super::target::DEPTH_FORMAT;
use super::solid::SolidKind;
use super::terrain::TerrainKind;
use super::streams::NormalKind;
use super::uniforms::{EnvironmentUniforms, FrameUniforms, MaterialUniforms, ObjectPush, MAX_UNITS};
use crate::gpu::descriptors::PipelineLayout;
use crate::gpu::pipeline::{DepthTest, GraphicsDesc, Pipeline, Tessellation, VertexStream};
use crate::gpu::shader::ShaderModule;
use super::shaders::{self, binding, FragNormal, MeshFrag, MeshVert, Shader, SolidFrag, TerrainFrag, TerrainShading, TessEval};
use crate::gpu::{Context, GpuError};
use crate::model::AlphaMode;

/// What a mesh draw's fragment shader reads: its texture units, and whether it looks up the
/// environment (set 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Permutation {
    /// Binds the texture-unit slots (the material's count is a uniform: one variant serves
    /// every count from 1 to 8).
    pub textured: bool,
    /// Reflects or refracts the environment.
    pub env: bool,
    /// The normal map's frame, if any.
    pub normal: NormalKind,
    /// Opaque; cut out (a shader that discards); or blended (a pipeline that blends and
    /// writes no depth, drawn after the opaque ones).
    pub alpha: AlphaMode,
    /// A solid texture, evaluated or sampled from a 3D image (then not textured, `normal`
    /// none and `alpha` not cut out: the solid variants are only those).
    pub solid: SolidKind,
    /// A height-map terrain's shading (then not textured, `normal` none, opaque or blended).
    pub terrain: TerrainKind,
    /// A terrain's detail texture.
    pub detail: bool,
}

/// What a mesh pipeline is made for: its permutation and its target.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct PipelineKey {
    /// The shader permutation.
    pub permutation: Permutation,
    /// The colour attachment's format, as its raw value.
    pub format: i32,
    /// The sample count, as its raw value.
    pub samples: u32,
}

/// One permutation's pipeline, layout and shader modules.
pub struct MeshPipeline {
    pub(crate) layout: PipelineLayout,
    pub(crate) pipeline: Pipeline,
    /// How many of the object's streams (in location order) the vertex shader reads.
    pub(crate) stream_count: usize,
    _modules: Vec<ShaderModule>,
}

const POSITION: VertexStream = VertexStream { location: 0, format: vk::Format::R32G32B32_SFLOAT, stride: 12 };
const NORMAL: VertexStream = VertexStream { location: 1, format: vk::Format::R32G32B32_SFLOAT, stride: 12 };
const UV: VertexStream = VertexStream { location: 2, format: vk::Format::R32G32_SFLOAT, stride: 8 };
const TANGENT: VertexStream = VertexStream { location: 3, format: vk::Format::R32G32B32_SFLOAT, stride: 12 };
const BITANGENT: VertexStream = VertexStream { location: 4, format: vk::Format::R32G32B32_SFLOAT, stride: 12 };
const DISP_UV: VertexStream = VertexStream { location: 3, format: vk::Format::R32G32_SFLOAT, stride: 8 };
const DISP_DIR: VertexStream = VertexStream { location: 4, format: vk::Format::R32G32B32_SFLOAT, stride: 12 };
const TANGENT_SIGN: VertexStream = VertexStream { location: 3, format: vk::Format::R32G32B32A32_SFLOAT, stride: 16 };

impl MeshPipeline {
    /// Compiles `permutation`, drawing into `format` at `samples`.
    pub fn new(ctx: &Context, permutation: Permutation, format: vk::Format, samples: vk::SampleCountFlags) -> Result<Self, GpuError> {
        let device = ctx.device();
        let Permutation { textured, env, normal, alpha, solid, terrain, detail } = permutation;
        // A terrain may be tessellated (`method = "tessellation"`); nothing else perturbs them.
        let terrain_normal_ok = normal == NormalKind::None || (terrain != TerrainKind::None && normal == NormalKind::Tessellated);
        if (solid != SolidKind::None || terrain != TerrainKind::None) && (textured || !terrain_normal_ok || alpha == AlphaMode::Cutout) {
            return Err(GpuError::Unsupported(format!("no solid-texture variant for {permutation:?}: solid textures take no units, normal maps or cut-outs")));
        }
        let limits = device.limits();
        let slots = if textured { MAX_UNITS as u32 } else { 0 };
        // Every slot of a textured variant is bound, plus the normal map's.
        if slots + 1 > limits.max_per_stage_descriptor_sampled_images || slots + 1 > limits.max_per_stage_descriptor_samplers {
            return Err(GpuError::Unsupported(format!(
                "{slots} texture-unit slots exceed this device's {} sampled images / {} samplers per stage",
                limits.max_per_stage_descriptor_sampled_images, limits.max_per_stage_descriptor_samplers
            )));
        }
        let (vertex, fragment, streams) = shaders_of(permutation);
        let compiler = ctx.shader_compiler();
        let mut modules = Vec::new();
        if normal == NormalKind::Tessellated {
            // Adaptive displacement: tessellate.vert -> .tesc -> .tese; glslang's SPIR-V only
            // (the renderer falls back to CPU subdivision before asking otherwise).
            if !device.supports_tessellation() {
                return Err(GpuError::Unsupported("adaptive displacement needs the tessellationShader feature".into()));
            }
            let eval = if terrain != TerrainKind::None { TessEval::Terrain } else { TessEval::Displacement };
            for key in [Shader::TessellateVert, Shader::TessellateControl, Shader::TessellateEval(eval)] {
                modules.push(module(ctx, key, compiler)?);
            }
        } else {
            modules.push(module(ctx, Shader::MeshVert(vertex), compiler)?);
        }
        modules.push(module(ctx, fragment, compiler)?);
        let layout = PipelineLayout::from_shaders(device, &modules.iter().collect::<Vec<_>>())?;
        layout.expect_uniform(binding::SET_FRAME, binding::FRAME, std::mem::size_of::<FrameUniforms>())?;
        layout.expect_uniform(binding::SET_MATERIAL, binding::MATERIAL, std::mem::size_of::<MaterialUniforms>())?;
        layout.expect_push_constant(std::mem::size_of::<ObjectPush>())?;
        if env {
            layout.expect_uniform(binding::SET_ENV, binding::ENV_UNIFORM, std::mem::size_of::<EnvironmentUniforms>())?;
        }
        // OBJ files disagree about winding; draw both sides and let depth sort it out.
        let blend = alpha == AlphaMode::Blend;
        let depth = if blend { DepthTest::TRANSLUCENT } else { DepthTest::OPAQUE };
        let stages = match &modules[..] {
            [vs, tcs, tes, fs] => Stages { vertex: vs, fragment: fs, tessellation: Some(Tessellation { control: tcs, evaluation: tes, patch_control_points: 3 }) },
            [vs, fs] => Stages { vertex: vs, fragment: fs, tessellation: None },
            _ => unreachable!("two or four stages are made above"),
        };
        let pipeline = graphics(ctx, stages, &layout, streams, format, samples, depth, blend)?;
        let name = format!("ashlar pipeline textured={textured} env={env} normal={normal:?} alpha={alpha:?} solid={solid:?} terrain={terrain:?} detail={detail} samples={} format={format:?}", samples.as_raw());
        device.set_name(pipeline.raw, &name);
        device.set_name(layout.raw, &format!("{name} layout"));
        Ok(Self { layout, pipeline, stream_count: streams.len(), _modules: modules })
    }
}

/// The shader module of `key`, labelled with its file and variant.
fn module(ctx: &Context, key: Shader, compiler: crate::gpu::ShaderCompiler) -> Result<ShaderModule, GpuError> {
    let m = ShaderModule::new(ctx.device(), shaders::get(key), compiler)?;
    ctx.device().set_name(m.raw, &format!("ashlar shader {} {}", key.file(), key.variant()));
    Ok(m)
}

/// The vertex variant (unused when tessellated), fragment variant and vertex streams of a
/// permutation.
fn shaders_of(p: Permutation) -> (MeshVert, Shader, &'static [VertexStream]) {
    let terrain_frag = |shading| Shader::TerrainFrag(TerrainFrag { shading, env: p.env, detail: p.detail });
    let mesh_frag = |normal| Shader::MeshFrag(MeshFrag { textured: p.textured, env: p.env, normal, cutout: p.alpha == AlphaMode::Cutout });
    let shading = match p.terrain {
        TerrainKind::None => None,
        TerrainKind::Plain => Some(TerrainShading::Plain),
        TerrainKind::Ramp => Some(TerrainShading::Ramp),
        TerrainKind::Layers => Some(TerrainShading::Layers),
    };
    const DISPLACED: &[VertexStream] = &[POSITION, NORMAL, UV, DISP_UV, DISP_DIR];
    match (p.normal, shading, p.solid) {
        // The object-space position the solid and terrain lookups read.
        (NormalKind::Tessellated, Some(s), _) => (MeshVert::Solid, terrain_frag(s), DISPLACED),
        (_, Some(s), _) => (MeshVert::Solid, terrain_frag(s), &[POSITION, NORMAL]),
        (_, None, SolidKind::Procedural | SolidKind::Stored) => {
            (MeshVert::Solid, Shader::SolidFrag(SolidFrag { stored: p.solid == SolidKind::Stored, env: p.env }), &[POSITION, NORMAL])
        }
        (NormalKind::Seed, ..) => (MeshVert::UvSeed, mesh_frag(FragNormal::Seed), &[POSITION, NORMAL, UV, TANGENT, BITANGENT]),
        (NormalKind::Mikk, ..) => (MeshVert::UvMikk, mesh_frag(FragNormal::Mikk), &[POSITION, NORMAL, UV, TANGENT_SIGN]),
        (NormalKind::Bump, ..) => (MeshVert::UvBase, mesh_frag(FragNormal::Bump), &[POSITION, NORMAL, UV]),
        (NormalKind::Parallax, ..) => (MeshVert::Uv, mesh_frag(FragNormal::Parallax), &[POSITION, NORMAL, UV]),
        (NormalKind::Displaced, ..) => (MeshVert::UvDisp, mesh_frag(FragNormal::Displaced), DISPLACED),
        (NormalKind::Tessellated, ..) => (MeshVert::UvDisp, mesh_frag(FragNormal::Displaced), DISPLACED),
        (NormalKind::None, ..) if p.textured => (MeshVert::Uv, mesh_frag(FragNormal::None), &[POSITION, NORMAL, UV]),
        (NormalKind::None, ..) => (MeshVert::Plain, mesh_frag(FragNormal::None), &[POSITION, NORMAL]),
    }
}

/// A pipeline's shader stages: vertex and fragment, and tessellation between them if any.
pub(crate) struct Stages<'a> {
    pub vertex: &'a ShaderModule,
    pub fragment: &'a ShaderModule,
    pub tessellation: Option<Tessellation<'a>>,
}

/// A two-sided graphics pipeline of `stages` drawing into `format` at `samples` with ashlar's
/// depth format: what the mesh permutations and the skybox share.
pub(crate) fn graphics(
    ctx: &Context,
    stages: Stages,
    layout: &PipelineLayout,
    streams: &[VertexStream],
    format: vk::Format,
    samples: vk::SampleCountFlags,
    depth: DepthTest,
    blend: bool,
) -> Result<Pipeline, GpuError> {
    let desc = GraphicsDesc {
        vertex: stages.vertex,
        fragment: stages.fragment,
        layout,
        streams,
        color_format: format,
        depth_format: DEPTH_FORMAT,
        samples,
        cull_mode: vk::CullModeFlags::NONE,
        depth,
        blend,
        tessellation: stages.tessellation,
    };
    Pipeline::graphics(ctx.device(), &ctx.pipeline_cache, &desc)
}

/// Pipelines already made, shared by every scene a renderer prepares.
#[derive(Default)]
pub struct PipelineSet {
    made: std::sync::Mutex<BTreeMap<PipelineKey, Arc<MeshPipeline>>>,
}

impl PipelineSet {
    /// The pipelines for each permutation in `used`, drawing into `format` at `samples`: made
    /// where missing, shared where already made. Returns them by permutation.
    pub fn for_permutations(
        &self,
        ctx: &Context,
        used: impl IntoIterator<Item = Permutation>,
        format: vk::Format,
        samples: vk::SampleCountFlags,
    ) -> Result<BTreeMap<Permutation, Arc<MeshPipeline>>, GpuError> {
        let mut out = BTreeMap::new();
        let mut made = self.made.lock().map_err(|_| GpuError::Poisoned { lock: "pipeline set" })?;
        for permutation in used {
            let key = PipelineKey { permutation, format: format.as_raw(), samples: samples.as_raw() };
            let p = match made.get(&key) {
                Some(p) => p.clone(),
                None => {
                    let p = Arc::new(MeshPipeline::new(ctx, permutation, format, samples)?);
                    made.insert(key, p.clone());
                    p
                }
            };
            out.insert(permutation, p);
        }
        Ok(out)
    }

    /// How many pipelines have been made.
    pub fn len(&self) -> usize {
        self.made.lock().map(|m| m.len()).unwrap_or(0)
    }
}
