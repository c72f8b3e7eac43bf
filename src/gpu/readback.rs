//! Reading an image back to host memory: a copy into a host-visible buffer, recorded into the
//! caller's command buffer so that draw and readback are one submit.

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::buffer::Buffer;
use super::error::GpuError;
use super::image::{transition, Access, Image};
use super::Device;

pub struct Readback {
    buffer: Buffer,
    pub width: u32,
    pub height: u32,
    pub level: u32,
    texel: usize,
}

impl Readback {
    /// A buffer for level 0 of a 4-byte-per-texel colour image.
    pub fn new(device: &Device, image: &Image) -> Result<Self, GpuError> {
        Self::level(device, image, 0, 4)
    }

    /// A buffer for mip `level` of an image with `texel`-byte texels.
    pub fn level(device: &Device, image: &Image, level: u32, texel: usize) -> Result<Self, GpuError> {
        let vk::Extent2D { width, height } = image.desc.extent;
        let (width, height) = ((width >> level).max(1), (height >> level).max(1));
        let size = width as u64 * height as u64 * texel as u64;
        let buffer = Buffer::new(device, "readback", size, vk::BufferUsageFlags::TRANSFER_DST, MemoryLocation::GpuToCpu)?;
        Ok(Self { buffer, width, height, level, texel })
    }

    /// Moves the level from `from` to TRANSFER_SRC, copies it into the buffer and makes the
    /// copy visible to the host. The level stays in TRANSFER_SRC.
    pub fn record(&self, device: &Device, cmd: vk::CommandBuffer, image: &Image, from: Access) {
        let range = vk::ImageSubresourceRange::default()
            .aspect_mask(image.aspect)
            .base_mip_level(self.level)
            .level_count(1)
            .layer_count(1);
        transition(device, cmd, &[(image, range, from, Access::TRANSFER_SRC)]);
        let region = vk::BufferImageCopy::default()
            .image_subresource(
                vk::ImageSubresourceLayers::default().aspect_mask(image.aspect).mip_level(self.level).layer_count(1),
            )
            .image_extent(vk::Extent3D { width: self.width, height: self.height, depth: 1 });
        unsafe {
            device.raw.cmd_copy_image_to_buffer(cmd, image.raw, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, self.buffer.raw, &[region]);
        }
        let to_host = [vk::BufferMemoryBarrier2::default()
            .buffer(self.buffer.raw)
            .size(vk::WHOLE_SIZE)
            .src_stage_mask(vk::PipelineStageFlags2::TRANSFER)
            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags2::HOST)
            .dst_access_mask(vk::AccessFlags2::HOST_READ)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)];
        let dep = vk::DependencyInfo::default().buffer_memory_barriers(&to_host);
        unsafe { device.raw.cmd_pipeline_barrier2(cmd, &dep) };
    }

    /// The texels, row by row from the top, after the submit that recorded the copy completed.
    pub fn bytes(&self) -> Result<Vec<u8>, GpuError> {
        let mapped = self.buffer.mapped().ok_or_else(|| GpuError::Config("readback buffer is not mapped".into()))?;
        Ok(mapped[..(self.width as usize * self.height as usize * self.texel)].to_vec())
    }
}
