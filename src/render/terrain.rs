//! Terrains on the GPU: the textures a terrain material samples and the fields of its uniforms.
//!
//! - The **field texture** holds the field's normal (object space, (n + 1)/2 in RGB) and
//!   normalised height (A) at every texel, RGBA8 with mips. The fragment shader reads both at
//!   the fragment's (x, z), so shading and the ramp do not change with the level of detail: a
//!   coarse patch is lit and coloured like the full grid beneath it.
//! - The **colour**: a ramp (2D, looked up at (h, ½)), or up to four layers as one
//!   `texture2DArray` (one descriptor), each layer resampled to layer 0's size.
//! - An optional **detail** texture, tiled: colour × 2 · detail.

use std::sync::Arc;

use ash::vk;
use bytemuck::{Pod, Zeroable};

use crate::asset::image::Texels;
use crate::gpu::{ImageKind, Staging, Texture as GpuTexture, TextureDesc};
use crate::gpu::Device;
use crate::model::terrain::{Resolution, Terrain, TerrainColor, TerrainShading, MAX_LAYERS};
use crate::model::terrain_lod::{LodCamera, LodTree};
use crate::model::{load_source, ColorSpace, Material, Scene};
use crate::Result;

/// Which terrain variant of mesh.frag a draw uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum TerrainKind {
    /// Not a terrain.
    None,
    /// Field normals, Kd colour.
    Plain,
    /// Coloured by a ramp.
    Ramp,
    /// Coloured by layers.
    Layers,
}

impl TerrainKind {
    /// The kind of a material, and whether it has a detail texture.
    pub fn of(m: &Material) -> (Self, bool) {
        match &m.terrain {
            None => (Self::None, false),
            Some(t) => {
                let kind = match &t.color {
                    None => Self::Plain,
                    Some(TerrainColor::Ramp(_)) => Self::Ramp,
                    Some(TerrainColor::Layers(_)) => Self::Layers,
                };
                (kind, t.detail.is_some())
            }
        }
    }

    /// The variant suffix (build.rs names them).
    pub fn suffix(self) -> &'static str {
        match self {
            Self::None => "",
            Self::Plain => "_terrain_plain",
            Self::Ramp => "_terrain_ramp",
            Self::Layers => "_terrain_layers",
        }
    }
}

/// The terrain fields of `MaterialUniforms` (`terrain_*` in shaders/material.glsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct TerrainUniforms {
    /// xy: 1 / size (X, Z); zw: size / 2, so uv = (xz + zw) · xy.
    pub frame: [f32; 4],
    /// xy: the detail's tiles across the terrain.
    pub detail: [f32; 4],
    /// x: layer count.
    pub mode: [u32; 4],
    /// Per layer: min and max normalised height, then min and max slope in degrees.
    pub bands: [[f32; 4]; MAX_LAYERS],
    /// Per layer: xy tiles across the terrain.
    pub layer_uv: [[f32; 4]; MAX_LAYERS],
}

impl TerrainUniforms {
    /// The fields for `t`.
    pub fn new(t: &TerrainShading) -> Self {
        let mut u = Self {
            frame: [1.0 / t.size[0], 1.0 / t.size[1], t.size[0] / 2.0, t.size[1] / 2.0],
            detail: t.detail.as_ref().map_or([1.0; 4], |(_, s)| [s[0], s[1], 0.0, 0.0]),
            ..Self::zeroed()
        };
        if let Some(TerrainColor::Layers(layers)) = &t.color {
            u.mode[0] = layers.len() as u32;
            for (i, l) in layers.iter().enumerate() {
                u.bands[i] = [l.height[0], l.height[1], l.slope[0], l.slope[1]];
                u.layer_uv[i] = [l.uv_scale[0], l.uv_scale[1], 0.0, 0.0];
            }
        }
        u
    }
}

