//! Turns a [`Scene`] into GPU work: decides the pipelines, uploads the scene, records the pass,
//! and reads the image back.
//!
//! A [`Renderer`] holds what scenes share (pipelines, samplers); [`Renderer::prepare`] makes
//! one scene ready for one kind of [`Target`]; [`Renderer::record`] records its pass into any
//! command buffer, submitting nothing. [`Prepared`] and [`render`] wrap all three for a
//! one-off render into ashlar's own target.

use std::sync::Arc;
use std::time::{Duration, Instant};

use ash::vk;

use super::environment::{stage_cube, Converter, CubeOptions, EnvNeeds, GpuEnvironment, ENV_SET};
use super::height_normal::HeightToNormal;
use super::noise::NoiseImagePipeline;
use super::solid::{SolidVoxelizer, SolidKind};
use super::ibl::{GlossyOptions, IblPipelines};
use super::pipelines::{MeshPipeline, Permutation, PipelineSet};
use super::skybox::SkyboxPipeline;
use super::target::{Target, COLOR_FORMAT};
use super::uniforms::{FrameUniforms, MAX_LIGHTS, TESS_EDGE_PIXELS};
use super::upload::{used_permutations, EnvSets, GpuScene, UploadContext, FRAME_SET, MATERIAL_SET};
use crate::gpu::Readback;
use crate::gpu::SamplerCache;
use crate::gpu::{PendingUpload, Staging};
use crate::gpu::{Context, GpuError};
use crate::model::{AlphaMode, Camera, Scene};
use crate::Result;

/// An RGBA8 image, sRGB-encoded, rows from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Four bytes a pixel.
    pub rgba: Vec<u8>,
}

/// Where the time of one render went.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timings {
    /// Making (or finding) the pipelines.
    pub pipeline: Duration,
    /// Staging and submitting the scene's uploads.
    pub upload: Duration,
    /// Recording, submitting and waiting for the draw.
    pub draw: Duration,
    /// Copying the image to host memory.
    pub readback: Duration,
}

/// Choices about how, not what, to render.
#[derive(Clone, Copy, Debug, Default)]
pub struct RenderOptions {
    /// Make every mip chain on the CPU even where the GPU could blit it.
    pub force_cpu_mips: bool,
    /// Convert equirectangular environments with the CPU reference, not the compute pass.
    pub cpu_cubemap: bool,
    /// How glossy lobes are prefiltered.
    pub glossy: GlossyOptions,
}

/// What every scene drawn on one context shares: pipelines and samplers.
pub struct Renderer<'c> {
    ctx: &'c Context,
    pipelines: PipelineSet,
    skyboxes: std::sync::Mutex<std::collections::BTreeMap<(i32, u32), Arc<SkyboxPipeline>>>,
    converter: std::sync::Mutex<Option<Arc<Converter>>>,
    ibl: std::sync::Mutex<Option<Arc<IblPipelines>>>,
    height_to_normal: std::sync::Mutex<Option<Arc<HeightToNormal>>>,
    solid_voxelizer: std::sync::Mutex<Option<Arc<SolidVoxelizer>>>,
    noise_image: std::sync::Mutex<Option<Arc<NoiseImagePipeline>>>,
    lod_trees: super::terrain::LodTrees,
    samplers: Arc<SamplerCache>,
    options: RenderOptions,
    progress: crate::asset::Progress,
}

/// A scene uploaded and ready to record for targets of one format and sample count.
pub struct PreparedScene {
    // Drop order: data referencing the pipelines' layouts goes first.
    gpu: GpuScene,
    environments: Vec<GpuEnvironment>,
    pipelines: std::collections::BTreeMap<Permutation, Arc<MeshPipeline>>,
    skybox: Option<(Arc<SkyboxPipeline>, vk::DescriptorSet)>,
    made: Vec<String>,
    /// Blended draws as (object, draw) indices, farthest from the camera first.
    blended: Vec<(usize, usize)>,
    background: [f32; 3],
    format: vk::Format,
    samples: vk::SampleCountFlags,
    /// Pipeline and upload times of the preparation.
    pub timings: Timings,
}

impl PreparedScene {
    /// How many pipelines (permutations) this scene draws with.
    pub fn pipeline_count(&self) -> usize {
        self.pipelines.len()
    }

