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
    /// A lock ashlar shares between threads was poisoned: a thread panicked holding it.
    #[error("the {lock} lock is poisoned: a thread panicked while holding it")]
    Poisoned {
        /// Which lock.
        lock: &'static str,
    },
    /// Host access to memory that is not host-visible (or not mapped).
    #[error("{what} is not host-visible")]
    NotHostVisible {
        /// The buffer.
        what: &'static str,
    },
    /// A write past the end of a buffer.
    #[error("write of {len} bytes at {offset} past a {size}-byte buffer")]
    OutOfBounds {
        /// Where the write starts.
        offset: u64,
        /// Its length.
        len: u64,
        /// The buffer's size.
        size: u64,
    },
    /// A texture format the texture path has no encoding for.
    #[error("texture format {0:?} is not supported")]
    UnsupportedFormat(vk::Format),
    /// An image description Vulkan would refuse (zero or absurd extent, layers, levels).
    #[error("{name}: {problem}")]
    InvalidImage {
        /// The image's debug name.
        name: String,
        /// What is wrong with it.
        problem: String,
    },
    /// Mip levels given for a texture: neither one nor the full chain.
    #[error("{name}: {given} levels given; expected 1 or all {full} for {}x{}x{}", extent[0], extent[1], extent[2])]
    LevelCount {
        /// The texture's debug name.
        name: String,
        /// Levels given.
        given: u32,
        /// The full chain's length.
        full: u32,
        /// Width, height and depth (or layers).
        extent: [u32; 3],
    },
    /// A texture level whose bytes do not match its extent and format.
    #[error("{name}: level {level} has {bytes} bytes, expected {expected}")]
    LevelBytes {
        /// The texture's debug name.
        name: String,
        /// The level.
        level: u32,
        /// Bytes given.
        bytes: usize,
        /// Bytes its extent and format need.
        expected: usize,
    },
    /// A readback of a level or layer the image does not have.
    #[error("readback of level {level} layer {layer} from an image of {levels} levels and {layers} layers")]
    NoSubresource {
        /// The level asked for.
        level: u32,
        /// The layer asked for.
        layer: u32,
        /// The image's levels.
        levels: u32,
        /// The image's layers.
        layers: u32,
    },
    /// `Validation::Required`, and the Khronos layer is not installed.
    #[error("validation was required but VK_LAYER_KHRONOS_validation is not installed; on Debian: `apt-get install vulkan-validationlayers`")]
    ValidationMissing,
    /// The shaders' push-constant block is larger than the device allows.
    #[error("push constants of {size} bytes exceed the device's {max}")]
    PushConstantsTooLarge {
        /// The block's size in bytes.
        size: u32,
        /// `maxPushConstantsSize`.
        max: u32,
    },
    /// No embedded shader has this file and variant name.
    #[error("no embedded shader {file} (variant {variant})")]
    NoSuchShader {
        /// The file asked for.
        file: String,
        /// The variant asked for.
        variant: String,
    },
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
