//! Batched uploads: many device-local buffers filled through one command buffer and one wait,
//! instead of a submit per buffer.

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::buffer::Buffer;
use super::error::GpuError;
use super::Device;

pub struct Staging {
    device: Device,
    staging: Vec<Buffer>,
    copies: Vec<(vk::Buffer, vk::Buffer, u64)>,
}

impl Staging {
    pub fn new(device: &Device) -> Self {
        Self { device: device.clone(), staging: Vec::new(), copies: Vec::new() }
    }

    /// A device-local buffer that will hold `bytes` once [`Staging::finish`] has run.
    pub fn buffer(&mut self, name: &str, bytes: &[u8], usage: vk::BufferUsageFlags) -> Result<Buffer, GpuError> {
        let src = Buffer::with_data(&self.device, name, bytes, vk::BufferUsageFlags::TRANSFER_SRC, MemoryLocation::CpuToGpu)?;
        let dst = Buffer::new(&self.device, name, bytes.len() as u64, usage | vk::BufferUsageFlags::TRANSFER_DST, MemoryLocation::GpuOnly)?;
        self.copies.push((src.raw, dst.raw, bytes.len().max(1) as u64));
        self.staging.push(src);
        Ok(dst)
    }

    /// Records every copy, submits once and waits; the staging memory is freed after.
    pub fn finish(self) -> Result<(), GpuError> {
        if self.copies.is_empty() {
            return Ok(());
        }
        let d = &self.device;
        d.one_shot(|cmd| {
            for &(src, dst, size) in &self.copies {
                unsafe { d.raw.cmd_copy_buffer(cmd, src, dst, &[vk::BufferCopy::default().size(size)]) };
            }
            // The fence only makes the copies visible to the host; later submissions that
            // read these buffers as vertices, indices or uniforms need this barrier (its second
            // scope covers every later command in submission order).
            let barrier = [vk::MemoryBarrier2::default()
                .src_stage_mask(vk::PipelineStageFlags2::TRANSFER)
                .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
                .dst_stage_mask(vk::PipelineStageFlags2::VERTEX_INPUT | vk::PipelineStageFlags2::VERTEX_SHADER | vk::PipelineStageFlags2::FRAGMENT_SHADER)
                .dst_access_mask(
                    vk::AccessFlags2::VERTEX_ATTRIBUTE_READ | vk::AccessFlags2::INDEX_READ | vk::AccessFlags2::UNIFORM_READ,
                )];
            unsafe { d.raw.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().memory_barriers(&barrier)) };
            Ok(())
        })
    }
}
