//! The logical device: one queue, the gpu-allocator instance, and one reusable command buffer
//! and fence for ashlar's own submits. Either ashlar creates it, or a host hands in its own.
//!
//! `Device` is a cheap handle (`Arc`). Every RAII resource holds one, so the device, and the
//! instance behind it, are destroyed only after the last buffer, image or pipeline is gone; a
//! host's device and instance are never destroyed at all.

use std::mem::ManuallyDrop;
use std::ops::Deref;
use std::sync::{Arc, Mutex};

use ash::{ext, vk};
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme, Allocator, AllocatorCreateDesc};
use gpu_allocator::{AllocatorDebugSettings, MemoryLocation};

use super::adapter::Adapter;
use super::error::{GpuError, VkCheck};
use super::instance::Instance;
use super::requirements::{DeviceRequirements, Features};

/// The command buffer and fence that [`Device::one_shot`] reuses, with their pool.
pub(crate) struct SubmitSlot {
    pub(crate) pool: vk::CommandPool,
    pub(crate) cmd: vk::CommandBuffer,
    pub(crate) fence: vk::Fence,
}

/// The shared state behind a [`Device`] handle.
pub struct DeviceInner {
    pub(crate) raw: ash::Device,
    pub(crate) adapter: Adapter,
    pub(crate) queue_family: u32,
    pub(crate) queue: vk::Queue,
    /// Held around every `vkQueueSubmit2` and wait on `queue`; a host that submits to the same
    /// queue shares it (see [`Device::queue_lock`]).
    pub(crate) queue_lock: Arc<Mutex<()>>,
    pub(crate) submit: Mutex<SubmitSlot>,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    debug_utils: Option<ext::debug_utils::Device>,
    pub(crate) enabled: Features,
    /// False for a host's device: ashlar destroys only what it created on it.
    owned: bool,
    pub(crate) instance: Arc<Instance>,
}

/// A logical device ashlar renders with.
#[derive(Clone)]
pub struct Device(Arc<DeviceInner>);

impl Deref for Device {
    type Target = DeviceInner;
    fn deref(&self) -> &DeviceInner {
        &self.0
    }
}

/// A host's queue: which one ashlar may submit to, and the lock both sides hold to submit.
pub(crate) struct HostQueue {
    pub family: u32,
    pub index: u32,
    pub lock: Option<Arc<Mutex<()>>>,
}

impl Device {
    /// Creates a device on `adapter` with [`DeviceRequirements`]' features, one queue of its
    /// graphics family.
    pub fn new(instance: Arc<Instance>, mut adapter: Adapter) -> Result<Self, GpuError> {
        let queue_family = adapter.usable.clone().map_err(GpuError::NoUsableDevice)?;
        let needs = DeviceRequirements::default();
        let enabled = needs.to_enable(&adapter.features);
        let priorities = [1.0];
        let queues = [vk::DeviceQueueCreateInfo::default().queue_family_index(queue_family).queue_priorities(&priorities)];
        let mut features13 = needs.vulkan13_features();
        let core = needs.core_features(&adapter.features);
        let extensions: Vec<_> = needs.extensions.iter().map(|e| e.as_ptr()).collect();
        let info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_extension_names(&extensions)
            .enabled_features(&core)
            .push_next(&mut features13);
        // SAFETY: `info` points at locals that outlive the call; the adapter is of `instance`.
        let raw = unsafe { instance.raw.create_device(adapter.raw, &info, None) }.check("vkCreateDevice")?;
        adapter.anisotropy = enabled.sampler_anisotropy;
        let queue = HostQueue { family: queue_family, index: 0, lock: None };
        Self::finish(instance, adapter, raw, queue, enabled, true)
    }