    /// How many textures it uploaded (environment cubes not counted).
    pub fn texture_count(&self) -> usize {
        self.gpu.textures.len()
    }

    /// How many 3D images it made for stored solid textures (none for procedural ones).
    pub fn volume_count(&self) -> usize {
        self.gpu.volumes.len()
    }

    /// How many environment cubes it made: the scene's, and each MTL `refl` map's.
    pub fn environment_count(&self) -> usize {
        self.environments.len()
    }

    /// Whether it draws a skybox.
    pub fn has_skybox(&self) -> bool {
        self.skybox.is_some()
    }

    /// What preparing the scene made, one line each: pipelines, textures, environment cubes
    /// (with how each was made) and the skybox. Nothing else was compiled or uploaded.
    pub fn report(&self) -> Vec<String> {
        self.made.clone()
    }
}

impl<'c> Renderer<'c> {
    /// A renderer on `ctx`.
    pub fn new(ctx: &'c Context, options: RenderOptions) -> Self {
        Self {
            ctx,
            pipelines: PipelineSet::default(),
            skyboxes: Default::default(),
            converter: Default::default(),
            ibl: Default::default(),
            height_to_normal: Default::default(),
            solid_voxelizer: Default::default(),
            noise_image: Default::default(),
            lod_trees: Default::default(),
            samplers: Arc::new(SamplerCache::new(ctx.device())),
            options,
            progress: crate::asset::Progress::none(),
        }
    }

    /// Reports [`Renderer::prepare`]'s GPU passes (noise textures band by band, cube
    /// conversions, bakes) to `progress` as "upload passes", each pass then its own submit.
    /// Without it (the default) an upload is one submit.
    pub fn set_progress(&mut self, progress: crate::asset::Progress) {
        self.progress = progress;
    }

    /// How many pipelines all scenes so far needed (mesh permutations and skyboxes).
    pub fn pipeline_count(&self) -> usize {
        self.pipelines.len() + self.skyboxes.lock().map(|s| s.len()).unwrap_or(0)
    }

    /// The equirectangular conversion pipeline, compiled on first use.
    pub(crate) fn converter(&self) -> Result<Arc<Converter>, GpuError> {
        lazy(&self.converter, || Converter::new(self.ctx))
    }

    /// The glossy-prefilter and SH pipelines, compiled on first use.
    pub(crate) fn ibl(&self) -> Result<Arc<IblPipelines>, GpuError> {
        lazy(&self.ibl, || IblPipelines::new(self.ctx))
    }

    /// The height-to-normal-map pipeline, compiled on first use.
    fn height_to_normal(&self) -> Result<Arc<HeightToNormal>, GpuError> {
        lazy(&self.height_to_normal, || HeightToNormal::new(self.ctx))
    }

    /// Whether adaptive tessellation can run here: the device's feature and a glslang build.
    pub fn tessellation_available(&self) -> bool {
        self.tessellation().is_ok()
    }

    fn solid_voxelizer(&self) -> Result<Arc<SolidVoxelizer>, GpuError> {
        lazy(&self.solid_voxelizer, || SolidVoxelizer::new(self.ctx))
    }

    fn noise_image(&self) -> Result<Arc<NoiseImagePipeline>, GpuError> {
        // Making the pipeline fails only in the GPU layer: the kind is always 2D.
        lazy(&self.noise_image, || NoiseImagePipeline::new(self.ctx, crate::gpu::ImageKind::D2).map_err(|e| match e {
            crate::Error::Gpu(g) => g,
            other => GpuError::Unsupported(other.to_string()),
        }))
    }

    fn skybox(&self, format: vk::Format, samples: vk::SampleCountFlags) -> Result<Arc<SkyboxPipeline>, GpuError> {
        let mut made = self.skyboxes.lock().map_err(|_| GpuError::Poisoned { lock: "skybox" })?;
        let key = (format.as_raw(), samples.as_raw());
        if let Some(p) = made.get(&key) {
            return Ok(p.clone());
        }
        let p = Arc::new(SkyboxPipeline::new(self.ctx, format, samples)?);
        made.insert(key, p.clone());
        Ok(p)
    }

