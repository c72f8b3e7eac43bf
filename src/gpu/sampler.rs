//! Samplers in Vulkan's own terms, and a cache so that identical descriptions share one
//! `VkSampler`. Which filter a scene's WebGL name means is decided above this layer
//! (`render/conv.rs`).

use std::collections::HashMap;
use std::sync::Mutex;

use ash::vk;

use super::error::{GpuError, VkCheck};
use super::Device;

/// A sampler, field for field as `VkSamplerCreateInfo` takes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SamplerInfo {
    /// The magnification filter.
    pub mag: vk::Filter,
    /// The minification filter within a level.
    pub min: vk::Filter,
    /// The filter between levels.
    pub mipmap: vk::SamplerMipmapMode,
    /// Addressing along u, v and w.
    pub address: [vk::SamplerAddressMode; 3],
    /// 1 = off; clamped to the device's limit, and off where the device has no anisotropy.
    pub anisotropy: f32,
    /// Added to the computed LOD; clamped to the device's limit.
    pub lod_bias: f32,
    /// The lowest LOD used.
    pub min_lod: f32,
    /// The highest LOD used (`vk::LOD_CLAMP_NONE`: every level).
    pub max_lod: f32,
}

impl Default for SamplerInfo {
    fn default() -> Self {
        Self {
            mag: vk::Filter::LINEAR,
            min: vk::Filter::LINEAR,
            mipmap: vk::SamplerMipmapMode::LINEAR,
            address: [vk::SamplerAddressMode::REPEAT; 3],
            anisotropy: 1.0,
            lod_bias: 0.0,
            min_lod: 0.0,
            max_lod: vk::LOD_CLAMP_NONE,
        }
    }
}

/// The hashable form: enums by their values, floats by their bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct Key([i32; 6], [u32; 4]);

impl Key {
    fn of(i: &SamplerInfo) -> Self {
        let a = i.address.map(|m| m.as_raw());
        Key([i.mag.as_raw(), i.min.as_raw(), i.mipmap.as_raw(), a[0], a[1], a[2]], [i.anisotropy, i.lod_bias, i.min_lod, i.max_lod].map(f32::to_bits))
    }
}

/// Samplers by description, each created once and destroyed with the cache.
pub struct SamplerCache {
    device: Device,
    samplers: Mutex<HashMap<Key, vk::Sampler>>,
}

impl SamplerCache {
    /// An empty cache.
    pub fn new(device: &Device) -> Self {
        Self { device: device.clone(), samplers: Mutex::new(HashMap::new()) }
    }

    /// The sampler for `info`, created on first use; `name` labels it for debuggers.
    pub fn get(&self, info: &SamplerInfo, name: &str) -> Result<vk::Sampler, GpuError> {
        let limits = self.device.limits();
        let max_aniso = if self.device.enabled.sampler_anisotropy { limits.max_sampler_anisotropy } else { 1.0 };
        let aniso = info.anisotropy.max(1.0);
        let clamped = SamplerInfo {
            anisotropy: aniso.min(max_aniso),
            lod_bias: info.lod_bias.clamp(-limits.max_sampler_lod_bias, limits.max_sampler_lod_bias),
            ..*info
        };
        let key = Key::of(&clamped);
        let mut map = self.samplers.lock().map_err(|_| GpuError::Poisoned { lock: "sampler cache" })?;
        if let Some(s) = map.get(&key) {
            return Ok(*s);
        }
        if clamped.anisotropy < aniso {
            log::info!("anisotropy {aniso} clamped to this device's limit of {max_aniso}");
        }
        let create = vk::SamplerCreateInfo::default()
            .mag_filter(clamped.mag)
            .min_filter(clamped.min)
            .mipmap_mode(clamped.mipmap)
            .address_mode_u(clamped.address[0])
            .address_mode_v(clamped.address[1])
            .address_mode_w(clamped.address[2])
            .anisotropy_enable(clamped.anisotropy > 1.0)
            .max_anisotropy(clamped.anisotropy)
            .mip_lod_bias(clamped.lod_bias)
            .min_lod(clamped.min_lod)
            .max_lod(clamped.max_lod);
        // SAFETY: a valid device; anisotropy is enabled only when the feature is.
        let s = unsafe { self.device.raw.create_sampler(&create, None) }.check("vkCreateSampler")?;
        self.device.set_name(s, name);
        map.insert(key, s);
        Ok(s)
    }

    /// How many distinct samplers were made.
    pub fn len(&self) -> usize {
        self.samplers.lock().map(|m| m.len()).unwrap_or(0)
    }

    /// Whether none was made.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Drop for SamplerCache {
    fn drop(&mut self) {
        if let Ok(map) = self.samplers.lock() {
            for s in map.values() {
                // SAFETY: ashlar created the sampler; every submit using it was waited for.
                unsafe { self.device.raw.destroy_sampler(*s, None) };
            }
        }
    }
}
