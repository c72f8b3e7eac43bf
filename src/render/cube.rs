//! What every cube image shares: its two formats and the sampler it is read through, used by the
//! environment's upload and conversion, the glossy and irradiance passes, and the readback.

use ash::vk;

use crate::gpu::{GpuError, SamplerCache, SamplerInfo};

/// The cube format of HDR sources and of every converted equirectangular image.
pub const HDR_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// The cube format of 8-bit faces and crosses.
pub const LDR_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;

/// The trilinear sampler every cube is read through (the skybox, meshes, and the passes that
/// prefilter it). Cube maps are filtered seamlessly across faces; the address mode is moot.
pub fn cube_sampler(samplers: &SamplerCache) -> Result<vk::Sampler, GpuError> {
    samplers.get(&SamplerInfo { address: [vk::SamplerAddressMode::CLAMP_TO_EDGE; 3], ..SamplerInfo::default() }, "ashlar environment sampler")
}