    /// Wraps a host's device. Checks it against [`DeviceRequirements`]; destroys nothing of
    /// the host's on drop.
    ///
    /// # Safety
    /// `raw` must be a device created on `adapter.raw` from `instance` with at least the
    /// features in `enabled`, having a queue `queue.index` in family `queue.family`; it must
    /// outlive the returned value and every object made with it; any other user of that queue
    /// must hold `queue.lock` while submitting to it or waiting on it.
    pub(crate) unsafe fn from_raw(
        instance: Arc<Instance>,
        mut adapter: Adapter,
        raw: ash::Device,
        queue: HostQueue,
        enabled: Features,
    ) -> Result<Self, GpuError> {
        DeviceRequirements::default().check(instance.api_version, adapter.api_version, &enabled, &adapter.features)?;
        // SAFETY: the caller guarantees the family and index name a queue of `raw`.
        let families = unsafe { instance.raw.get_physical_device_queue_family_properties(adapter.raw) };
        match families.get(queue.family as usize) {
            Some(f) if f.queue_flags.contains(vk::QueueFlags::GRAPHICS) && queue.index < f.queue_count => {}
            _ => {
                return Err(GpuError::MissingRequirement(format!(
                    "queue {} of family {} is not a graphics queue of this device",
                    queue.index, queue.family
                )))
            }
        }
        adapter.anisotropy = enabled.sampler_anisotropy;
        Self::finish(instance, adapter, raw, queue, enabled, false)
    }

    /// The parts both constructors share: the queue, the submit slot, the allocator. On an
    /// error, destroys what it made (and the device itself when `owned`).
    fn finish(
        instance: Arc<Instance>,
        adapter: Adapter,
        raw: ash::Device,
        queue: HostQueue,
        enabled: Features,
        owned: bool,
    ) -> Result<Self, GpuError> {
        let destroy_device = |raw: &ash::Device| {
            if owned {
                // SAFETY: ashlar created `raw` and nothing made from it is left.
                unsafe { raw.destroy_device(None) };
            }
        };
        // SAFETY: the family and index were checked (own device: the one queue created).
        let vk_queue = unsafe { raw.get_device_queue(queue.family, queue.index) };
        let slot = match create_submit_slot(&raw, queue.family) {
            Ok(s) => s,
            Err(e) => {
                destroy_device(&raw);
                return Err(e);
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
                destroy_submit_slot(&raw, &slot);
                destroy_device(&raw);
                return Err(e.into());
            }
        };
        let debug_utils = instance.debug_utils.then(|| ext::debug_utils::Device::new(&instance.raw, &raw));
        log::info!("using {} ({}, {})", adapter.name, adapter.type_name(), adapter.driver_name);
        let device = Self(Arc::new(DeviceInner {
            raw,
            adapter,
            queue_family: queue.family,
            queue: vk_queue,
            queue_lock: queue.lock.unwrap_or_default(),
            submit: Mutex::new(slot),
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            debug_utils,
            enabled,
            owned,
            instance,
        }));
        if let Ok(s) = device.submit.lock() {
            device.set_name(s.pool, "ashlar submit pool");
            device.set_name(s.cmd, "ashlar submit commands");
            device.set_name(s.fence, "ashlar submit fence");
        }
        Ok(device)
    }

    /// The `ash` device, for recording commands.
    pub fn raw(&self) -> &ash::Device {
        &self.raw
    }

    /// The physical device and what it is.
    pub fn adapter(&self) -> &Adapter {
        &self.adapter
    }

    /// The device's limits.
    pub fn limits(&self) -> &vk::PhysicalDeviceLimits {
        self.adapter.limits()
    }

    /// The features enabled on this device.
    pub fn enabled_features(&self) -> Features {
        self.enabled
    }

    /// Whether tessellation stages may be used: `tessellationShader` was enabled (by ashlar
    /// when the device has it, or by the host that made the device).
    pub fn supports_tessellation(&self) -> bool {
        self.enabled.tessellation_shader
    }

    /// The queue family ashlar submits to.
    pub fn queue_family(&self) -> u32 {
        self.queue_family
    }

    /// The lock held around every submit to (and wait on) ashlar's queue; a host that shares
    /// the queue holds it too.
    pub fn queue_lock(&self) -> Arc<Mutex<()>> {
        self.queue_lock.clone()
    }

