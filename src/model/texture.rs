//! Textures as a scene describes them: where the texels come from, how they are sampled, and
//! how each texture unit combines with the colour so far.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::asset::image::{self, TexelImage, Texels};
use crate::asset::AssetError;
use super::unit_role::{Channel, UnitRole};
use super::sampler::SamplerDesc;

/// Where a texture's texels come from.
#[derive(Clone, Debug)]
pub enum TextureSource {
    /// An image file, to be decoded (see [`crate::Scene::decode_textures`]).
    File(PathBuf),
    /// An image file decoded by `asset::image` when the scene was loaded.
    Image {
        /// The file it came from (for names and messages).
        path: PathBuf,
        /// Its texels, rows from the top, not yet flipped.
        image: Arc<TexelImage>,
    },
    /// The seed's procedural checkerboard: `size`² texels of `rows`×`cols` patches, 0 and 255.
    Checkerboard {
        /// Texels per side.
        size: u32,
        /// Patches down.
        rows: u32,
        /// Patches across.
        cols: u32,
    },
    /// One texel of this RGBA colour: linear light for a colour (sRGB) texture, which stores
    /// it sRGB-encoded; for a data (linear) texture, the stored values themselves.
    Solid([f32; 4]),
    /// The normal map of a grid of `cells`² hemispherical bumps, `size`² texels, each the exact
    /// normal at its centre (see [`super::bump_grid::bump_map`]); rows from the top like a file.
    NormalBumps {
        /// Texels per side.
        size: u32,
        /// Bumps per side.
        cells: u32,
    },
    /// The heights of the same bump grid (see [`super::bump_grid::height_bumps`]).
    HeightBumps {
        /// Texels per side.
        size: u32,
        /// Bumps per side.
        cells: u32,
    },
    /// The fractal noise over one period in each axis, `size` texels a side (`size` × 1 for
    /// 1D noise), so that it tiles: texel (i, j) is N(i·n/size, j·n/size). Made on the GPU at
    /// upload; its texels are the values themselves (linear) in either colour space.
    Noise {
        /// The noise, 1D or 2D.
        noise: super::noise::Noise,
        /// Texels per side.
        size: u32,
    },
    /// Raw RGBA8 texels, rows from v = 0 (the seed's `Uint8Array`).
    Texels {
        /// Texels across.
        width: u32,
        /// Texels down.
        height: u32,
        /// Four bytes a texel.
        rgba: Vec<u8>,
    },
}

/// How texel values are read: the material role decides, an override is allowed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ColorSpace {
    /// Colour maps: `R8G8B8A8_SRGB`, filtered in linear light.
    #[default]
    Srgb,
    /// Data maps (normals, heights): `R8G8B8A8_UNORM`.
    Linear,
}

/// How a unit's sample joins the colour so far.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Combine {
    /// The seed's `color * texture(Tex0, uv) * texture(Tex1, uv)`.
    #[default]
    Modulate,
    /// The texture over the colour by its alpha.
    Decal,
    /// The texture added to the colour.
    Add,
}

impl std::str::FromStr for Combine {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "modulate" => Ok(Self::Modulate),
            "decal" => Ok(Self::Decal),
            "add" => Ok(Self::Add),
            _ => Err(format!("unknown combine `{s}`; expected modulate, decal or add")),
        }
    }
}

/// A texture: its source, optional explicit mip levels, orientation and colour space.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Level 0.
    pub source: TextureSource,
    /// Further mip levels, each its own image (the seed's `level` parameter); empty: generated.
    pub levels: Vec<TextureSource>,
    /// Mirror rows on upload (`UNPACK_FLIP_Y_WEBGL`). Image files default to true, so OBJ
    /// texture coordinates (origin bottom-left) show them the right way up.
    pub flip_y: bool,
    /// sRGB for colour maps, linear for data maps.
    pub color_space: ColorSpace,
}

impl Texture {
    /// A texture from `source`, flipped if it is a file, sRGB, with generated mips.
    pub fn new(source: TextureSource) -> Self {
        let flip_y = matches!(source, TextureSource::File(_) | TextureSource::Image { .. });
        Self { source, levels: Vec::new(), flip_y, color_space: ColorSpace::Srgb }
    }
}