/// A terrain material's textures, staged, and the bytes they hold.
pub struct TerrainTextures {
    /// Normal and height per texel.
    pub field: Arc<GpuTexture>,
    /// The ramp or the layer array.
    pub color: Option<Arc<GpuTexture>>,
    /// The detail texture.
    pub detail: Option<Arc<GpuTexture>>,
    /// Bytes of every level of the three.
    pub bytes: u64,
}

/// Bytes of a texture's levels, all layers.
fn bytes_of(t: &GpuTexture, texel: u64) -> u64 {
    let d = t.image.desc();
    (0..d.mip_levels).map(|l| d.level_texels(l) * d.layers as u64 * texel).sum()
}

/// Stages `t`'s textures, named after `name`.
pub fn stage(device: &Device, staging: &mut Staging, name: &str, t: &TerrainShading) -> Result<TerrainTextures> {
    let max = device.limits().max_image_dimension2_d;
    let f = &t.field;
    if f.width.max(f.height) > max {
        return Err(crate::gpu::GpuError::Unsupported(format!("{name}: the {}x{} height field exceeds this device's maxImageDimension2D of {max}", f.width, f.height)).into());
    }
    let mut texels = vec![0u8; (f.width * f.height * 4) as usize];
    let q = |v: f32| ((v.clamp(0.0, 1.0) * 255.0).round()) as u8;
    for j in 0..f.height as i64 {
        for i in 0..f.width as i64 {
            let n = f.normal(i, j, t.size, t.height_scale, t.normals);
            let at = ((j * f.width as i64 + i) * 4) as usize;
            texels[at..at + 4].copy_from_slice(&[q(n[0] * 0.5 + 0.5), q(n[1] * 0.5 + 0.5), q(n[2] * 0.5 + 0.5), q(f.at(i, j))]);
        }
    }
    let levels = [texels];
    let desc = TextureDesc { mipmaps: true, ..TextureDesc::d2(f.width, f.height, vk::Format::R8G8B8A8_UNORM, &levels) };
    let field = GpuTexture::create(device, staging, &format!("{name} field"), &desc)?;
    let mut bytes = bytes_of(&field, 4);
    let color = match &t.color {
        None => None,
        Some(TerrainColor::Ramp(source)) => {
            let img = load_source(source, false, ColorSpace::Srgb, max)?;
            let levels = [rgba8(img.texels, source)?];
            let g = GpuTexture::create(device, staging, &format!("{name} ramp"), &TextureDesc::d2(img.width, img.height, vk::Format::R8G8B8A8_SRGB, &levels))?;
            bytes += bytes_of(&g, 4);
            Some(g)
        }
        Some(TerrainColor::Layers(layers)) => {
            let mut level0 = Vec::new();
            let mut size = (0, 0);
            for (i, l) in layers.iter().enumerate() {
                let img = load_source(&l.source, false, ColorSpace::Srgb, max)?;
                let (w, h) = (img.width, img.height);
                let mut data = rgba8(img.texels, &l.source)?;
                if i == 0 {
                    size = (w, h);
                } else if (w, h) != size {
                    // One array holds every layer: the others are resampled to layer 0's size.
                    log::info!("{name}: layer {i} is {w}x{h}; resampled to layer 0's {}x{}", size.0, size.1);
                    let buf = image::RgbaImage::from_raw(w, h, data).ok_or_else(|| super::RenderError::TextureLevels { what: name.to_string(), problem: format!("layer {i} has the wrong byte count") })?;
                    data = image::imageops::resize(&buf, size.0, size.1, image::imageops::FilterType::Triangle).into_raw();
                }
                level0.extend_from_slice(&data);
            }
            let levels = [level0];
            let desc = TextureDesc {
                kind: ImageKind::D2Array,
                depth_or_layers: layers.len() as u32,
                mipmaps: true,
                ..TextureDesc::d2(size.0, size.1, vk::Format::R8G8B8A8_SRGB, &levels)
            };
            let g = GpuTexture::create(device, staging, &format!("{name} layers"), &desc)?;
            bytes += bytes_of(&g, 4);
            Some(g)
        }
    };
    let detail = match &t.detail {
        None => None,
        Some((source, _)) => {
            let img = load_source(source, false, ColorSpace::Linear, max)?;
            let levels = [rgba8(img.texels, source)?];
            let desc = TextureDesc { mipmaps: true, ..TextureDesc::d2(img.width, img.height, vk::Format::R8G8B8A8_UNORM, &levels) };
            let g = GpuTexture::create(device, staging, &format!("{name} detail"), &desc)?;
            bytes += bytes_of(&g, 4);
            Some(g)
        }
    };
    Ok(TerrainTextures { field, color, detail, bytes })
}

