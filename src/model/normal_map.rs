//! Normal maps as the renderer applies them (the seed's "Normal Mapping"): a linear (UNORM)
//! texture of encoded normals (n + 1) / 2, in tangent space (the frame of T, B, N from
//! [`super::tangents`]) or object space, with the green axis of either convention, and the
//! procedural map of a grid of hemispherical bumps whose exact normals tests compare with.

use super::tangents::TangentMethod;
use super::texture::{ColorSpace, Texture, TextureSource};

/// Which frame a normal map's texels are in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalSpace {
    /// x along T (+u), y along B (+v), z along the surface normal.
    Tangent,
    /// The mesh's own coordinates, transformed by the normal matrix.
    Object,
}

impl std::str::FromStr for NormalSpace {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "tangent" => Ok(Self::Tangent),
            "object" => Ok(Self::Object),
            _ => Err(format!("unknown normal-map space `{s}`; expected tangent or object")),
        }
    }
}

/// A normal map on a material.
#[derive(Clone, Debug, PartialEq)]
pub struct NormalMap {
    /// The texels; always read as linear data.
    pub texture: Texture,
    /// +1 when green points along +v (OpenGL, Blender, glTF), −1 when along −v (DirectX).
    pub green: f32,
    /// Scales the perturbation: x and y of the decoded normal, before renormalising.
    pub strength: f32,
    /// The tangent frame the map was baked against.
    pub tangents: TangentMethod,
    /// Tangent or object space.
    pub space: NormalSpace,
}

impl NormalMap {
    /// `source` as a tangent-space, +y, full-strength map against MikkTSpace tangents (what
    /// bakers write and glTF specifies).
    pub fn new(source: TextureSource) -> Self {
        let bumps = matches!(source, TextureSource::NormalBumps { .. });
        let mut texture = Texture::new(source);
        texture.color_space = ColorSpace::Linear;
        // The procedural map is laid out like a file (top row v = 1), so it flips like one.
        texture.flip_y |= bumps;
        Self { texture, green: 1.0, strength: 1.0, tangents: TangentMethod::MikkTSpace, space: NormalSpace::Tangent }
    }
}

pub use super::bump_grid::{bump_height, bump_map, bump_normal};
