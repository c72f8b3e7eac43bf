//! Layer 1: Vulkan plumbing that knows nothing of scenes.

pub mod adapter;
pub mod buffer;
pub mod context;
pub mod descriptors;
pub mod device;
pub mod error;
pub mod image;
pub mod info;
pub mod instance;
pub mod mips;
pub mod mips_cpu;
pub mod pipeline;
pub mod readback;
pub mod requirements;
pub mod sampler;
pub mod shader;
pub mod staging;
pub mod submit;
pub mod texture;
pub mod validation;

pub use ash::vk;
pub use gpu_allocator::MemoryLocation;
pub use context::{Context, ContextOptions, HostVulkan};
pub use image::{Access, Image, ImageDesc, ImageKind};
pub use instance::Validation;
pub use requirements::{DeviceRequirements, Features};
pub use device::Device;
pub use error::GpuError;
pub use shader::ShaderCompiler;
pub use validation::ValidationStats;
