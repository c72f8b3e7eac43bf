//! Bump maps: height fields that perturb the shading normal (the seed's "Bump Mapping vs
//! Normal Mapping"), by one of two methods:
//! - `normal_map`: the height field becomes a tangent-space normal map on the GPU when the
//!   scene is prepared (central differences in texel units, times `scale`), then shades as a
//!   normal map against MikkTSpace tangents;
//! - `derivatives`: per pixel, from screen-space derivatives of the height and the position
//!   (Mikkelsen 2010, "Bump Mapping Unparametrized Surfaces on the GPU"); no tangents needed,
//!   and `scale` is the world height of a stored 1.0.

use super::texture::{ColorSpace, Texture, TextureSource};

/// How a height field perturbs the normal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BumpMethod {
    /// Converted to a tangent-space normal map at load, on the GPU.
    NormalMap,
    /// Screen-space derivatives per pixel; needs no tangents.
    Derivatives,
    /// Parallax occlusion: the view ray marched through the field in `layers` steps (8 to
    /// 64), moving the UV to where it meets it; the polygon is the field's top and `scale`
    /// the world depth of a stored 0.
    ParallaxOcclusion {
        /// Steps of the march.
        layers: u32,
    },
}

/// The layers parallax occlusion marches by default.
pub const DEFAULT_LAYERS: u32 = 32;

impl std::str::FromStr for BumpMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "normal_map" => Ok(Self::NormalMap),
            "derivatives" => Ok(Self::Derivatives),
            "parallax_occlusion" => Ok(Self::ParallaxOcclusion { layers: DEFAULT_LAYERS }),
            _ => Err(format!("unknown bump `method` `{s}`; expected normal_map, derivatives or parallax_occlusion")),
        }
    }
}

/// A height field on a material: the red channel, read as linear data.
#[derive(Clone, Debug, PartialEq)]
pub struct BumpMap {
    /// The heights (red channel, 0..1 as stored).
    pub texture: Texture,
    /// `derivatives`: the world height of a stored 1.0; `normal_map`: the height difference
    /// per texel that a stored 1.0 means (MTL `-bm`).
    pub scale: f32,
    /// Which method.
    pub method: BumpMethod,
}

impl BumpMap {
    /// `source` as linear heights, flipped like a file, with `scale` and `method`.
    pub fn new(source: TextureSource, scale: f32, method: BumpMethod) -> Self {
        let procedural = matches!(source, TextureSource::HeightBumps { .. });
        let mut texture = Texture::new(source);
        texture.color_space = ColorSpace::Linear;
        texture.flip_y |= procedural;
        Self { texture, scale, method }
    }
}

pub use super::bump_grid::height_bumps;
