//! MTL's other maps put to use: `map_Ka`, `map_Ks`, `map_Ns`, `map_Ke` and `map_d` become
//! texture units like `map_Kd`'s, each with the material value it scales (its role), so a
//! scene binds exactly the maps its materials have and no shader permutation exists per map.
//! `map_d` also decides how the material is drawn: cut out (alpha below 0.5 discarded) or
//! blended after the opaque objects.

use super::sampler::Wrap;
use super::texture::{ColorSpace, Texture, TextureSource, TextureUnit};
pub use super::unit_role::{Channel, UnitRole};
use crate::asset::image::{TexelImage, Texels};
use crate::asset::mtl::{MapKind, MtlMaterial, TextureMap};

/// How a material's coverage is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub enum AlphaMode {
    /// Alpha is written but nothing is discarded or blended.
    #[default]
    Opaque,
    /// Fragments with alpha below 0.5 are discarded; depth is written as for opaque.
    Cutout,
    /// Drawn after the opaque objects, back to front, blended over them, without depth writes.
    Blend,
}

impl std::str::FromStr for AlphaMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "opaque" => Ok(Self::Opaque),
            "cutout" => Ok(Self::Cutout),
            "blend" => Ok(Self::Blend),
            _ => Err(format!("unknown alpha mode `{s}`; expected opaque, cutout or blend")),
        }
    }
}

/// The units for `map_Ka`, `map_Ks`, `map_Ns`, `map_Ke` and `map_d`, after `map_Kd`'s.
/// Missing files were already warned about by the MTL loader and are dropped.
pub fn mtl_units(m: &MtlMaterial) -> Vec<TextureUnit> {
    let roles = [
        (MapKind::Ka, UnitRole::Ambient),
        (MapKind::Ks, UnitRole::Specular),
        (MapKind::Ns, UnitRole::Shininess),
        (MapKind::Ke, UnitRole::Emission),
        (MapKind::D, UnitRole::Alpha),
    ];
    roles.into_iter().filter_map(|(kind, role)| m.map(kind).filter(|t| t.path.is_file()).map(|t| unit(t, role))).collect()
}

/// A unit for `map` with its `-s`, `-o`, `-clamp`, `-imfchan` and `-colorspace`.
pub fn unit(map: &TextureMap, role: UnitRole) -> TextureUnit {
    let mut unit = TextureUnit::new(Texture::new(TextureSource::File(map.path.clone())));
    unit.role = role;
    if let Some(s) = map.options.s {
        unit.uv_scale = [s[0], s[1]];
    }
    if let Some(o) = map.options.o {
        unit.uv_offset = [o[0], o[1]];
    }
    if map.options.clamp == Some(true) {
        unit.sampler.wrap = [Wrap::Clamp; 3];
    }
    if !role.is_color() {
        unit.texture.color_space = ColorSpace::Linear;
    }
    match map.options.colorspace.as_deref() {
        Some(c) if c.eq_ignore_ascii_case("linear") => unit.texture.color_space = ColorSpace::Linear,
        Some(c) if c.eq_ignore_ascii_case("srgb") => unit.texture.color_space = ColorSpace::Srgb,
        _ => {}
    }
    unit.channel = map.options.imfchan.as_deref().and_then(Channel::from_imfchan);
    unit
}

/// The channel a scalar map reads when `-imfchan` did not say: alpha when the image has any
/// alpha below 255 (a cut-out painted into an RGBA file), luminance otherwise (a grey mask).
pub fn default_channel(image: &TexelImage) -> Channel {
    let translucent = match &image.texels {
        Texels::Rgba8(t) => t.chunks_exact(4).any(|p| p[3] < 255),
        Texels::Rgba32F(t) => t.chunks_exact(4).any(|p| p[3] < 1.0),
    };
    if translucent { Channel::A } else { Channel::Luminance }
}

/// Cut-out or blend for a `map_d` image read through `channel`: a mask whose texels are
/// nearly all near 0 or 1 (foliage, fences) is a cut-out, which needs no sorting and keeps
/// depth writes; one where more than 10% of texels lie between 0.1 and 0.9 is meant to be
/// seen through (glass, smoke) and is blended.
pub fn classify(image: &TexelImage, channel: Channel) -> AlphaMode {
    let value = |p: [f32; 4]| match channel {
        Channel::R => p[0],
        Channel::G => p[1],
        Channel::B => p[2],
        Channel::A => p[3],
        Channel::Luminance => 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2],
    };
    let (mut soft, mut total) = (0usize, 0usize);
    let mut count = |p: [f32; 4]| {
        let v = value(p);
        total += 1;
        soft += (v > 0.1 && v < 0.9) as usize;
    };
    match &image.texels {
        Texels::Rgba8(t) => t.chunks_exact(4).for_each(|p| count([0, 1, 2, 3].map(|i| p[i] as f32 / 255.0))),
        Texels::Rgba32F(t) => t.chunks_exact(4).for_each(|p| count([p[0], p[1], p[2], p[3]])),
    }
    if soft * 10 > total { AlphaMode::Blend } else { AlphaMode::Cutout }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grey(values: &[u8]) -> TexelImage {
        TexelImage { width: values.len() as u32, height: 1, texels: Texels::Rgba8(values.iter().flat_map(|&v| [v, v, v, 255]).collect()) }
    }

    #[test]
    fn hard_masks_cut_out_and_soft_ones_blend() {
        let hard = grey(&[0, 255, 255, 0, 3, 250, 0, 255, 255, 255]);
        assert_eq!(default_channel(&hard), Channel::Luminance);
        assert_eq!(classify(&hard, Channel::Luminance), AlphaMode::Cutout);
        let soft = grey(&[0, 128, 255, 64, 255, 255, 0, 0, 0, 0]);
        assert_eq!(classify(&soft, Channel::Luminance), AlphaMode::Blend);
        let rgba = TexelImage { width: 2, height: 1, texels: Texels::Rgba8(vec![255, 0, 0, 0, 255, 0, 0, 255]) };
        assert_eq!(default_channel(&rgba), Channel::A);
        assert_eq!(classify(&rgba, Channel::A), AlphaMode::Cutout);
        assert_eq!(classify(&rgba, Channel::R), AlphaMode::Cutout);
    }
}
