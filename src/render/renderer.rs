//! Turns a [`Scene`] into GPU work: decides the pipeline, uploads the scene, records the pass,
//! and reads the image back.

use std::time::{Duration, Instant};

use ash::vk;
use glam::Mat4;

use super::target::{RenderTarget, COLOR_FORMAT, DEPTH_FORMAT};
use super::uniforms::{FrameUniforms, MaterialUniforms, ObjectPush, MAX_LIGHTS};
use super::upload::{GpuScene, FRAME_SET, MATERIAL_SET};
use crate::gpu::descriptors::PipelineLayout;
use crate::gpu::image::Access;
use crate::gpu::pipeline::{GraphicsDesc, Pipeline, VertexStream};
use crate::gpu::readback::Readback;
use crate::gpu::shader::{self, ShaderModule};
use crate::gpu::{Context, GpuError};
use crate::model::Scene;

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

/// A scene made ready to draw: pipeline, target and uploaded data.
pub struct Prepared<'a> {
    ctx: &'a Context,
    layout: PipelineLayout,
    pipeline: Pipeline,
    target: RenderTarget,
    scene: GpuScene,
    background: [f32; 3],
    pub timings: Timings,
    // Shader modules are only needed while the pipeline is created, but are cheap to keep.
    _modules: [ShaderModule; 2],
}

const VERTEX_STREAMS: [VertexStream; 2] = [
    VertexStream { location: 0, format: vk::Format::R32G32B32_SFLOAT, stride: 12 },
    VertexStream { location: 1, format: vk::Format::R32G32B32_SFLOAT, stride: 12 },
];

impl<'a> Prepared<'a> {
    pub fn new(ctx: &'a Context, scene: &Scene) -> Result<Self, GpuError> {
        let device = &ctx.device;
        if scene.lights.len() > MAX_LIGHTS {
            return Err(GpuError::Unsupported(format!(
                "the scene has {} lights; at most {MAX_LIGHTS} are supported",
                scene.lights.len()
            )));
        }
        let [w, h] = scene.output.size;
        let target = RenderTarget::new(device, w, h, scene.output.samples)?;

        let t = Instant::now();
        let vs = ShaderModule::new(device, shader::find("mesh.vert", "default")?, ctx.shader_compiler)?;
        let fs = ShaderModule::new(device, shader::find("mesh.frag", "default")?, ctx.shader_compiler)?;
        let layout = PipelineLayout::from_shaders(device, &[&vs, &fs])?;
        layout.expect_uniform(FRAME_SET, 0, std::mem::size_of::<FrameUniforms>())?;
        layout.expect_uniform(MATERIAL_SET, 0, std::mem::size_of::<MaterialUniforms>())?;
        layout.expect_push_constant(std::mem::size_of::<ObjectPush>())?;
        let pipeline = Pipeline::graphics(
            device,
            &ctx.pipeline_cache,
            &GraphicsDesc {
                vertex: &vs,
                fragment: &fs,
                layout: &layout,
                streams: &VERTEX_STREAMS,
                color_format: COLOR_FORMAT,
                depth_format: DEPTH_FORMAT,
                samples: target.samples,
                // OBJ files disagree about winding; draw both sides and let depth sort it out.
                cull_mode: vk::CullModeFlags::NONE,
            },
        )?;
        let pipeline_time = t.elapsed();

        let t = Instant::now();
        let mut gpu_scene = GpuScene::upload(device, &layout, scene)?;
        let camera = scene.camera();
        let lights = scene.lights_for(&camera);
        gpu_scene.set_frame(&FrameUniforms::new(&camera, scene.aspect(), scene.ambient, &lights))?;
        let upload = t.elapsed();

        Ok(Self {
            ctx,
            layout,
            pipeline,
            target,
            scene: gpu_scene,
            background: scene.output.background,
            timings: Timings { pipeline: pipeline_time, upload, ..Default::default() },
            _modules: [vs, fs],
        })
    }

    /// Draws the scene into the target and waits for it.
    pub fn draw(&mut self) -> Result<(), GpuError> {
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
        unsafe {
            raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.raw);
            raw.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, self.layout.raw, FRAME_SET, &[self.scene.frame_set], &[]);
            for o in &self.scene.objects {
                let buffers: Vec<vk::Buffer> = o.streams.iter().map(|b| b.raw).collect();
                let offsets = vec![0; buffers.len()];
                raw.cmd_bind_vertex_buffers(cmd, 0, &buffers, &offsets);
                raw.cmd_bind_index_buffer(cmd, o.indices.raw, 0, vk::IndexType::UINT32);
                if let Some(range) = self.layout.push_constant {
                    raw.cmd_push_constants(cmd, self.layout.raw, range.stage_flags, 0, bytemuck::bytes_of(&push));
                }
                for (r, set) in &o.draws {
                    raw.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, self.layout.raw, MATERIAL_SET, &[*set], &[]);
                    raw.cmd_draw_indexed(cmd, r.count, 1, r.first, 0, 0);
                }
            }
        }
        self.target.end(device, cmd);
    }

    /// Copies the last drawn image to host memory.
    pub fn read(&mut self) -> Result<Frame, GpuError> {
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
pub fn render(ctx: &Context, scene: &Scene) -> Result<(Frame, Timings), GpuError> {
    let mut p = Prepared::new(ctx, scene)?;
    p.draw()?;
    let frame = p.read()?;
    Ok((frame, p.timings))
}
