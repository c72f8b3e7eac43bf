//! Layer 1: Vulkan plumbing that knows nothing of scenes: context and device choice, memory,
//! buffers, images of any shape with tracked layouts, mip chains, samplers, descriptors,
//! pipelines, one-shot submits, staging and readback.

mod adapter;
mod buffer;
pub(crate) mod compute;
mod context;
pub(crate) mod descriptors;
mod device;
mod error;
mod image;
pub(crate) mod info;
mod instance;
mod mips;
pub mod mips_cpu;
pub(crate) mod pipeline;
mod readback;
mod requirements;
mod sampler;
pub(crate) mod shader;
mod staging;
mod submit;
mod texture;
mod validation;
mod view;

pub use ash::vk;
pub use gpu_allocator::MemoryLocation;

pub use adapter::Adapter;
pub use buffer::Buffer;
pub(crate) use buffer::{record_buffer_barrier, BufferAccess};
pub use context::{Context, ContextOptions, HostVulkan};
pub use device::Device;
pub use error::GpuError;
pub use image::{full_mip_count, Access, Image, ImageDesc, ImageKind};
pub(crate) use image::transition as image_barrier;
pub use instance::Validation;
pub use mips::{can_blit, format_supports};
pub(crate) use mips::{record_blit_chain, record_chain_after};
pub use readback::Readback;
pub use requirements::{DeviceRequirements, Features};
pub use sampler::{SamplerCache, SamplerInfo};
pub use shader::ShaderCompiler;
pub use staging::{Pass, PendingUpload, Staging};
pub use texture::{MipPath, Texture, TextureDesc};
pub use validation::ValidationStats;
pub use view::View;