    /// Whether adaptive displacement can tessellate, or why not.
    fn tessellation(&self) -> std::result::Result<(), String> {
        if !self.ctx.device().supports_tessellation() {
            return Err("this device does not offer (no tessellationShader feature)".into());
        }
        let compiler = self.ctx.shader_compiler();
        let has = super::shaders::get(super::shaders::Shader::TessellateControl).spirv(compiler).is_some();
        if !has {
            return Err(format!("the {compiler:?} SPIR-V this context uses does not have (naga cannot compile tessellation stages)"));
        }
        Ok(())
    }

    pub(crate) fn cube_options(&self) -> CubeOptions {
        CubeOptions { cpu_conversion: self.options.cpu_cubemap, cpu_mips: self.options.force_cpu_mips, mipmaps: true }
    }

    pub(crate) fn context(&self) -> &Context {
        self.ctx
    }

    pub(crate) fn samplers(&self) -> &Arc<SamplerCache> {
        &self.samplers
    }

    /// How many distinct samplers all scenes so far needed.
    pub fn sampler_count(&self) -> usize {
        self.samplers.len()
    }

    fn stage(&self, scene: &Scene, target: &Target, staging: &mut Staging) -> Result<PreparedScene> {
        // Terrains with `resolution = "auto"`: the patches this target's camera needs.
        let extent = target.extent();
        let lod = super::terrain::with_lod(scene, [extent.width, extent.height], &self.lod_trees, &self.tessellation());
        let (scene, lod_notes) = match &lod {
            Some((s, notes)) => (s, notes.clone()),
            None => (scene, Vec::new()),
        };
        let scene = &*super::displace::resolve(scene, self.tessellation())?;
        if scene.lights.len() > MAX_LIGHTS {
            return Err(GpuError::Unsupported(format!(
                "the scene has {} lights; at most {MAX_LIGHTS} are supported",
                scene.lights.len()
            ))
            .into());
        }
        let t = Instant::now();
        // Compile only the permutations the scene's draws use, and the skybox if it is drawn.
        let (format, samples) = (target.format(), target.samples());
        let pipelines = self.pipelines.for_permutations(self.ctx, used_permutations(scene), format, samples)?;
        let sky = scene.environment.as_ref().is_some_and(|e| e.skybox);
        let skybox = if sky { Some(self.skybox(format, samples)?) } else { None };
        let pipeline = t.elapsed();
        let t = Instant::now();
        let device = self.ctx.device();
        let mut made = Vec::new();
        let mut environments = Vec::new();
        let mut envs = EnvSets::default();
        // The layout environment sets are made from: any pipeline that reads set 2.
        let env_layout = skybox.as_ref().map(|s| &s.layout).or_else(|| pipelines.iter().find(|(p, _)| p.env).map(|(_, p)| &p.layout));
        if let Some(layout) = env_layout {
            // What the objects reading each environment ask for: the scene's, and each
            // material's own (MTL refl), which takes precedence for its draws.
            let mut scene_needs: Option<EnvNeeds> = None;
            let mut material_needs: std::collections::BTreeMap<(usize, usize), EnvNeeds> = Default::default();
            for (oi, o) in scene.objects.iter().enumerate() {
                for r in &o.mesh.ranges {
                    let m = &o.mesh.materials[r.material];
                    let (glossy, irradiance) = o.environment.map_or((false, false), |e| (e.glossy, e.irradiance));
                    let glossy = glossy.then_some(m.shininess);
                    let slot = if m.environment.as_ref().is_some_and(|e| e.image.is_some()) {
                        material_needs.entry((oi, r.material)).or_default()
                    } else if o.environment.is_some() || m.reflects {
                        scene_needs.get_or_insert_with(EnvNeeds::default)
                    } else {
                        continue;
                    };
                    slot.glossy.extend(glossy);
                    slot.irradiance |= irradiance;
                }
            }
            if let Some(env) = scene.environment.as_ref().filter(|e| e.skybox || scene_needs.is_some()) {
                let needs = scene_needs.unwrap_or_default();
                let cube = stage_cube(device, || self.converter(), &self.samplers, staging, env, &self.cube_options())?;
                let describe = cube.describe();
                let e = GpuEnvironment::new(device, layout, &self.samplers, staging, || self.ibl(), cube, &needs, &self.options.glossy, env.rotation(), env.exposure_scale())?;
                made.push(format!("environment: {describe}; {}", e.describe_extras(&needs)));
                envs.scene = Some((e.set, e.lobes.clone()));
                environments.push(e);
            }
            for (&(oi, mi), needs) in &material_needs {
                let m = &scene.objects[oi].mesh.materials[mi];
                let me = m.environment.as_ref().expect("filtered above");
                let mut env = crate::model::Environment::new(me.source.clone());
                env.image = me.image.clone();
                let cube = stage_cube(device, || self.converter(), &self.samplers, staging, &env, &self.cube_options())?;
                let describe = cube.describe();
                let e = GpuEnvironment::new(device, layout, &self.samplers, staging, || self.ibl(), cube, needs, &self.options.glossy, glam::DMat3::IDENTITY, 1.0)?;
                made.push(format!("environment of material {} of {}: {describe}; {}", m.name, scene.objects[oi].name, e.describe_extras(needs)));
                envs.materials.insert((oi, mi), (e.set, e.lobes.clone()));
                environments.push(e);
            }
        }
        if pipelines.is_empty() && skybox.is_none() {
            return Err(super::RenderError::NothingToDraw.into());
        }
        let cx = UploadContext {
            device,
            samplers: &self.samplers,
            force_cpu_mips: self.options.force_cpu_mips,
            height_to_normal: &|| self.height_to_normal(),
            solid_voxelizer: &|| self.solid_voxelizer(),
            noise: &|| self.noise_image(),
        };
        let mut gpu = GpuScene::upload(cx, skybox.as_ref().map(|s| &s.layout), &pipelines, scene, &envs, staging)?;

        let aspect = extent.width as f32 / extent.height as f32;
        let camera = scene.camera_for(aspect);
        let max_level = device.limits().max_tessellation_generation_level as f32;
        let frame = FrameUniforms::new(&camera, aspect, scene.ambient, &scene.lights_for(&camera));
        gpu.set_frame(&frame.with_viewport(extent.width, extent.height, TESS_EDGE_PIXELS, max_level))?;
        let tessellated = format!("+displacement (tessellated, edges of {TESS_EDGE_PIXELS} px)");
        let names: Vec<String> = pipelines
            .keys()
            .map(|p| {
                let normal = match p.normal {
                    super::streams::NormalKind::None => "",
                    super::streams::NormalKind::Seed => "+normal map (seed)",
                    super::streams::NormalKind::Mikk => "+normal map (MikkTSpace)",
                    super::streams::NormalKind::Bump => "+bump (derivatives)",
                    super::streams::NormalKind::Parallax => "+parallax occlusion",
                    super::streams::NormalKind::Displaced => "+displacement (subdivided)",
                    super::streams::NormalKind::Tessellated => &tessellated,
                };
                let alpha = match p.alpha {
                    AlphaMode::Opaque => "",
                    AlphaMode::Cutout => "+cutout",
                    AlphaMode::Blend => "+blend",
                };
                let solid = match p.solid {
                    SolidKind::None => "",
                    SolidKind::Procedural => "+solid (procedural)",
                    SolidKind::Stored => "+solid (3D image)",
                };
                let terrain = match (p.terrain, p.detail) {
                    (super::terrain::TerrainKind::None, _) => String::new(),
                    (k, d) => format!("+terrain ({}{})", &k.suffix()["_terrain_".len()..], if d { ", detail" } else { "" }),
                };
                format!("units{}{}{normal}{alpha}{solid}{terrain}", if p.textured { "1-8" } else { "0" }, if p.env { "+env" } else { "" })
            })
            .collect();
        let mut names = names;
        if sky {
            names.push("skybox".into());
        }
        made.insert(0, format!("pipelines: {}", names.join(", ")));
        made.insert(1, format!("textures: {}", gpu.textures.len()));
        made.extend(lod_notes);
        made.extend(gpu.notes.iter().cloned());
        let skybox = match (skybox, envs.scene) {
            (Some(p), Some((set, _))) => Some((p, set)),
            _ => None,
        };
        let blended = back_to_front(&gpu, &camera);
        if !blended.is_empty() {
            made.push(format!("blended draws: {}, sorted back to front", blended.len()));
        }
        Ok(PreparedScene {
            gpu,
            environments,
            pipelines,
            skybox,
            made,
            blended,
            background: scene.output.background,
            format,
            samples,
            timings: Timings { pipeline, upload: t.elapsed(), ..Default::default() },
        })
    }

