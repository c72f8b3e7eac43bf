//! Samplers: the seed's WebGL filter names mapped exactly onto Vulkan, and a cache so that
//! identical descriptions share one `VkSampler`.

use std::collections::HashMap;
use std::str::FromStr;
use std::sync::Mutex;

use ash::vk;

use super::error::{GpuError, VkCheck};
use super::Device;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum MagFilter {
    Nearest,
    #[default]
    Linear,
}

/// `TEXTURE_MIN_FILTER` values. The non-mipmapped two sample level 0 only (`maxLod = 0.25`,
/// see [`SamplerCache::get`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum MinFilter {
    Nearest,
    Linear,
    NearestMipmapNearest,
    LinearMipmapNearest,
    NearestMipmapLinear,
    #[default]
    LinearMipmapLinear,
}

pub const MIN_FILTERS: [MinFilter; 6] = [
    MinFilter::Nearest,
    MinFilter::Linear,
    MinFilter::NearestMipmapNearest,
    MinFilter::LinearMipmapNearest,
    MinFilter::NearestMipmapLinear,
    MinFilter::LinearMipmapLinear,
];

impl MinFilter {
    pub fn name(self) -> &'static str {
        match self {
            Self::Nearest => "NEAREST",
            Self::Linear => "LINEAR",
            Self::NearestMipmapNearest => "NEAREST_MIPMAP_NEAREST",
            Self::LinearMipmapNearest => "LINEAR_MIPMAP_NEAREST",
            Self::NearestMipmapLinear => "NEAREST_MIPMAP_LINEAR",
            Self::LinearMipmapLinear => "LINEAR_MIPMAP_LINEAR",
        }
    }

    /// (minFilter, mipmapMode, samples only level 0). In GL's names the first word is the
    /// filter within a level and the second the filter between levels.
    pub fn vk(self) -> (vk::Filter, vk::SamplerMipmapMode, bool) {
        use vk::{Filter as F, SamplerMipmapMode as M};
        match self {
            Self::Nearest => (F::NEAREST, M::NEAREST, true),
            Self::Linear => (F::LINEAR, M::NEAREST, true),
            Self::NearestMipmapNearest => (F::NEAREST, M::NEAREST, false),
            Self::LinearMipmapNearest => (F::LINEAR, M::NEAREST, false),
            Self::NearestMipmapLinear => (F::NEAREST, M::LINEAR, false),
            Self::LinearMipmapLinear => (F::LINEAR, M::LINEAR, false),
        }
    }

    pub fn uses_mips(self) -> bool {
        !self.vk().2
    }
}

fn norm(s: &str) -> String {
    s.trim().to_ascii_uppercase().replace('-', "_")
}

impl FromStr for MagFilter {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match norm(s).as_str() {
            "NEAREST" => Ok(Self::Nearest),
            "LINEAR" => Ok(Self::Linear),
            _ => Err(format!("unknown mag_filter `{s}`; expected NEAREST or LINEAR")),
        }
    }
}

impl FromStr for MinFilter {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let n = norm(s);
        MIN_FILTERS.into_iter().find(|f| f.name() == n).ok_or_else(|| {
            format!("unknown min_filter `{s}`; expected one of {}", MIN_FILTERS.map(|f| f.name()).join(", "))
        })
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Wrap {
    #[default]
    Repeat,
    Clamp,
    Mirror,
}

impl Wrap {
    fn vk(self) -> vk::SamplerAddressMode {
        match self {
            Self::Repeat => vk::SamplerAddressMode::REPEAT,
            Self::Clamp => vk::SamplerAddressMode::CLAMP_TO_EDGE,
            Self::Mirror => vk::SamplerAddressMode::MIRRORED_REPEAT,
        }
    }
}

impl FromStr for Wrap {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match norm(s).as_str() {
            "REPEAT" => Ok(Self::Repeat),
            "CLAMP" | "CLAMP_TO_EDGE" => Ok(Self::Clamp),
            "MIRROR" | "MIRRORED_REPEAT" => Ok(Self::Mirror),
            _ => Err(format!("unknown wrap `{s}`; expected repeat, clamp or mirror")),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SamplerDesc {
    pub mag: MagFilter,
    pub min: MinFilter,
    pub wrap: [Wrap; 2],
    /// 1 = off; clamped to the device's limit.
    pub anisotropy: f32,
    pub lod_bias: f32,
    pub min_lod: f32,
    /// `None`: every level.
    pub max_lod: Option<f32>,
}

impl Default for SamplerDesc {
    fn default() -> Self {
        Self {
            mag: MagFilter::Linear,
            min: MinFilter::LinearMipmapLinear,
            wrap: [Wrap::Repeat; 2],
            anisotropy: 1.0,
            lod_bias: 0.0,
            min_lod: 0.0,
            max_lod: None,
        }
    }
}

/// The hashable form: floats by their bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct Key {
    mag: MagFilter,
    min: MinFilter,
    wrap: [Wrap; 2],
    floats: [u32; 4],
}

pub struct SamplerCache {
    device: Device,
    samplers: Mutex<HashMap<Key, vk::Sampler>>,
}

impl SamplerCache {
    pub fn new(device: &Device) -> Self {
        Self { device: device.clone(), samplers: Mutex::new(HashMap::new()) }
    }