/// One texture unit: a texture, its sampler, a UV transform and a combine op.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureUnit {
    /// What is sampled.
    pub texture: Texture,
    /// How.
    pub sampler: SamplerDesc,
    /// uv' = uv * scale + offset (MTL's `-s` and `-o`).
    pub uv_scale: [f32; 2],
    /// Added after scaling.
    pub uv_offset: [f32; 2],
    /// How the sample joins the colour so far (for [`UnitRole::Color`]).
    pub combine: Combine,
    /// The material value the unit scales: the colour, or Ka, Ks, Ns, Ke, d.
    pub role: UnitRole,
    /// The channel a scalar role reads; `None` until decoding picks alpha or luminance
    /// (see [`super::material_maps::default_channel`]).
    pub channel: Option<Channel>,
}

impl TextureUnit {
    /// A unit sampling `texture` with the default sampler, no UV transform, modulating.
    pub fn new(texture: Texture) -> Self {
        Self { texture, sampler: SamplerDesc::default(), uv_scale: [1.0; 2], uv_offset: [0.0; 2], combine: Combine::Modulate, role: UnitRole::Color, channel: None }
    }
}

/// The seed's texel loop, exactly: patch parity by `floor(i / (size / rows))`.
pub fn checkerboard(size: u32, rows: u32, cols: u32) -> Vec<u8> {
    let mut texels = vec![0u8; 4 * size as usize * size as usize];
    let (pr, pc) = (size as f64 / rows as f64, size as f64 / cols as f64);
    for i in 0..size as usize {
        for j in 0..size as usize {
            let patchx = (i as f64 / pr).floor() as u64;
            let patchy = (j as f64 / pc).floor() as u64;
            let c = if patchx % 2 != patchy % 2 { 255 } else { 0 };
            let at = 4 * i * size as usize + 4 * j;
            texels[at..at + 4].copy_from_slice(&[c, c, c, 255]);
        }
    }
    texels
}

impl PartialEq for TextureSource {
    fn eq(&self, other: &Self) -> bool {
        use TextureSource::*;
        match (self, other) {
            (File(a), File(b)) => a == b,
            // Decoded once per file: the same image is the same `Arc`, so texels are compared
            // only for copies made elsewhere.
            (Image { path: a, image: x }, Image { path: b, image: y }) => a == b && (Arc::ptr_eq(x, y) || x == y),
            (Checkerboard { size: a, rows: b, cols: c }, Checkerboard { size: x, rows: y, cols: z }) => (a, b, c) == (x, y, z),
            (Solid(a), Solid(b)) => a == b,
            (Texels { width: a, height: b, rgba: c }, Texels { width: x, height: y, rgba: z }) => (a, b, c) == (x, y, z),
            (NormalBumps { size: a, cells: b }, NormalBumps { size: x, cells: y }) => (a, b) == (x, y),
            (HeightBumps { size: a, cells: b }, HeightBumps { size: x, cells: y }) => (a, b) == (x, y),
            (Noise { noise: a, size: b }, Noise { noise: x, size: y }) => (a, b) == (x, y),
            _ => false,
        }
    }
}

impl TextureSource {
    /// The file the texels come from, if any.
    pub fn path(&self) -> Option<&Path> {
        match self {
            Self::File(p) | Self::Image { path: p, .. } => Some(p),
            _ => None,
        }
    }

    /// A `File` decoded into an `Image` (each path once, through `cache`); others unchanged.
    pub(crate) fn decode(&mut self, max_dim: u32, cache: &mut HashMap<PathBuf, Arc<TexelImage>>, root: &crate::asset::AssetRoot) -> Result<(), AssetError> {
        let TextureSource::File(p) = self else { return Ok(()) };
        let image = match cache.get(p.as_path()) {
            Some(i) => i.clone(),
            None => {
                let i = Arc::new(image::load_in(p, max_dim, root)?);
                cache.insert(p.clone(), i.clone());
                i
            }
        };
        *self = TextureSource::Image { path: std::mem::take(p), image };
        Ok(())
    }
}

