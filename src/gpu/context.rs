//! The entry point of the Vulkan layer: instance, chosen device and pipeline cache together.

use std::sync::Arc;

use super::adapter::{self, Adapter};
use super::error::GpuError;
use super::instance::Instance;
use super::pipeline::{cache_dir, PipelineCache};
use super::shader::ShaderCompiler;
use super::validation::ValidationStats;
use super::Device;

#[derive(Clone, Debug, Default)]
pub struct ContextOptions {
    /// Index or name substring; `None` falls back to `ASHLAR_DEVICE`, then the best device.
    pub device: Option<String>,
    /// `None` falls back to `ASHLAR_VALIDATION=1`.
    pub validation: Option<bool>,
    /// `None` falls back to `ASHLAR_SHADER_COMPILER`, then glslang.
    pub shader_compiler: Option<ShaderCompiler>,
}

fn env_flag(name: &str) -> bool {
    std::env::var(name).is_ok_and(|v| !v.is_empty() && v != "0")
}

pub struct Context {
    // Field order is drop order: the cache goes before the device it belongs to.
    pub pipeline_cache: PipelineCache,
    pub device: Device,
    pub shader_compiler: ShaderCompiler,
    pub validation: Arc<ValidationStats>,
}

impl Context {
    pub fn new(options: &ContextOptions) -> Result<Self, GpuError> {
        let validation = options.validation.unwrap_or_else(|| env_flag("ASHLAR_VALIDATION"));
        let instance = Instance::new(validation, env_flag("ASHLAR_REQUIRE_VALIDATION"))?;
        let adapters = adapter::enumerate(&instance)?;
        let selector = options.device.clone().or_else(|| std::env::var("ASHLAR_DEVICE").ok());
        let chosen = adapter::choose(&adapters, selector.as_deref())?;
        let shader_compiler = match options.shader_compiler {
            Some(c) => c,
            None => ShaderCompiler::from_env()?,
        };
        let stats = instance.stats.clone();
        let device = Device::new(instance, chosen)?;
        let pipeline_cache = PipelineCache::open(&device, cache_dir())?;
        Ok(Self { pipeline_cache, device, shader_compiler, validation: stats })
    }

    pub fn adapter(&self) -> &Adapter {
        &self.device.adapter
    }
}

/// Lists the devices without creating one (for `ashlar info`).
pub fn report(options: &ContextOptions) -> Result<String, GpuError> {
    let instance = Instance::new(false, false)?;
    let adapters = adapter::enumerate(&instance)?;
    let selector = options.device.clone().or_else(|| std::env::var("ASHLAR_DEVICE").ok());
    let chosen = adapter::choose(&adapters, selector.as_deref()).ok().map(|a| a.index);
    Ok(super::info::describe(&instance, &adapters, chosen))
}
