//! Buffers that own their memory and free it on drop.

use ash::vk;
use gpu_allocator::vulkan::Allocation;
use gpu_allocator::MemoryLocation;

use super::error::{GpuError, VkCheck};
use super::Device;

/// A `VkBuffer` and its memory.
pub struct Buffer {
    device: Device,
    pub(crate) raw: vk::Buffer,
    allocation: Option<Allocation>,
    size: vk::DeviceSize,
}

impl Buffer {
    /// A buffer of `size` bytes (at least 1) in `location`, labelled `name`.
    pub fn new(
        device: &Device,
        name: &str,
        size: vk::DeviceSize,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Self, GpuError> {
        let size = size.max(1);
        let info = vk::BufferCreateInfo::default().size(size).usage(usage).sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: a valid device and create info.
        let raw = unsafe { device.raw.create_buffer(&info, None) }.check("vkCreateBuffer")?;
        // SAFETY: `raw` was just created on this device.
        let requirements = unsafe { device.raw.get_buffer_memory_requirements(raw) };
        let bound = device.allocate(name, requirements, location, true).and_then(|a| {
            // SAFETY: the allocation satisfies `requirements` and is bound to nothing else.
            unsafe { device.raw.bind_buffer_memory(raw, a.memory(), a.offset()) }.check("vkBindBufferMemory")?;
            Ok(a)
        });
        match bound {
            Ok(a) => {
                device.set_name(raw, name);
                Ok(Self { device: device.clone(), raw, allocation: Some(a), size })
            }
            Err(e) => {
                // SAFETY: the buffer was never used.
                unsafe { device.raw.destroy_buffer(raw, None) };
                Err(e)
            }
        }
    }

    /// A host-visible buffer filled with `bytes`.
    pub fn with_data(
        device: &Device,
        name: &str,
        bytes: &[u8],
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Self, GpuError> {
        let mut b = Self::new(device, name, bytes.len() as u64, usage, location)?;
        b.write(0, bytes)?;
        Ok(b)
    }

    /// The `VkBuffer`.
    pub fn raw(&self) -> vk::Buffer {
        self.raw
    }

    /// Its size in bytes.
    pub fn size(&self) -> vk::DeviceSize {
        self.size
    }

    /// Host-visible bytes; `None` for device-local memory.
    pub fn mapped(&self) -> Option<&[u8]> {
        self.allocation.as_ref()?.mapped_slice()
    }

    /// Copies `bytes` into host-visible memory at `offset`.
    pub fn write(&mut self, offset: usize, bytes: &[u8]) -> Result<(), GpuError> {
        let size = self.size;
        let slice = self
            .allocation
            .as_mut()
            .and_then(|a| a.mapped_slice_mut())
            .ok_or_else(|| GpuError::NotHostVisible { what: "the buffer written" })?;
        let end = offset.checked_add(bytes.len()).filter(|&e| e <= slice.len()).ok_or_else(|| {
            GpuError::OutOfBounds { offset: offset as u64, len: bytes.len() as u64, size: size as u64 }
        })?;
        slice[offset..end].copy_from_slice(bytes);
        Ok(())
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        if let Some(a) = self.allocation.take() {
            self.device.free(a);
        }
        // SAFETY: ashlar created the buffer; every submit using it was waited for.
        unsafe { self.device.raw.destroy_buffer(self.raw, None) };
    }
}

/// One side of a buffer barrier: the stages and accesses before or after it.
#[derive(Clone, Copy, Debug)]
pub struct BufferAccess {
    /// The pipeline stages.
    pub stage: vk::PipelineStageFlags2,
    /// The memory accesses.
    pub access: vk::AccessFlags2,
}

impl BufferAccess {
    /// A compute shader's storage writes.
    pub const COMPUTE_WRITE: Self = Self { stage: vk::PipelineStageFlags2::COMPUTE_SHADER, access: vk::AccessFlags2::SHADER_STORAGE_WRITE };
    /// A transfer's writes (copies into the buffer).
    pub const TRANSFER_WRITE: Self = Self { stage: vk::PipelineStageFlags2::TRANSFER, access: vk::AccessFlags2::TRANSFER_WRITE };
    /// The host's reads, after the submit is waited for.
    pub const HOST_READ: Self = Self { stage: vk::PipelineStageFlags2::HOST, access: vk::AccessFlags2::HOST_READ };
}

/// Records a barrier making `src` writes to the first `size` bytes of `buffer` visible to `dst`
/// (one queue family, no ownership transfer).
///
/// # Safety
/// `cmd` must be a command buffer of `device` in the recording state, outside a render pass,
/// and `buffer` a live buffer of `device` that outlives the command buffer's execution.
pub unsafe fn record_buffer_barrier(device: &Device, cmd: vk::CommandBuffer, buffer: vk::Buffer, size: vk::DeviceSize, src: BufferAccess, dst: BufferAccess) {
    let barrier = [vk::BufferMemoryBarrier2::default()
        .buffer(buffer)
        .offset(0)
        .size(size)
        .src_stage_mask(src.stage)
        .src_access_mask(src.access)
        .dst_stage_mask(dst.stage)
        .dst_access_mask(dst.access)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)];
    // SAFETY: the caller guarantees `cmd` is recording outside a render pass and `buffer` lives.
    unsafe { device.raw.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().buffer_memory_barriers(&barrier)) };
}
