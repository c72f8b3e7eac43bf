//! Materials as the renderer shades them: Blinn-Phong values taken from MTL.

use crate::asset::mtl::MtlMaterial;

#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    pub ambient: [f32; 3],
    pub diffuse: [f32; 3],
    pub specular: [f32; 3],
    pub shininess: f32,
    pub dissolve: f32,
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
        }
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
        }
    }
}
