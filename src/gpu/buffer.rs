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
            .ok_or_else(|| GpuError::Config("write to a buffer that is not host-visible".into()))?;
        let end = offset.checked_add(bytes.len()).filter(|&e| e <= slice.len()).ok_or_else(|| {
            GpuError::Config(format!("write of {} bytes at {offset} past a {size}-byte buffer", bytes.len()))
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
