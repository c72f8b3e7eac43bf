//! Samplers as a scene describes them, in the seed's WebGL terms: `TEXTURE_MAG_FILTER`,
//! `TEXTURE_MIN_FILTER` with its six names, wrap modes, anisotropy and LOD controls.
//! `render/conv.rs` maps them onto Vulkan.

use std::str::FromStr;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
/// `TEXTURE_MAG_FILTER` values.
pub enum MagFilter {
    /// The nearest texel (point sampling).
    Nearest,
    #[default]
    /// The weighted average of the four nearest texels.
    Linear,
}

/// `TEXTURE_MIN_FILTER` values. The non-mipmapped two sample level 0 only.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum MinFilter {
    /// `NEAREST`: the nearest texel of level 0.
    Nearest,
    /// `LINEAR`: bilinear within level 0.
    Linear,
    /// `NEAREST_MIPMAP_NEAREST`: the nearest texel of the nearest level.
    NearestMipmapNearest,
    /// `LINEAR_MIPMAP_NEAREST`: bilinear within the nearest level.
    LinearMipmapNearest,
    /// `NEAREST_MIPMAP_LINEAR`: the nearest texel of the two nearest levels, blended.
    NearestMipmapLinear,
    /// `LINEAR_MIPMAP_LINEAR`: trilinear, bilinear in the two nearest levels, blended.
    #[default]
    LinearMipmapLinear,
}

/// Every min filter, in the seed's order.
pub const MIN_FILTERS: [MinFilter; 6] = [
    MinFilter::Nearest,
    MinFilter::Linear,
    MinFilter::NearestMipmapNearest,
    MinFilter::LinearMipmapNearest,
    MinFilter::NearestMipmapLinear,
    MinFilter::LinearMipmapLinear,
];

impl MinFilter {
    /// The exact upper-case WebGL name.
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

    /// Whether the filter reads mip levels beyond 0 (the `_MIPMAP_` ones).
    pub fn uses_mips(self) -> bool {
        !matches!(self, Self::Nearest | Self::Linear)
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
/// `TEXTURE_WRAP_*` values.
pub enum Wrap {
    #[default]
    /// `REPEAT`: the texture tiles.
    Repeat,
    /// `CLAMP_TO_EDGE`: the edge texels extend.
    Clamp,
    /// `MIRRORED_REPEAT`: the texture tiles, every other copy mirrored.
    Mirror,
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

/// How one texture unit samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SamplerDesc {
    /// The magnification filter.
    pub mag: MagFilter,
    /// The minification filter.
    pub min: MinFilter,
    /// Wrap along u, v and w (w matters for 3D and cube textures only).
    pub wrap: [Wrap; 3],
    /// 1 = off; clamped to the device's limit.
    pub anisotropy: f32,
    /// Added to the computed LOD; clamped to the device's limit.
    pub lod_bias: f32,
    /// The lowest LOD sampled.
    pub min_lod: f32,
    /// `None`: every level.
    pub max_lod: Option<f32>,
}

impl Default for SamplerDesc {
    fn default() -> Self {
        Self {
            mag: MagFilter::Linear,
            min: MinFilter::LinearMipmapLinear,
            wrap: [Wrap::Repeat; 3],
            anisotropy: 1.0,
            lod_bias: 0.0,
            min_lod: 0.0,
            max_lod: None,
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
        assert!(MinFilter::NearestMipmapNearest.uses_mips() && !MinFilter::Linear.uses_mips());
    }
}