    /// Uploads `scene` for targets like `target` (format, samples; the camera's aspect is
    /// `target`'s), in one submit on ashlar's queue under its queue lock, and waits for it.
    pub fn prepare(&self, scene: &Scene, target: &Target) -> Result<PreparedScene> {
        let mut staging = Staging::new(self.ctx.device());
        let mut prepared = self.stage(scene, target, &mut staging)?;
        let t = Instant::now();
        match self.progress.is_some() {
            true => staging.finish_reporting(&|done, total| self.progress.report("upload passes", done, total))?,
            false => staging.finish()?,
        }
        prepared.timings.upload += t.elapsed();
        Ok(prepared)
    }

    /// As [`Renderer::prepare`], but records the uploads into the host's `cmd` instead of
    /// submitting them. Keep the [`PendingUpload`] until that command buffer has executed.
    ///
    /// # Safety
    /// `cmd` must be a primary command buffer of this context's device, in the recording
    /// state, for a queue of [`crate::Device::queue_family`], and must execute before any
    /// command buffer that records this scene.
    pub unsafe fn prepare_recorded(&self, scene: &Scene, target: &Target, cmd: vk::CommandBuffer) -> Result<(PreparedScene, PendingUpload)> {
        let mut staging = Staging::new(self.ctx.device());
        let prepared = self.stage(scene, target, &mut staging)?;
        // SAFETY: forwarded from the caller.
        let pending = unsafe { staging.record_into(cmd) };
        Ok((prepared, pending))
    }

