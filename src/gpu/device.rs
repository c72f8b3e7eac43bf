//! The logical device: one graphics queue, the gpu-allocator instance and a command pool.
//!
//! `Device` is a cheap handle (`Arc`). Every RAII resource holds one, so the device, and the
//! instance behind it, are destroyed only after the last buffer, image or pipeline is gone.

use std::mem::ManuallyDrop;
use std::ops::Deref;
use std::sync::{Arc, Mutex};

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme, Allocator, AllocatorCreateDesc};
use gpu_allocator::{AllocatorDebugSettings, MemoryLocation};

use super::adapter::Adapter;
use super::error::{GpuError, VkCheck};
use super::instance::Instance;

pub struct DeviceInner {
    pub raw: ash::Device,
    pub adapter: Adapter,
    pub queue_family: u32,
    pub(crate) queue: Mutex<vk::Queue>,
    pub(crate) command_pool: Mutex<vk::CommandPool>,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    pub instance: Arc<Instance>,
}

#[derive(Clone)]
pub struct Device(Arc<DeviceInner>);

impl Deref for Device {
    type Target = DeviceInner;
    fn deref(&self) -> &DeviceInner {
        &self.0
    }
}

impl Device {
    pub fn new(instance: Arc<Instance>, adapter: Adapter) -> Result<Self, GpuError> {
        let queue_family = adapter.usable.clone().map_err(GpuError::NoUsableDevice)?;
        let priorities = [1.0];
        let queues = [vk::DeviceQueueCreateInfo::default().queue_family_index(queue_family).queue_priorities(&priorities)];
        let mut features13 = vk::PhysicalDeviceVulkan13Features::default().dynamic_rendering(true).synchronization2(true);
        let core = vk::PhysicalDeviceFeatures::default().sampler_anisotropy(adapter.anisotropy);
        let info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_features(&core)
            .push_next(&mut features13);
        let raw = unsafe { instance.raw.create_device(adapter.raw, &info, None) }.check("vkCreateDevice")?;
        let queue = unsafe { raw.get_device_queue(queue_family, 0) };

        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(queue_family)
            .flags(vk::CommandPoolCreateFlags::TRANSIENT | vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        let command_pool = match unsafe { raw.create_command_pool(&pool_info, None) } {
            Ok(p) => p,
            Err(e) => {
                unsafe { raw.destroy_device(None) };
                return Err(GpuError::Vk { call: "vkCreateCommandPool", result: e });
            }
        };
        let mut debug_settings = AllocatorDebugSettings::default();
        debug_settings.log_leaks_on_shutdown = true;
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.raw.clone(),
            device: raw.clone(),
            physical_device: adapter.raw,
            debug_settings,
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        });
        let allocator = match allocator {
            Ok(a) => a,
            Err(e) => {
                unsafe {
                    raw.destroy_command_pool(command_pool, None);
                    raw.destroy_device(None);
                }
                return Err(e.into());
            }
        };
        log::info!("using {} ({}, {})", adapter.name, adapter.type_name(), adapter.driver_name);
        Ok(Self(Arc::new(DeviceInner {
            raw,
            adapter,
            queue_family,
            queue: Mutex::new(queue),
            command_pool: Mutex::new(command_pool),
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            instance,
        })))
    }

    pub fn limits(&self) -> &vk::PhysicalDeviceLimits {
        self.adapter.limits()
    }

    /// Allocates memory for a buffer or image. `linear` is true for buffers and linear images.
    pub(crate) fn allocate(
        &self,
        name: &str,
        requirements: vk::MemoryRequirements,
        location: MemoryLocation,
        linear: bool,
    ) -> Result<Allocation, GpuError> {
        let mut a = self.allocator.lock().map_err(|_| GpuError::Config("allocator lock poisoned".into()))?;
        Ok(a.allocate(&AllocationCreateDesc {
            name,
            requirements,
            location,
            linear,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        })?)
    }

    pub(crate) fn free(&self, allocation: Allocation) {
        match self.allocator.lock() {
            Ok(mut a) => {
                if let Err(e) = a.free(allocation) {
                    log::error!("freeing GPU memory: {e}");
                }
            }
            Err(_) => log::error!("allocator lock poisoned; leaking an allocation"),
        }
    }

    pub fn wait_idle(&self) -> Result<(), GpuError> {
        unsafe { self.raw.device_wait_idle() }.check("vkDeviceWaitIdle")
    }
}

impl Drop for DeviceInner {
    fn drop(&mut self) {
        unsafe {
            let _ = self.raw.device_wait_idle();
            if let Ok(pool) = self.command_pool.lock() {
                self.raw.destroy_command_pool(*pool, None);
            }
            // The allocator frees its memory blocks; it must go before the device.
            ManuallyDrop::drop(&mut self.allocator);
            self.raw.destroy_device(None);
        }
    }
}
