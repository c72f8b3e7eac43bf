//! Turns a [`Scene`] into GPU work: decides the pipelines, uploads the scene, records the pass,
//! and reads the image back.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use ash::vk;
use glam::Mat4;

use super::pipelines::{self, MeshPipeline};
use super::target::RenderTarget;
use super::uniforms::{FrameUniforms, ObjectPush, MAX_LIGHTS};
use super::upload::{used_unit_counts, GpuScene, FRAME_SET, MATERIAL_SET};
use crate::gpu::image::Access;
use crate::gpu::readback::Readback;
use crate::gpu::{Context, GpuError};
use crate::model::Scene;
use crate::Result;

/// An RGBA8 image, sRGB-encoded, rows from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

/// Where the time of one render went.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timings {
    pub pipeline: Duration,
    pub upload: Duration,
    pub draw: Duration,
    pub readback: Duration,
}

/// Choices about how, not what, to render.
#[derive(Clone, Copy, Debug, Default)]
pub struct RenderOptions {
    /// Make every mip chain on the CPU even where the GPU could blit it.
    pub force_cpu_mips: bool,
}

/// A scene made ready to draw: pipelines, target and uploaded data.
pub struct Prepared<'a> {
    ctx: &'a Context,
    // Drop order: data referencing the pipelines' layouts goes first.
    scene: GpuScene,
    pipelines: BTreeMap<u32, MeshPipeline>,
    target: RenderTarget,
    background: [f32; 3],
    pub timings: Timings,
}

impl<'a> Prepared<'a> {
    pub fn new(ctx: &'a Context, scene: &Scene) -> Result<Self> {
        Self::with_options(ctx, scene, &RenderOptions::default())
    }

    pub fn with_options(ctx: &'a Context, scene: &Scene, options: &RenderOptions) -> Result<Self> {
        let device = &ctx.device;
        if scene.lights.len() > MAX_LIGHTS {
            return Err(GpuError::Unsupported(format!(
                "the scene has {} lights; at most {MAX_LIGHTS} are supported",
                scene.lights.len()
            ))
            .into());
        }
        let [w, h] = scene.output.size;
        let target = RenderTarget::new(device, w, h, scene.output.samples)?;

        let t = Instant::now();
        // Compile only the permutations the scene's materials use.
        let pipelines = pipelines::for_units(ctx, used_unit_counts(scene), target.samples)?;
        let pipeline_time = t.elapsed();

        let t = Instant::now();
        let mut gpu_scene = GpuScene::upload(device, &pipelines, scene, options.force_cpu_mips)?;
        let camera = scene.camera();
        let lights = scene.lights_for(&camera);
        gpu_scene.set_frame(&FrameUniforms::new(&camera, scene.aspect(), scene.ambient, &lights))?;
        let upload = t.elapsed();

        Ok(Self {
            ctx,
            scene: gpu_scene,
            pipelines,
            target,
            background: scene.output.background,
            timings: Timings { pipeline: pipeline_time, upload, ..Default::default() },
        })
    }

    /// How many pipelines (permutations) this scene compiled.
    pub fn pipeline_count(&self) -> usize {
        self.pipelines.len()
    }

    /// Draws the scene into the target and waits for it.
    pub fn draw(&mut self) -> Result<()> {
        let t = Instant::now();
        let device = &self.ctx.device;
        device.one_shot(|cmd| {
            self.record(cmd);
            Ok(())
        })?;
        self.timings.draw = t.elapsed();
        Ok(())
    }

    fn record(&self, cmd: vk::CommandBuffer) {
        let device = &self.ctx.device;
        let raw = &device.raw;
        self.target.begin(device, cmd, self.background);
        let push = ObjectPush::new(Mat4::IDENTITY);
        let mut bound: Option<u32> = None;
        unsafe {
            for o in &self.scene.objects {
                raw.cmd_bind_index_buffer(cmd, o.indices.raw, 0, vk::IndexType::UINT32);
                for d in &o.draws {
                    let p = &self.pipelines[&d.units];
                    if bound != Some(d.units) {
                        raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, p.pipeline.raw);
                        raw.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, p.layout.raw, FRAME_SET, &[self.scene.frame_set], &[]);
                        bound = Some(d.units);
                    }
                    // Each draw binds the streams its permutation reads: UVs only when textured.
                    let n = if p.uses_uv { 3 } else { 2 };
                    let buffers: Vec<vk::Buffer> = o.streams.iter().take(n).map(|b| b.raw).collect();
                    raw.cmd_bind_vertex_buffers(cmd, 0, &buffers, &vec![0; buffers.len()]);
                    if let Some(range) = p.layout.push_constant {
                        raw.cmd_push_constants(cmd, p.layout.raw, range.stage_flags, 0, bytemuck::bytes_of(&push));
                    }
                    raw.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, p.layout.raw, MATERIAL_SET, &[d.set], &[]);
                    raw.cmd_draw_indexed(cmd, d.range.count, 1, d.range.first, 0, 0);
                }
            }
        }
        self.target.end(device, cmd);
    }

    /// Copies the last drawn image to host memory.
    pub fn read(&mut self) -> Result<Frame> {
        let t = Instant::now();
        let device = &self.ctx.device;
        let readback = Readback::new(device, &self.target.output)?;
        device.one_shot(|cmd| {
            readback.record(device, cmd, &self.target.output, Access::COLOR_ATTACHMENT);
            Ok(())
        })?;
        let rgba = readback.bytes()?;
        self.timings.readback = t.elapsed();
        Ok(Frame { width: readback.width, height: readback.height, rgba })
    }
}

/// Prepares, draws and reads back `scene` once.
pub fn render(ctx: &Context, scene: &Scene) -> Result<(Frame, Timings)> {
    let mut p = Prepared::new(ctx, scene)?;
    p.draw()?;
    let frame = p.read()?;
    Ok((frame, p.timings))
}