    /// Labels `handle` for validation messages and debuggers, when `VK_EXT_debug_utils` is on.
    pub(crate) fn set_name<H: vk::Handle>(&self, handle: H, name: &str) {
        let Some(d) = &self.debug_utils else { return };
        let Ok(name) = std::ffi::CString::new(name.replace('\0', " ")) else { return };
        let info = vk::DebugUtilsObjectNameInfoEXT::default().object_handle(handle).object_name(&name);
        // SAFETY: `handle` is an object of this device (every caller names what it just made).
        if let Err(e) = unsafe { d.set_debug_utils_object_name(&info) } {
            log::debug!("naming an object: {e}");
        }
    }

    /// Allocates memory for a buffer or image. `linear` is true for buffers and linear images.
    pub(crate) fn allocate(
        &self,
        name: &str,
        requirements: vk::MemoryRequirements,
        location: MemoryLocation,
        linear: bool,
    ) -> Result<Allocation, GpuError> {
        let mut a = self.allocator.lock().map_err(|_| GpuError::Poisoned { lock: "allocator" })?;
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

    /// Waits for ashlar's queue to finish everything submitted to it.
    pub fn wait_idle(&self) -> Result<(), GpuError> {
        let _q = self.queue_lock.lock().map_err(|_| GpuError::Poisoned { lock: "queue" })?;
        // SAFETY: the queue lock is held, so no submit to this queue runs at the same time.
        unsafe { self.raw.queue_wait_idle(self.queue) }.check("vkQueueWaitIdle")
    }
}

fn create_submit_slot(raw: &ash::Device, family: u32) -> Result<SubmitSlot, GpuError> {
    let pool_info = vk::CommandPoolCreateInfo::default()
        .queue_family_index(family)
        .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
    // SAFETY: a valid device and create info.
    let pool = unsafe { raw.create_command_pool(&pool_info, None) }.check("vkCreateCommandPool")?;
    let alloc = vk::CommandBufferAllocateInfo::default().command_pool(pool).level(vk::CommandBufferLevel::PRIMARY).command_buffer_count(1);
    // SAFETY: `pool` was just created on `raw`.
    let made = unsafe { raw.allocate_command_buffers(&alloc) }.check("vkAllocateCommandBuffers").and_then(|c| {
        // SAFETY: a valid device and create info.
        let fence = unsafe { raw.create_fence(&vk::FenceCreateInfo::default(), None) }.check("vkCreateFence")?;
        Ok((c[0], fence))
    });
    match made {
        Ok((cmd, fence)) => Ok(SubmitSlot { pool, cmd, fence }),
        Err(e) => {
            // SAFETY: the pool is unused; destroying it frees any buffer allocated from it.
            unsafe { raw.destroy_command_pool(pool, None) };
            Err(e)
        }
    }
}

fn destroy_submit_slot(raw: &ash::Device, s: &SubmitSlot) {
    // SAFETY: every use of the slot waited on its fence, so neither is in use.
    unsafe {
        raw.destroy_fence(s.fence, None);
        raw.destroy_command_pool(s.pool, None);
    }
}

impl Drop for DeviceInner {
    fn drop(&mut self) {
        // Wait for ashlar's own work only: a host's device may be busy with the host's.
        if let Ok(_q) = self.queue_lock.lock() {
            // SAFETY: the queue lock is held.
            let _ = unsafe { self.raw.queue_wait_idle(self.queue) };
        }
        if let Ok(s) = self.submit.lock() {
            destroy_submit_slot(&self.raw, &s);
        }
        // SAFETY: the allocator frees its memory blocks; it must go before the device, and is
        // never used again.
        unsafe { ManuallyDrop::drop(&mut self.allocator) };
        if self.owned {
            // SAFETY: every object made on the device holds a `Device`, so none is left.
            unsafe { self.raw.destroy_device(None) };
        }
    }
}