    /// Records `scene`'s pass into `target` into `cmd`, submitting and waiting for nothing.
    /// Fails if the scene was prepared for another format or sample count.
    ///
    /// What it records, in order (the contract a host's barriers rely on):
    /// 1. one barrier moving the colour image from the target's entry access to
    ///    `COLOR_ATTACHMENT_OPTIMAL` (`COLOR_ATTACHMENT_OUTPUT`, colour read and write) and the
    ///    depth image to `DEPTH_ATTACHMENT_OPTIMAL` (early and late fragment tests);
    /// 2. the pass: vertex and index buffers read at `VERTEX_INPUT`, uniforms at the vertex
    ///    and fragment shaders, textures and environment cubes sampled in
    ///    `SHADER_READ_ONLY_OPTIMAL` at `FRAGMENT_SHADER`; all written by `prepare`, whose own
    ///    barriers cover them; the skybox, if any, drawn last;
    /// 3. for a host's target, one barrier from `COLOR_ATTACHMENT_OPTIMAL` (colour write at
    ///    `COLOR_ATTACHMENT_OUTPUT`) to the target's exit access, and likewise for a host's
    ///    depth image.
    ///
    /// # Safety
    /// `cmd` must be a primary command buffer of this context's device in the recording state,
    /// outside any render pass, for a queue of [`crate::Device::queue_family`]; `scene` and
    /// `target` must outlive its execution.
    pub unsafe fn record(&self, cmd: vk::CommandBuffer, scene: &PreparedScene, target: &Target) -> Result<()> {
        check_target(scene, target)?;
        let device = self.ctx.device();
        let raw = device.raw();
        target.begin(device, cmd, scene.background);
        let mut bound: Option<Permutation> = None;
        let opaque = scene.gpu.objects.iter().enumerate().flat_map(|(oi, o)| {
            (0..o.draws.len()).filter(move |&di| o.draws[di].permutation.alpha != AlphaMode::Blend).map(move |di| (oi, di))
        });
        for (oi, di) in opaque {
            // SAFETY: `cmd` is recording inside the pass begun above; `scene` outlives it.
            unsafe { self.record_draw(cmd, scene, oi, di, &mut bound) };
        }
        if let (Some((sky, env)), Some(frame)) = (&scene.skybox, scene.gpu.frame_set) {
            // After the opaque meshes, whose depth leaves it only the uncovered pixels, and
            // before the blended ones, which show it through them.
            // SAFETY: as above; the skybox pipeline was made for this target's format.
            unsafe {
                raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, sky.pipeline.raw);
                raw.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, sky.layout.raw, FRAME_SET, &[frame], &[]);
                raw.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, sky.layout.raw, ENV_SET, &[*env], &[]);
                raw.cmd_draw(cmd, 3, 1, 0, 0);
            }
            bound = None;
        }
        for &(oi, di) in &scene.blended {
            // SAFETY: as above.
            unsafe { self.record_draw(cmd, scene, oi, di, &mut bound) };
        }
        target.end(device, cmd);
        Ok(())
    }

    /// Records draw `di` of object `oi`, binding its pipeline and frame set unless `bound`
    /// already is its permutation.
    ///
    /// # Safety
    /// `cmd` is recording inside `record`'s rendering pass, and `scene` outlives its execution.
    unsafe fn record_draw(&self, cmd: vk::CommandBuffer, scene: &PreparedScene, oi: usize, di: usize, bound: &mut Option<Permutation>) {
        let raw = self.ctx.device().raw();
        let o = &scene.gpu.objects[oi];
        let d = &o.draws[di];
        let p = &scene.pipelines[&d.permutation];
        // SAFETY: every handle bound belongs to `scene`, which the caller keeps alive until
        // execution; the pipeline matches the target (checked by `record`).
        unsafe {
            if *bound != Some(d.permutation) {
                raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, p.pipeline.raw);
                raw.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, p.layout.raw, FRAME_SET, &[scene.gpu.frame_sets[&d.permutation]], &[]);
                *bound = Some(d.permutation);
            }
            raw.cmd_bind_index_buffer(cmd, o.indices.raw(), 0, vk::IndexType::UINT32);
            // Each draw binds the streams its permutation reads: UVs only when textured,
            // tangents only when normal-mapped.
            let buffers: Vec<vk::Buffer> = o.streams.iter().take(p.stream_count).map(|b| b.raw()).collect();
            raw.cmd_bind_vertex_buffers(cmd, 0, &buffers, &vec![0; buffers.len()]);
            if let Some(range) = p.layout.push_constant {
                raw.cmd_push_constants(cmd, p.layout.raw, range.stage_flags, 0, bytemuck::bytes_of(&o.push));
            }
            raw.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, p.layout.raw, MATERIAL_SET, &[d.set], &[]);
            if let Some(env) = d.env {
                raw.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, p.layout.raw, ENV_SET, &[env], &[]);
            }
            // Tessellated draws find their triangles' seam flags by firstInstance (the draw's
            // first triangle; shaders/tessellate.vert).
            let first_instance = if d.permutation.normal == super::streams::NormalKind::Tessellated { d.range.first / 3 } else { 0 };
            raw.cmd_draw_indexed(cmd, d.range.count, 1, d.range.first, 0, first_instance);
        }
    }

    /// Records `scene` into `target` on ashlar's queue and waits for it.
    pub fn draw(&self, scene: &PreparedScene, target: &Target) -> Result<Duration> {
        // Refuse a mismatch before anything is submitted; `record` then cannot fail.
        check_target(scene, target)?;
        let t = Instant::now();
        self.ctx.device().one_shot(|cmd| {
            // SAFETY: `one_shot` hands a recording primary buffer of ashlar's queue family and
            // waits for it, while `scene` and `target` are borrowed.
            // After check_target only the GPU layer can fail.
            unsafe { self.record(cmd, scene, target) }.map_err(|e| match e {
                crate::Error::Gpu(g) => g,
                other => GpuError::Unsupported(other.to_string()),
            })
        })?;
        Ok(t.elapsed())
    }

    /// Copies the target's single-sample image to host memory (ashlar's own sRGB targets).
    pub fn read(&self, target: &Target) -> Result<Frame> {
        let device = self.ctx.device();
        let output = target.output();
        if output.desc().format != COLOR_FORMAT {
            return Err(GpuError::Unsupported(format!("reading back {:?}: only {COLOR_FORMAT:?} targets are read back", output.desc().format)).into());
        }
        let rgba = Readback::read(device, output, 0, 0, 4)?;
        let vk::Extent2D { width, height } = target.extent();
        Ok(Frame { width, height, rgba })
    }

    /// Prepares, draws and reads back `scene` in a target of its own output size, then frees
    /// the scene's objects (pipelines and samplers stay for the next scene).
    pub fn render(&self, scene: &Scene) -> Result<(Frame, Timings)> {
        self.render_reported(scene).map(|(f, t, _)| (f, t))
    }

    /// As [`Renderer::render`], with [`PreparedScene::report`]: what the scene made.
    pub fn render_reported(&self, scene: &Scene) -> Result<(Frame, Timings, Vec<String>)> {
        let [w, h] = scene.output.size;
        let target = Target::new(self.ctx.device(), w, h, scene.output.samples)?;
        let prepared = self.prepare(scene, &target)?;
        let mut timings = prepared.timings;
        timings.draw = self.draw(&prepared, &target)?;
        let t = Instant::now();
        let frame = self.read(&target)?;
        timings.readback = t.elapsed();
        Ok((frame, timings, prepared.report()))
    }
}

