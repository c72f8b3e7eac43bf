//! Every mapping from the model's enums onto Vulkan's, in one place (after wgpu-hal's
//! `conv.rs`): the seed's WebGL filter names, wrap modes and target formats.

use ash::vk;

use crate::gpu::SamplerInfo;
use crate::model::{MagFilter, MinFilter, SamplerDesc, Wrap};

/// `(minFilter, mipmapMode, level 0 only)`. In GL's names the first word is the filter within
/// a level and the second the filter between levels.
pub fn min_filter(f: MinFilter) -> (vk::Filter, vk::SamplerMipmapMode, bool) {
    use vk::{Filter as F, SamplerMipmapMode as M};
    match f {
        MinFilter::Nearest => (F::NEAREST, M::NEAREST, true),
        MinFilter::Linear => (F::LINEAR, M::NEAREST, true),
        MinFilter::NearestMipmapNearest => (F::NEAREST, M::NEAREST, false),
        MinFilter::LinearMipmapNearest => (F::LINEAR, M::NEAREST, false),
        MinFilter::NearestMipmapLinear => (F::NEAREST, M::LINEAR, false),
        MinFilter::LinearMipmapLinear => (F::LINEAR, M::LINEAR, false),
    }
}

/// `TEXTURE_MAG_FILTER`.
pub fn mag_filter(f: MagFilter) -> vk::Filter {
    match f {
        MagFilter::Nearest => vk::Filter::NEAREST,
        MagFilter::Linear => vk::Filter::LINEAR,
    }
}

/// `TEXTURE_WRAP_*`.
pub fn wrap(w: Wrap) -> vk::SamplerAddressMode {
    match w {
        Wrap::Repeat => vk::SamplerAddressMode::REPEAT,
        Wrap::Clamp => vk::SamplerAddressMode::CLAMP_TO_EDGE,
        Wrap::Mirror => vk::SamplerAddressMode::MIRRORED_REPEAT,
    }
}

/// Whether anisotropy may apply to `min`: only the filters that are LINEAR within a level and
/// read mips. Measured on lavapipe against an independent reference (`ashlar chart filters`),
/// any anisotropy above 1 makes all six min filters render one image, so a request for NEAREST
/// would silently become trilinear; point and level-0-only filters therefore keep anisotropy 1.
pub fn anisotropy_applies(min: MinFilter) -> bool {
    matches!(min, MinFilter::LinearMipmapNearest | MinFilter::LinearMipmapLinear)
}

/// A unit's sampler in Vulkan's terms. Anisotropy is dropped (with a warning) for filters it
/// would override (see [`anisotropy_applies`]).
pub fn sampler(desc: &SamplerDesc) -> SamplerInfo {
    let (min, mipmap, level0) = min_filter(desc.min);
    let anisotropy = if desc.anisotropy > 1.0 && !anisotropy_applies(desc.min) {
        log::warn!(
            "anisotropy {} ignored for min filter {}: it applies only to LINEAR_MIPMAP_NEAREST and LINEAR_MIPMAP_LINEAR",
            desc.anisotropy,
            desc.min.name()
        );
        1.0
    } else {
        desc.anisotropy
    };
    // Level 0 only: maxLod 0.25, not 0. Vulkan picks magnification when the clamped LOD is
    // <= 0, so maxLod = 0 would never minify and NEAREST/LINEAR would read as the mag filter.
    // 0.25 with mipmapMode NEAREST still selects level 0 (the spec's own recipe for GL's
    // non-mipmapped minification).
    let max_lod = if level0 { 0.25 } else { desc.max_lod.unwrap_or(vk::LOD_CLAMP_NONE) };
    SamplerInfo {
        mag: mag_filter(desc.mag),
        min,
        mipmap,
        address: desc.wrap.map(wrap),
        anisotropy,
        lod_bias: desc.lod_bias,
        min_lod: desc.min_lod,
        max_lod,
    }
}

/// The colour formats a render target may have.
pub const TARGET_FORMATS: [vk::Format; 5] = [
    vk::Format::R8G8B8A8_SRGB,
    vk::Format::R8G8B8A8_UNORM,
    vk::Format::B8G8R8A8_SRGB,
    vk::Format::B8G8R8A8_UNORM,
    vk::Format::R16G16B16A16_SFLOAT,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_vulkan_mapping() {
        use vk::{Filter as F, SamplerMipmapMode as M};
        assert_eq!(min_filter(MinFilter::Nearest), (F::NEAREST, M::NEAREST, true));
        assert_eq!(min_filter(MinFilter::Linear), (F::LINEAR, M::NEAREST, true));
        assert_eq!(min_filter(MinFilter::NearestMipmapNearest), (F::NEAREST, M::NEAREST, false));
        assert_eq!(min_filter(MinFilter::LinearMipmapNearest), (F::LINEAR, M::NEAREST, false));
        assert_eq!(min_filter(MinFilter::NearestMipmapLinear), (F::NEAREST, M::LINEAR, false));
        assert_eq!(min_filter(MinFilter::LinearMipmapLinear), (F::LINEAR, M::LINEAR, false));
        let s = sampler(&SamplerDesc { min: MinFilter::Linear, ..Default::default() });
        assert_eq!(s.max_lod, 0.25);
        assert_eq!(sampler(&SamplerDesc { min: MinFilter::Nearest, anisotropy: 16.0, ..Default::default() }).anisotropy, 1.0);
        assert_eq!(sampler(&SamplerDesc { min: MinFilter::NearestMipmapLinear, anisotropy: 8.0, ..Default::default() }).anisotropy, 1.0);
        assert_eq!(sampler(&SamplerDesc { min: MinFilter::LinearMipmapLinear, anisotropy: 8.0, ..Default::default() }).anisotropy, 8.0);
        let s = sampler(&SamplerDesc { wrap: [Wrap::Clamp, Wrap::Mirror, Wrap::Repeat], ..Default::default() });
        assert_eq!(s.address, [vk::SamplerAddressMode::CLAMP_TO_EDGE, vk::SamplerAddressMode::MIRRORED_REPEAT, vk::SamplerAddressMode::REPEAT]);
    }
}
