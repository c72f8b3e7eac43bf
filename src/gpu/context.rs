//! The entry point of the Vulkan layer: instance, chosen device and pipeline cache together,
//! made by ashlar ([`Context::new`]) or wrapped around a host's objects ([`Context::from_raw`]).
//!
//! Configuration comes only from [`ContextOptions`]; nothing here reads the environment.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use ash::vk;

use super::adapter::{self, Adapter};
use super::device::HostQueue;
use super::error::GpuError;
use super::instance::{Instance, Validation};
use super::pipeline::PipelineCache;
use super::requirements::Features;
use super::shader::ShaderCompiler;
use super::validation::ValidationStats;
use super::Device;

/// Everything a [`Context`] is configured by.
#[derive(Clone, Debug, Default)]
pub struct ContextOptions {
    /// Which device: an index into [`Context::list_devices`], or a case-insensitive name
    /// substring. `None`: the best usable one (discrete, integrated, virtual, then CPU).
    pub device: Option<String>,
    /// Whether to run under the validation layer.
    pub validation: Validation,
    /// Whose SPIR-V to load.
    pub shader_compiler: ShaderCompiler,
    /// A folder for the `VkPipelineCache` file (keyed by the device's pipeline-cache UUID),
    /// read at start and written on drop. `None`: the cache lives in memory only and no file
    /// is read or written.
    pub pipeline_cache: Option<PathBuf>,
}

/// A host's Vulkan objects for [`Context::from_raw`].
pub struct HostVulkan {
    /// The loader the host's instance came from.
    pub entry: ash::Entry,
    /// The host's instance.
    pub instance: ash::Instance,
    /// The `apiVersion` the instance was created with (1.3 or later).
    pub instance_api_version: u32,
    /// Whether `VK_EXT_debug_utils` is enabled on the instance, so ashlar may name objects.
    pub debug_utils: bool,
    /// The physical device the host's device was created on.
    pub physical_device: vk::PhysicalDevice,
    /// The host's device.
    pub device: ash::Device,
    /// The features the host enabled at `vkCreateDevice` (see [`super::DeviceRequirements`]).
    pub enabled: Features,
    /// The queue family ashlar may submit to: it must support graphics.
    pub queue_family: u32,
    /// The queue within that family.
    pub queue_index: u32,
    /// A lock the host holds around its own submits to that queue, or `None` if ashlar's is
    /// the only user (get ashlar's with [`Device::queue_lock`]).
    pub queue_lock: Option<Arc<Mutex<()>>>,
}

/// A device ready to render with: instance, device, pipeline cache and compiler choice.
pub struct Context {
    // Field order is drop order: the cache goes before the device it belongs to.
    pub(crate) pipeline_cache: PipelineCache,
    pub(crate) device: Device,
    pub(crate) shader_compiler: ShaderCompiler,
    pub(crate) validation: Arc<ValidationStats>,
}

impl Context {
    /// Creates an instance and a device as `options` say.
    pub fn new(options: &ContextOptions) -> Result<Self, GpuError> {
        let instance = Instance::new(options.validation)?;
        let adapters = adapter::enumerate(&instance)?;
        let chosen = adapter::choose(&adapters, options.device.as_deref())?;
        let stats = instance.stats.clone();
        let device = Device::new(instance, chosen)?;
        let pipeline_cache = PipelineCache::open(&device, options.pipeline_cache.clone())?;
        device.set_name(pipeline_cache.raw, "ashlar pipeline cache");
        Ok(Self { pipeline_cache, device, shader_compiler: options.shader_compiler, validation: stats })
    }

    /// Wraps a host's instance, device and queue. ashlar checks the device against
    /// [`super::DeviceRequirements`] and fails with [`GpuError::MissingRequirement`] naming what
    /// is missing. Of `options`, only `shader_compiler` and `pipeline_cache` apply: device
    /// choice and validation are the host's. Nothing the host made is destroyed on drop.
    ///
    /// # Safety
    /// - every handle in `host` is valid, and `device` was created from `instance` on
    ///   `physical_device` with at least `host.enabled` and a queue `queue_index` of
    ///   `queue_family`;
    /// - the instance and device outlive the returned context and everything made from it;
    /// - whoever else submits to that queue holds `queue_lock` (or the one returned by
    ///   [`Device::queue_lock`]) while doing so.
    pub unsafe fn from_raw(host: HostVulkan, options: &ContextOptions) -> Result<Self, GpuError> {
        let HostVulkan { entry, instance, instance_api_version, debug_utils, physical_device, device, enabled, queue_family, queue_index, queue_lock } = host;
        // SAFETY: the caller guarantees the instance and its version.
        let instance = unsafe { Instance::from_raw(entry, instance, instance_api_version, debug_utils) };
        if instance_api_version < vk::API_VERSION_1_3 {
            return Err(GpuError::MissingRequirement(format!(
                "instance API version {} (needs 1.3)",
                super::instance::version_string(instance_api_version)
            )));
        }
        // SAFETY: the caller guarantees `physical_device` is of this instance (1.3, checked).
        let adapter = unsafe { adapter::describe(&instance.raw, physical_device, 0) };
        let stats = instance.stats.clone();
        let queue = HostQueue { family: queue_family, index: queue_index, lock: queue_lock };
        // SAFETY: forwarded from the caller's guarantees.
        let device = unsafe { Device::from_raw(instance, adapter, device, queue, enabled) }?;
        let pipeline_cache = PipelineCache::open(&device, options.pipeline_cache.clone())?;
        device.set_name(pipeline_cache.raw, "ashlar pipeline cache");
        Ok(Self { pipeline_cache, device, shader_compiler: options.shader_compiler, validation: stats })
    }

    /// The device.
    pub fn device(&self) -> &Device {
        &self.device
    }

    /// The physical device in use.
    pub fn adapter(&self) -> &Adapter {
        &self.device.adapter
    }

    /// Whose SPIR-V pipelines are made from.
    pub fn shader_compiler(&self) -> ShaderCompiler {
        self.shader_compiler
    }

    /// Validation messages counted since the instance was made (always zero for a host's
    /// instance: the host owns its messenger). Keep the `Arc` past the context's drop to see
    /// what the layer reports while destroying.
    pub fn validation(&self) -> &Arc<ValidationStats> {
        &self.validation
    }

    /// Bytes the pipeline cache started with (non-zero: a warm start).
    pub fn pipeline_cache_loaded_bytes(&self) -> usize {
        self.pipeline_cache.loaded_bytes
    }

    /// Lists the devices without creating one (for `ashlar info`), marking the one `device`
    /// would choose.
    pub fn list_devices(device: Option<&str>) -> Result<String, GpuError> {
        let instance = Instance::new(Validation::Off)?;
        let adapters = adapter::enumerate(&instance)?;
        let chosen = adapter::choose(&adapters, device).ok().map(|a| a.index);
        Ok(super::info::describe(&instance, &adapters, chosen))
    }
}