/// Level-of-detail trees, one per terrain, kept across prepares (a 4096² tree takes a while).
#[derive(Default)]
pub struct LodTrees(std::sync::Mutex<Vec<(Arc<Terrain>, Arc<LodTree>)>>);

impl LodTrees {
    fn tree(&self, t: &Arc<Terrain>) -> Arc<LodTree> {
        let mut trees = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, tree)) = trees.iter().find(|(k, _)| Arc::ptr_eq(k, t)) {
            return tree.clone();
        }
        let tree = Arc::new(LodTree::new(t));
        trees.push((t.clone(), tree.clone()));
        tree
    }
}

/// `scene` with every `resolution = "auto"` terrain's stand-in replaced by the patches the
/// camera framed for `viewport` needs, and a report line for each; `None` when there is none.
/// A tessellated terrain is left to the tessellation stages, unless `tessellation` says the
/// device cannot run them: then it gets LOD patches too, with a warning.
pub fn with_lod(scene: &Scene, viewport: [u32; 2], trees: &LodTrees, tessellation: &std::result::Result<(), String>) -> Option<(Scene, Vec<String>)> {
    let auto = |o: &crate::model::Object| {
        o.terrain.as_ref().is_some_and(|t| if t.tessellated { tessellation.is_err() } else { t.resolution == Resolution::Auto })
    };
    if !scene.objects.iter().any(auto) {
        return None;
    }
    let camera = LodCamera::new(&scene.camera_for(viewport[0] as f32 / viewport[1].max(1) as f32), viewport);
    let mut out = scene.clone();
    let mut notes = Vec::new();
    for o in out.objects.iter_mut().filter(|o| auto(o)) {
        let t = o.terrain.clone().expect("filtered");
        let (mut mesh, s) = trees.tree(&t).select(&t, o.transform, &camera, t.pixel_error);
        mesh.materials = std::mem::take(&mut o.mesh.materials);
        if let (true, Err(why)) = (t.tessellated, tessellation) {
            log::warn!("`{}`: `method = \"tessellation\"` needs tessellation, which {why}; drawn with level of detail instead", o.name);
            mesh.materials.iter_mut().for_each(|m| m.displacement = None);
        }
        o.mesh = mesh;
        notes.push(format!(
            "terrain {} level of detail: {} patches drawn ({} culled by the frustum), {} triangles ({} in skirts) of {} in the full {}x{} grid; largest projected error {:.2} px (limit {})",
            o.name, s.patches, s.culled, s.triangles, s.skirt_triangles, s.full_triangles, t.field.width, t.field.height, s.max_error_px, t.pixel_error
        ));
    }
    Some((out, notes))
}

fn rgba8(t: Texels, source: &crate::model::TextureSource) -> Result<Vec<u8>> {
    match t {
        Texels::Rgba8(v) => Ok(v),
        Texels::Rgba32F(_) => Err(super::RenderError::TextureLevels {
            what: source.path().map_or_else(|| "the texture".to_string(), |p| p.display().to_string()),
            problem: "a terrain colour or detail texture must be an 8-bit image, not floats".into(),
        }
        .into()),
    }
}