    /// The sampler for `desc`, created on first use.
    pub fn get(&self, desc: &SamplerDesc) -> Result<vk::Sampler, GpuError> {
        let limits = self.device.limits();
        let max_aniso = if self.device.adapter.anisotropy { limits.max_sampler_anisotropy } else { 1.0 };
        let aniso = desc.anisotropy.max(1.0);
        let clamped = aniso.min(max_aniso);
        let (min, mipmap, level0) = desc.min.vk();
        // Level 0 only: maxLod 0.25, not 0. Vulkan picks magnification when the clamped LOD is
        // <= 0, so maxLod = 0 would never minify and NEAREST/LINEAR would read as the mag
        // filter. 0.25 with mipmapMode NEAREST still selects level 0 (the spec's own recipe
        // for GL's non-mipmapped minification).
        let max_lod = if level0 { 0.25 } else { desc.max_lod.unwrap_or(vk::LOD_CLAMP_NONE) };
        let key = Key { mag: desc.mag, min: desc.min, wrap: desc.wrap, floats: [clamped, desc.lod_bias, desc.min_lod, max_lod].map(f32::to_bits) };
        let mut map = self.samplers.lock().map_err(|_| GpuError::Config("sampler cache lock poisoned".into()))?;
        if let Some(s) = map.get(&key) {
            return Ok(*s);
        }
        if clamped < aniso {
            log::info!("anisotropy {aniso} clamped to this device's limit of {max_aniso}");
        }
        let mag = match desc.mag {
            MagFilter::Nearest => vk::Filter::NEAREST,
            MagFilter::Linear => vk::Filter::LINEAR,
        };
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(mag)
            .min_filter(min)
            .mipmap_mode(mipmap)
            .address_mode_u(desc.wrap[0].vk())
            .address_mode_v(desc.wrap[1].vk())
            .address_mode_w(desc.wrap[0].vk())
            .anisotropy_enable(clamped > 1.0)
            .max_anisotropy(clamped)
            .mip_lod_bias(desc.lod_bias.clamp(-limits.max_sampler_lod_bias, limits.max_sampler_lod_bias))
            .min_lod(desc.min_lod)
            .max_lod(max_lod);
        let s = unsafe { self.device.raw.create_sampler(&info, None) }.check("vkCreateSampler")?;
        map.insert(key, s);
        Ok(s)
    }

    pub fn len(&self) -> usize {
        self.samplers.lock().map(|m| m.len()).unwrap_or(0)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Drop for SamplerCache {
    fn drop(&mut self) {
        if let Ok(map) = self.samplers.lock() {
            for s in map.values() {
                unsafe { self.device.raw.destroy_sampler(*s, None) };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_webgl_and_lower_case() {
        assert_eq!("LINEAR_MIPMAP_LINEAR".parse::<MinFilter>(), Ok(MinFilter::LinearMipmapLinear));
        assert_eq!("nearest_mipmap_linear".parse::<MinFilter>(), Ok(MinFilter::NearestMipmapLinear));
        assert_eq!("linear".parse::<MagFilter>(), Ok(MagFilter::Linear));
        assert!("TRILINEAR".parse::<MinFilter>().unwrap_err().contains("NEAREST_MIPMAP_NEAREST"));
        assert_eq!("clamp".parse::<Wrap>(), Ok(Wrap::Clamp));
    }

    #[test]
    fn exact_vulkan_mapping() {
        use vk::{Filter as F, SamplerMipmapMode as M};
        assert_eq!(MinFilter::Nearest.vk(), (F::NEAREST, M::NEAREST, true));
        assert_eq!(MinFilter::Linear.vk(), (F::LINEAR, M::NEAREST, true));
        assert_eq!(MinFilter::NearestMipmapNearest.vk(), (F::NEAREST, M::NEAREST, false));
        assert_eq!(MinFilter::LinearMipmapNearest.vk(), (F::LINEAR, M::NEAREST, false));
        assert_eq!(MinFilter::NearestMipmapLinear.vk(), (F::NEAREST, M::LINEAR, false));
        assert_eq!(MinFilter::LinearMipmapLinear.vk(), (F::LINEAR, M::LINEAR, false));
    }
}
