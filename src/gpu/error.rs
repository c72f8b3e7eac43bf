//! Errors of the Vulkan layer. Each says what failed and, where there is one, the fix.

use ash::vk;

#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error(
        "the Vulkan loader could not be opened ({0}); on Debian install it with \
         `apt-get install libvulkan1 mesa-vulkan-drivers`"
    )]
    LoaderMissing(String),
    #[error(
        "no Vulkan driver is installed ({0}); on Debian install one with \
         `apt-get install mesa-vulkan-drivers` (lavapipe, a CPU driver)"
    )]
    NoDriver(String),
    #[error("no usable Vulkan device: {0}")]
    NoUsableDevice(String),
    /// A host's instance or device lacks what [`super::DeviceRequirements`] asks for.
    #[error("the host's Vulkan device cannot be used: {0}")]
    MissingRequirement(String),
    #[error("{call} failed: {result}")]
    Vk { call: &'static str, result: vk::Result },
    #[error("GPU memory allocation failed: {0}")]
    Alloc(#[from] gpu_allocator::AllocationError),
    /// The SPIR-V interface (as naga reflected it) and the Rust side disagree.
    #[error("shader interface mismatch: {0}")]
    Interface(String),
    /// Something the caller asked for that this device cannot do (a size, a sample count).
    #[error("{0}")]
    Unsupported(String),
    /// A configuration or internal-state problem.
    #[error("{0}")]
    Config(String),
}

impl GpuError {
    /// True when the failure is "there is no Vulkan to use here" rather than a bug or bad input.
    pub fn is_no_device(&self) -> bool {
        matches!(self, Self::LoaderMissing(_) | Self::NoDriver(_) | Self::NoUsableDevice(_))
    }
}

/// Names the Vulkan call in a failed `VkResult`.
pub trait VkCheck<T> {
    fn check(self, call: &'static str) -> Result<T, GpuError>;
}

impl<T> VkCheck<T> for Result<T, vk::Result> {
    fn check(self, call: &'static str) -> Result<T, GpuError> {
        self.map_err(|result| GpuError::Vk { call, result })
    }
}