/// The value in `slot`, made by `make` the first time: the compute pipelines a renderer
/// compiles only when some scene needs them.
/// The blended draws of `gpu`, farthest first along the camera's view direction (the
/// painter's order, by each draw's centroid).
fn back_to_front(gpu: &GpuScene, camera: &Camera) -> Vec<(usize, usize)> {
    let forward = camera.forward();
    let mut v: Vec<(f32, usize, usize)> = gpu
        .objects
        .iter()
        .enumerate()
        .flat_map(|(oi, o)| o.draws.iter().enumerate().map(move |(di, d)| (oi, di, d)))
        .filter_map(|(oi, di, d)| Some(((d.centroid? - camera.eye).dot(forward), oi, di)))
        .collect();
    v.sort_by(|a, b| b.0.total_cmp(&a.0));
    v.into_iter().map(|(_, oi, di)| (oi, di)).collect()
}

fn lazy<T>(slot: &std::sync::Mutex<Option<Arc<T>>>, make: impl FnOnce() -> Result<T, GpuError>) -> Result<Arc<T>, GpuError> {
    let mut c = slot.lock().map_err(|_| GpuError::Poisoned { lock: "renderer pipeline" })?;
    if let Some(p) = &*c {
        return Ok(p.clone());
    }
    let p = Arc::new(make()?);
    *c = Some(p.clone());
    Ok(p)
}