/// Resolves a source to texels, flipped if asked: decoded images are checked against
/// `max_dim` (the device's limit), files not yet decoded are decoded under it.
pub fn load_source(source: &TextureSource, flip_y: bool, color_space: ColorSpace, max_dim: u32) -> Result<TexelImage, AssetError> {
    let mut img = match source {
        TextureSource::File(p) => image::load(p, max_dim)?,
        TextureSource::Image { path, image } => {
            if image.width > max_dim || image.height > max_dim {
                return Err(AssetError::new(
                    path,
                    None,
                    format!("the image is {}x{}; textures must be 1..={max_dim} on each side on this device", image.width, image.height),
                ));
            }
            (**image).clone()
        }
        TextureSource::Checkerboard { size, rows, cols } => {
            TexelImage { width: *size, height: *size, texels: Texels::Rgba8(checkerboard(*size, *rows, *cols)) }
        }
        TextureSource::Solid(c) => {
            let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
            let encode = |v: f32| match color_space {
                ColorSpace::Srgb => q(crate::color::linear_to_srgb(v.clamp(0.0, 1.0))),
                ColorSpace::Linear => q(v),
            };
            TexelImage { width: 1, height: 1, texels: Texels::Rgba8(vec![encode(c[0]), encode(c[1]), encode(c[2]), q(c[3])]) }
        }
        TextureSource::NormalBumps { size, cells } | TextureSource::HeightBumps { size, cells } => {
            if *size == 0 || *size > max_dim || *cells == 0 {
                return Err(AssetError::new(Path::new("bumps"), None, format!("a bump map needs 1..={max_dim} texels and at least one bump a side; got {size} and {cells}")));
            }
            match source {
                TextureSource::NormalBumps { .. } => super::bump_grid::bump_map(*size, *cells),
                _ => super::bump_grid::height_bumps(*size, *cells),
            }
        }
        TextureSource::Texels { width, height, rgba } => {
            TexelImage { width: *width, height: *height, texels: Texels::Rgba8(rgba.clone()) }
        }
        TextureSource::Noise { noise, size } => noise_texels(noise, *size, max_dim)?,
    };
    if flip_y {
        img.flip_rows();
    }
    Ok(img)
}

/// The CPU twin of a noise source's GPU texels (see [`TextureSource::Noise`]), in f64,
/// quantised to 8 bits as the GPU's RGBA8 UNORM image stores them.
pub fn noise_texels(noise: &super::noise::Noise, size: u32, max_dim: u32) -> Result<TexelImage, AssetError> {
    if size == 0 || size > max_dim {
        return Err(AssetError::new(Path::new("noise"), None, format!("a noise texture's `size` must be 1..={max_dim} on this device, got {size}")));
    }
    noise.check().map_err(|e| AssetError::new(Path::new("noise"), None, e))?;
    let (w, h) = noise_extent(noise, size);
    let step = noise.period as f64 / size as f64;
    let mut texels = Vec::with_capacity(4 * (w * h) as usize);
    for j in 0..h {
        for i in 0..w {
            let v = (noise.fractal([i as f64 * step, j as f64 * step, 0.0]).clamp(0.0, 1.0) * 255.0).round() as u8;
            texels.extend_from_slice(&[v, v, v, 255]);
        }
    }
    Ok(TexelImage { width: w, height: h, texels: Texels::Rgba8(texels) })
}

/// A noise source's texture size: `size`², or `size` × 1 for 1D noise.
pub fn noise_extent(noise: &super::noise::Noise, size: u32) -> (u32, u32) {
    (size, if noise.dims == 1 { 1 } else { size })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_checkerboard() {
        let t = checkerboard(64, 8, 8);
        // Texel (i=0, j=8): patch (0, 1), different parity: white. (8, 8): black.
        assert_eq!(&t[4 * 8..4 * 8 + 4], &[255, 255, 255, 255]);
        assert_eq!(&t[4 * (8 * 64 + 8)..][..4], &[0, 0, 0, 255]);
        assert_eq!(&t[..4], &[0, 0, 0, 255]);
    }
}
