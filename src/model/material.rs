//! Materials as the renderer shades them: Blinn-Phong values taken from MTL.

use super::texture::{ColorSpace, Texture, TextureSource, TextureUnit};
use crate::asset::mtl::{MapKind, MtlMaterial};
use super::sampler::Wrap;

#[derive(Clone, Debug, PartialEq)]
/// A Blinn-Phong material with its texture units.
pub struct Material {
    /// The MTL `newmtl` name.
    pub name: String,
    /// `Ka`, linear RGB.
    pub ambient: [f32; 3],
    /// `Kd`, linear RGB.
    pub diffuse: [f32; 3],
    /// `Ks`, linear RGB.
    pub specular: [f32; 3],
    /// `Ns`, the specular exponent.
    pub shininess: f32,
    /// `d`, opacity (1 = opaque).
    pub dissolve: f32,
    /// Texture units 0..N, combined in order with the lit colour.
    pub units: Vec<TextureUnit>,
    /// Colour is Kd and the units alone, without lighting.
    pub unlit: bool,
}

impl Material {
    /// Neutral grey, for faces whose material is missing.
    pub fn grey() -> Self {
        Self {
            name: "(default grey)".into(),
            ambient: [0.6; 3],
            diffuse: [0.6; 3],
            specular: [0.0; 3],
            shininess: 1.0,
            dissolve: 1.0,
            units: Vec::new(),
            unlit: false,
        }
    }

    /// White and unlit-ready: what a built-in mesh gets, so its textures show as they are.
    pub fn white() -> Self {
        Self { name: "(white)".into(), ambient: [1.0; 3], diffuse: [1.0; 3], ..Self::grey() }
    }

    /// MTL values with the MTL spec's defaults for absent keys (Ka 0.2, Kd 0.8, Ks 1.0... are
    /// the spec's; we use Ks 0, which is what exporters mean by leaving it out).
    pub fn from_mtl(m: &MtlMaterial) -> Self {
        Self {
            name: m.name.clone(),
            ambient: m.ka.unwrap_or([0.2; 3]),
            diffuse: m.kd.unwrap_or([0.8; 3]),
            specular: m.ks.unwrap_or([0.0; 3]),
            shininess: m.ns.unwrap_or(1.0),
            dissolve: m.d.unwrap_or(1.0),
            units: Self::mtl_units(m),
            unlit: false,
        }
    }

    /// `map_Kd` becomes unit 0, with its `-s`/`-o` as the UV transform and `-clamp` as wrap.
    /// A missing file was already warned about; the unit is dropped and Kd shows.
    fn mtl_units(m: &MtlMaterial) -> Vec<TextureUnit> {
        let Some(map) = m.map(MapKind::Kd).filter(|t| t.path.is_file()) else { return Vec::new() };
        let mut unit = TextureUnit::new(Texture::new(TextureSource::File(map.path.clone())));
        if let Some(s) = map.options.s {
            unit.uv_scale = [s[0], s[1]];
        }
        if let Some(o) = map.options.o {
            unit.uv_offset = [o[0], o[1]];
        }
        if map.options.clamp == Some(true) {
            unit.sampler.wrap = [Wrap::Clamp; 3];
        }
        if map.options.colorspace.as_deref().is_some_and(|c| c.eq_ignore_ascii_case("linear")) {
            unit.texture.color_space = ColorSpace::Linear;
        }
        vec![unit]
    }
}