/// Refuses a target of another format or sample count than the scene was prepared for.
fn check_target(scene: &PreparedScene, target: &Target) -> Result<()> {
    if (scene.format, scene.samples) != (target.format(), target.samples()) {
        return Err(GpuError::Unsupported(format!(
            "the scene was prepared for {:?} x{} but the target is {:?} x{}",
            scene.format,
            scene.samples.as_raw(),
            target.format(),
            target.samples().as_raw()
        ))
        .into());
    }
    Ok(())
}

/// A scene made ready to draw into a target of its own: renderer, target and uploaded data.
pub struct Prepared<'a> {
    scene: PreparedScene,
    target: Target,
    renderer: Renderer<'a>,
    /// Where the time went.
    pub timings: Timings,
}

impl<'a> Prepared<'a> {
    /// Prepares `scene` with the default options.
    pub fn new(ctx: &'a Context, scene: &Scene) -> Result<Self> {
        Self::with_options(ctx, scene, &RenderOptions::default())
    }

    /// Prepares `scene` for a target of its output size and samples.
    pub fn with_options(ctx: &'a Context, scene: &Scene, options: &RenderOptions) -> Result<Self> {
        let [w, h] = scene.output.size;
        let target = Target::new(ctx.device(), w, h, scene.output.samples)?;
        let renderer = Renderer::new(ctx, *options);
        let scene = renderer.prepare(scene, &target)?;
        let timings = scene.timings;
        Ok(Self { scene, target, renderer, timings })
    }

    /// How many pipelines (permutations) this scene compiled.
    pub fn pipeline_count(&self) -> usize {
        self.scene.pipeline_count()
    }

    /// Draws the scene into the target and waits for it.
    pub fn draw(&mut self) -> Result<()> {
        self.timings.draw = self.renderer.draw(&self.scene, &self.target)?;
        Ok(())
    }

    /// Copies the last drawn image to host memory.
    pub fn read(&mut self) -> Result<Frame> {
        let t = Instant::now();
        let frame = self.renderer.read(&self.target)?;
        self.timings.readback = t.elapsed();
        Ok(frame)
    }
}

/// Prepares, draws and reads back `scene` once.
pub fn render(ctx: &Context, scene: &Scene) -> Result<(Frame, Timings)> {
    Renderer::new(ctx, RenderOptions::default()).render(scene)
}
