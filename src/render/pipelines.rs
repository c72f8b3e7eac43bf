//! The mesh pipelines a scene needs: one permutation per (texture-unit count, environment
//! lookup) that some draw uses, for the target's colour format and sample count, and no others.

use std::collections::BTreeMap;
use std::sync::Arc;

use ash::vk;

use super::target::DEPTH_FORMAT;
use super::environment::ENV_SET;
use super::solid::SolidKind;
use super::terrain::TerrainKind;
use super::streams::NormalKind;
use super::uniforms::{EnvironmentUniforms, FrameUniforms, MaterialUniforms, ObjectPush, MAX_UNITS};
use super::upload::{FRAME_SET, MATERIAL_SET};
use crate::gpu::descriptors::PipelineLayout;
use crate::gpu::pipeline::{DepthTest, GraphicsDesc, Pipeline, Tessellation, VertexStream};
use crate::gpu::shader::ShaderModule;
use super::shaders;
use crate::gpu::{Context, GpuError};
use crate::model::AlphaMode;

/// What a mesh draw's fragment shader reads: its texture units, and whether it looks up the
/// environment (set 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Permutation {
    /// Texture units.
    pub units: u32,
    /// Reflects or refracts the environment.
    pub env: bool,
    /// The normal map's frame, if any.
    pub normal: NormalKind,
    /// Opaque; cut out (a shader that discards); or blended (a pipeline that blends and
    /// writes no depth, drawn after the opaque ones).
    pub alpha: AlphaMode,
    /// A solid texture, evaluated or sampled from a 3D image (then `units` is 0, `normal`
    /// none and `alpha` not cut out: the solid variants are only those).
    pub solid: SolidKind,
    /// A height-map terrain's shading (then `units` is 0, `normal` none, opaque or blended).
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
        let Permutation { units, env, normal, alpha, solid, terrain, detail } = permutation;
        // A terrain may be tessellated (`method = "tessellation"`); nothing else perturbs them.
        let terrain_normal_ok = normal == NormalKind::None || (terrain != TerrainKind::None && normal == NormalKind::Tessellated);
        if (solid != SolidKind::None || terrain != TerrainKind::None) && (units > 0 || !terrain_normal_ok || alpha == AlphaMode::Cutout) {
            return Err(GpuError::Config(format!("no solid-texture variant for {permutation:?}: solid textures take no units, normal maps or cut-outs")));
        }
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
        let (vertex, nsuffix, streams): (&str, &str, &[VertexStream]) = match (normal, units > 0) {
            // The object-space position the solid and terrain lookups read.
            (NormalKind::Tessellated, _) if terrain != TerrainKind::None => ("", "", &[POSITION, NORMAL, UV, DISP_UV, DISP_DIR]),
            _ if solid != SolidKind::None || terrain != TerrainKind::None => ("solid", "", &[POSITION, NORMAL]),
            (NormalKind::Seed, _) => ("uv_seed", "_nseed", &[POSITION, NORMAL, UV, TANGENT, BITANGENT]),
            (NormalKind::Mikk, _) => ("uv_mikk", "_nmikk", &[POSITION, NORMAL, UV, TANGENT_SIGN]),
            (NormalKind::Bump, _) => ("uv_base", "_bump", &[POSITION, NORMAL, UV]),
            (NormalKind::Parallax, _) => ("uv", "_pom", &[POSITION, NORMAL, UV]),
            (NormalKind::Displaced, _) => ("uv_disp", "_disp", &[POSITION, NORMAL, UV, DISP_UV, DISP_DIR]),
            (NormalKind::Tessellated, _) => ("", "_disp", &[POSITION, NORMAL, UV, DISP_UV, DISP_DIR]),
            (NormalKind::None, true) => ("uv", "", &[POSITION, NORMAL, UV]),
            (NormalKind::None, false) => ("plain", "", &[POSITION, NORMAL]),
        };
        let compiler = ctx.shader_compiler();
        let mut modules = Vec::new();
        if normal == NormalKind::Tessellated {
            // Adaptive displacement: tessellate.vert -> .tesc -> .tese; glslang's SPIR-V only
            // (the renderer falls back to CPU subdivision before asking otherwise).
            if !device.supports_tessellation() {
                return Err(GpuError::Unsupported("adaptive displacement needs the tessellationShader feature".into()));
            }
            for file in ["tessellate.vert", "tessellate.tesc", "tessellate.tese"] {
                let variant = if file == "tessellate.tese" && terrain != TerrainKind::None { "terrain" } else { "default" };
                let m = ShaderModule::new(device, shaders::find(file, variant)?, compiler)?;
                device.set_name(m.raw, &format!("ashlar shader {file}"));
                modules.push(m);
            }
        } else {
            let m = ShaderModule::new(device, shaders::find("mesh.vert", vertex)?, compiler)?;
            device.set_name(m.raw, &format!("ashlar shader mesh.vert {vertex}"));
            modules.push(m);
        }
        let cutout = if alpha == AlphaMode::Cutout { "_cutout" } else { "" };
        let solid_suffix = match solid {
            SolidKind::None => "",
            SolidKind::Procedural => "_solid",
            SolidKind::Stored => "_solid3d",
        };
        let detail_suffix = if detail { "_detail" } else { "" };
        let variant = format!("units{units}{}{nsuffix}{cutout}{solid_suffix}{}{detail_suffix}", if env { "_env" } else { "" }, terrain.suffix());
        let fs = ShaderModule::new(device, shaders::find("mesh.frag", &variant)?, compiler)?;
        device.set_name(fs.raw, &format!("ashlar shader mesh.frag {variant}"));
        modules.push(fs);
        let layout = PipelineLayout::from_shaders(device, &modules.iter().collect::<Vec<_>>())?;
        layout.expect_uniform(FRAME_SET, 0, std::mem::size_of::<FrameUniforms>())?;
        layout.expect_uniform(MATERIAL_SET, 0, std::mem::size_of::<MaterialUniforms>())?;
        layout.expect_push_constant(std::mem::size_of::<ObjectPush>())?;
        if env {
            layout.expect_uniform(ENV_SET, 2, std::mem::size_of::<EnvironmentUniforms>())?;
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
        let name = format!("ashlar pipeline units={units} env={env} normal={normal:?} alpha={alpha:?} solid={solid:?} terrain={terrain:?} detail={detail} samples={} format={format:?}", samples.as_raw());
        device.set_name(pipeline.raw, &name);
        device.set_name(layout.raw, &format!("{name} layout"));
        Ok(Self { layout, pipeline, stream_count: streams.len(), _modules: modules })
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
        let mut made = self.made.lock().map_err(|_| GpuError::Config("pipeline set lock poisoned".into()))?;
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
