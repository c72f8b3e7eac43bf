//! Reading an image back to host memory: a copy of one level and layer (a whole 3D level) into
//! a host-visible buffer, recorded into the caller's command buffer so that draw and readback
//! can be one submit.

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::buffer::{record_buffer_barrier, BufferAccess};
use super::buffer::Buffer;
use super::error::GpuError;
use super::image::{Access, Image, ImageKind};
use super::Device;

/// A host-visible buffer for one level and layer of an image, and the copy into it.
pub struct Readback {
    buffer: Buffer,
    /// Width of the level read.
    pub width: u32,
    /// Height of the level read.
    pub height: u32,
    /// Depth slices read (1 unless the image is 3D).
    pub depth: u32,
    /// The mip level read.
    pub level: u32,
    /// The array layer (cube face) read.
    pub layer: u32,
    texel: usize,
}

impl Readback {
    /// Records the copy in a submit of its own, waits, and returns the bytes.
    pub fn read(device: &Device, image: &Image, level: u32, layer: u32, texel: usize) -> Result<Vec<u8>, GpuError> {
        let r = Self::layer(device, image, level, layer, texel)?;
        device.one_shot(|cmd| {
            // SAFETY: `one_shot` hands a recording buffer of this device and waits for it
            // while `image` and `r` are borrowed.
            unsafe { r.record(device, cmd, image) };
            Ok(())
        })?;
        r.bytes()
    }

    /// A buffer for level 0, layer 0 of a 4-byte-per-texel colour image.
    pub fn new(device: &Device, image: &Image) -> Result<Self, GpuError> {
        Self::level(device, image, 0, 4)
    }

    /// A buffer for mip `level`, layer 0, of an image with `texel`-byte texels.
    pub fn level(device: &Device, image: &Image, level: u32, texel: usize) -> Result<Self, GpuError> {
        Self::layer(device, image, level, 0, texel)
    }

    /// A buffer for mip `level` of `layer` (every depth slice of a 3D level).
    pub fn layer(device: &Device, image: &Image, level: u32, layer: u32, texel: usize) -> Result<Self, GpuError> {
        let desc = image.desc();
        if level >= desc.mip_levels || layer >= desc.layers {
            return Err(GpuError::NoSubresource { level, layer, levels: desc.mip_levels, layers: desc.layers });
        }
        let e = desc.level_extent(level);
        let depth = if desc.kind == ImageKind::D3 { e.depth } else { 1 };
        let size = e.width as u64 * e.height as u64 * depth as u64 * texel as u64;
        let buffer = Buffer::new(device, "readback", size, vk::BufferUsageFlags::TRANSFER_DST, MemoryLocation::GpuToCpu)?;
        Ok(Self { buffer, width: e.width, height: e.height, depth, level, layer, texel })
    }

    /// Moves the whole image from its tracked state to TRANSFER_SRC, copies the level and
    /// layer into the buffer and makes the copy visible to the host. The image stays in
    /// TRANSFER_SRC (and is tracked so).
    ///
    /// # Safety
    /// `cmd` must be a command buffer of `device` in the recording state, outside a render
    /// pass; `image` must be the one this readback was made for, and both it and `self` must
    /// outlive the command buffer's execution.
    pub unsafe fn record(&self, device: &Device, cmd: vk::CommandBuffer, image: &Image) {
        image.transition_to(cmd, Access::TRANSFER_SRC);
        let region = vk::BufferImageCopy::default()
            .image_subresource(image.layers(self.level, self.layer, 1))
            .image_extent(vk::Extent3D { width: self.width, height: self.height, depth: self.depth });
        // SAFETY: `cmd` is recording; the image is in TRANSFER_SRC and the region fits both.
        unsafe {
            device.raw.cmd_copy_image_to_buffer(cmd, image.raw(), vk::ImageLayout::TRANSFER_SRC_OPTIMAL, self.buffer.raw(), &[region]);
        }
        // SAFETY: `cmd` is recording outside a render pass; the readback owns the buffer.
        unsafe { record_buffer_barrier(device, cmd, self.buffer.raw(), vk::WHOLE_SIZE, BufferAccess::TRANSFER_WRITE, BufferAccess::HOST_READ) };
    }

    /// The texels, row by row from the top (slice by slice for 3D), after the submit that
    /// recorded the copy completed.
    pub fn bytes(&self) -> Result<Vec<u8>, GpuError> {
        let mapped = self.buffer.mapped().ok_or_else(|| GpuError::NotHostVisible { what: "the readback buffer" })?;
        Ok(mapped[..(self.width as usize * self.height as usize * self.depth as usize * self.texel)].to_vec())
    }
}
