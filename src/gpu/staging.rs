//! Batched uploads: a scene's device-local buffers and textures (with their mip chains) filled
//! through one command buffer, instead of a submit per resource.
//!
//! The batch is either submitted on ashlar's queue and waited for ([`Staging::finish`]), or
//! recorded into a host's command buffer ([`Staging::record_into`]), in which case the staging
//! memory lives in the returned [`PendingUpload`] until the host says the work completed.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::buffer::Buffer;
use super::error::GpuError;
// The one import circle left between files, on purpose: a texture is created into a staging
// batch (texture.rs takes `&mut Staging`), and the batch holds the texture until its copies and
// mip chain are recorded (this file keeps `Arc<Texture>`). Splitting them would only move the
// pair into one file.
use super::texture::Texture;
use super::Device;

/// GPU work that turns uploaded data into more (a cube-map conversion, a prefilter), recorded
/// after every copy of the batch. The pass owns (or shares) everything its commands use, and
/// is kept until the batch has executed.
pub trait Pass: Send + Sync {
    /// Records the pass into `cmd`, which is recording outside a render pass, after the
    /// batch's copies and their barriers.
    fn record(&self, device: &Device, cmd: vk::CommandBuffer);
}

/// Uploads waiting to be recorded.
pub struct Staging {
    device: Device,
    buffers: Vec<(Buffer, vk::Buffer, u64)>,
    textures: Vec<(Buffer, Arc<Texture>, Vec<vk::BufferImageCopy>)>,
    passes: Vec<Box<dyn Pass>>,
}

/// Staging memory of a batch recorded into a host's command buffer.
#[must_use = "dropping it frees staging memory the recorded copies still read"]
pub struct PendingUpload {
    _staging: Vec<Buffer>,
    _textures: Vec<Arc<Texture>>,
    _passes: Vec<Box<dyn Pass>>,
}

impl PendingUpload {
    /// Frees the staging memory.
    ///
    /// # Safety
    /// The command buffer the batch was recorded into must have finished executing (or never
    /// be submitted).
    pub unsafe fn complete(self) {}
}

impl Staging {
    /// An empty batch.
    pub fn new(device: &Device) -> Self {
        Self { device: device.clone(), buffers: Vec::new(), textures: Vec::new(), passes: Vec::new() }
    }

    /// A device-local buffer that will hold `bytes` once the batch has run.
    pub fn buffer(&mut self, name: &str, bytes: &[u8], usage: vk::BufferUsageFlags) -> Result<Buffer, GpuError> {
        let src = Buffer::with_data(&self.device, &format!("{name} staging"), bytes, vk::BufferUsageFlags::TRANSFER_SRC, MemoryLocation::CpuToGpu)?;
        let dst = Buffer::new(&self.device, name, bytes.len() as u64, usage | vk::BufferUsageFlags::TRANSFER_DST, MemoryLocation::GpuOnly)?;
        let raw = dst.raw();
        self.buffers.push((src, raw, bytes.len().max(1) as u64));
        Ok(dst)
    }

    pub(crate) fn push_texture(&mut self, src: Buffer, texture: Arc<Texture>, regions: Vec<vk::BufferImageCopy>) {
        self.textures.push((src, texture, regions));
    }

    /// Adds a pass, recorded after every copy (in the order passes were added).
    pub fn push_pass(&mut self, pass: Box<dyn Pass>) {
        self.passes.push(pass);
    }

    /// Whether there is nothing to upload.
    pub fn is_empty(&self) -> bool {
        self.buffers.is_empty() && self.textures.is_empty() && self.passes.is_empty()
    }

    fn record(&self, cmd: vk::CommandBuffer) {
        self.record_copies(cmd);
        for pass in &self.passes {
            pass.record(&self.device, cmd);
        }
    }

    /// The copies and the barrier that makes them visible to later work.
    fn record_copies(&self, cmd: vk::CommandBuffer) {
        let d = &self.device;
        for &(ref src, dst, size) in &self.buffers {
            // SAFETY: `cmd` is recording; both buffers are at least `size` bytes.
            unsafe { d.raw.cmd_copy_buffer(cmd, src.raw(), dst, &[vk::BufferCopy::default().size(size)]) };
        }
        for (src, texture, regions) in &self.textures {
            texture.record_upload(d, cmd, src, regions);
        }
        // Later work reads these buffers as vertices, indices or uniforms: this barrier's second
        // scope covers every later command in submission order. (Textures have their own.)
        let barrier = [vk::MemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::TRANSFER)
            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .dst_stage_mask(
                vk::PipelineStageFlags2::VERTEX_INPUT
                    | vk::PipelineStageFlags2::VERTEX_SHADER
                    | vk::PipelineStageFlags2::FRAGMENT_SHADER
                    | vk::PipelineStageFlags2::COMPUTE_SHADER,
            )
            .dst_access_mask(vk::AccessFlags2::VERTEX_ATTRIBUTE_READ | vk::AccessFlags2::INDEX_READ | vk::AccessFlags2::UNIFORM_READ)];
        // SAFETY: `cmd` is recording.
        unsafe { d.raw.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().memory_barriers(&barrier)) };
    }

    /// Records every copy, submits once on ashlar's queue and waits; the staging memory is
    /// freed after.
    pub fn finish(self) -> Result<(), GpuError> {
        if self.is_empty() {
            return Ok(());
        }
        self.device.one_shot(|cmd| {
            self.record(cmd);
            Ok(())
        })
    }

    /// As [`Staging::finish`], but the copies and then each pass go in their own submit, each
    /// waited for, and `report(done, total)` is called after each pass: long GPU work (a large
    /// noise texture made band by band) shows progress. The same commands in the same order:
    /// a barrier orders everything submitted after it on the queue, so splitting changes
    /// nothing but the waits.
    pub fn finish_reporting(self, report: &dyn Fn(u64, u64)) -> Result<(), GpuError> {
        if self.passes.len() < 2 {
            return self.finish();
        }
        self.device.one_shot(|cmd| {
            self.record_copies(cmd);
            Ok(())
        })?;
        let total = self.passes.len() as u64;
        for (i, pass) in self.passes.iter().enumerate() {
            self.device.one_shot(|cmd| {
                pass.record(&self.device, cmd);
                Ok(())
            })?;
            report(i as u64 + 1, total);
        }
        Ok(())
    }

    /// Records the batch into the host's `cmd` and submits nothing.
    ///
    /// # Safety
    /// `cmd` must be a primary command buffer of this device in the recording state, for a
    /// queue of ashlar's queue family, and be submitted before any command buffer that uses
    /// what the batch uploads.
    pub unsafe fn record_into(self, cmd: vk::CommandBuffer) -> PendingUpload {
        self.record(cmd);
        let mut staging: Vec<Buffer> = self.buffers.into_iter().map(|(src, _, _)| src).collect();
        let mut textures = Vec::new();
        for (src, texture, _) in self.textures {
            staging.push(src);
            textures.push(texture);
        }
        PendingUpload { _staging: staging, _textures: textures, _passes: self.passes }
    }
}
