//! Errors of the Vulkan layer. Each says what failed and, where there is one, the fix.

use ash::vk;

#[derive(Debug, thiserror::Error)]
/// What went wrong in the Vulkan layer.
pub enum GpuError {
    #[error(
        "the Vulkan loader could not be opened ({0}); on Debian install it with \
         `apt-get install libvulkan1 mesa-vulkan-drivers`"
    )]
    /// `libvulkan` could not be loaded.
    LoaderMissing(String),
    #[error(
        "no Vulkan driver is installed ({0}); on Debian install one with \
         `apt-get install mesa-vulkan-drivers` (lavapipe, a CPU driver)"
    )]
    /// The loader found no driver (ICD).
    NoDriver(String),
    #[error("no usable Vulkan device: {0}")]
    /// No device has what ashlar needs, or the selector matched none.
    NoUsableDevice(String),
    /// A host's instance or device lacks what [`super::DeviceRequirements`] asks for.
    #[error("the host's Vulkan device cannot be used: {0}")]
    MissingRequirement(String),
    #[error("{call} failed: {result}")]
    /// A Vulkan call returned an error: which call, and its `VkResult`.
    Vk {
        /// The function's name.
        call: &'static str,
        /// What it returned.
        result: vk::Result,
    },
    #[error("GPU memory allocation failed: {0}")]
    /// gpu-allocator could not allocate.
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
    /// The chosen compiler has no SPIR-V of this shader (naga cannot read tessellation
    /// stages): a renderer can fall back to a technique that needs no such stage.
    #[error("shaders/{file} ({variant}) has no {compiler} build: {reason}")]
    NoShaderBuild {
        /// The shader's file in `shaders/`.
        file: &'static str,
        /// Its permutation.
        variant: &'static str,
        /// The compiler asked for.
        compiler: super::ShaderCompiler,
        /// Why that compiler has none (build.rs's `GLSLANG_ONLY`).
        reason: &'static str,
    },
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
