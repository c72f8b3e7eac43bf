//! `mesh = { terrain = {...} }` and `[object.terrain_texture]`: the seed's height-map terrain.
//!
//! ```toml
//! [[object]]
//! mesh = { terrain = { height = "heights.png", size = [100.0, 100.0], height_scale = 20.0 } }
//! # height = { noise = { dims = 2, size = 1024, period = 8, octaves = 7, interp = "quintic", seed = 3 } }
//! # resolution = 257 | "auto"      # grid vertices a side; default "auto" (level of detail)
//! # pixel_error = 1.0              # "auto": the largest projected geometric error, pixels
//! # normals = "central" | "sobel"
//! # method = "mesh" | "tessellation"  # tessellation: `resolution` (default 65) flat patches,
//! #                                   # raised and refined on the GPU by screen-space edge length
//! [object.terrain_texture]
//! ramp = "terrain-ramp.png"        # a colour ramp by normalised height (left = 0), or any source
//! # layers = [ { source = "sand.png", max_height = 0.1, uv_scale = [16.0, 16.0] }, ... ]  # up to 4
//! #   each: min_height, max_height (0..1), min_slope, max_slope (degrees), uv_scale
//! # detail = { source = "detail.png", uv_scale = [64.0, 64.0] }
//! ```

use std::path::Path;
use std::sync::Arc;

use serde::Deserialize;
use toml::Spanned;

use super::solid::NoiseTable;
use super::{Ctx, SourceSpec};
use crate::asset::{heightmap, AssetError, AssetRoot};
use crate::model::noise::{Interp, Noise};
use crate::model::terrain::{HeightField, Resolution, Terrain, TerrainColor, TerrainLayer, TerrainNormals, TerrainShading, MAX_LAYERS};
use crate::model::{Mesh, TextureSource};

/// An object's `mesh`: a file or built-in name, or a terrain table (deserialized in
/// `untagged.rs`, so a mistake inside the table is named).
pub(super) enum MeshSpec {
    Name(String),
    Terrain { terrain: TerrainTable },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TerrainTable {
    height: HeightSpec,
    size: [f32; 2],
    height_scale: f32,
    resolution: Option<ResolutionSpec>,
    normals: Option<String>,
    pixel_error: Option<f32>,
    method: Option<String>,
    /// A debugging aid: `false` leaves the skirts out of LOD patches, showing the cracks.
    skirts: Option<bool>,
}

/// Deserialized in `untagged.rs`.
pub(super) enum HeightSpec {
    File(String),
    Noise { noise: NoiseTable },
}

#[derive(Deserialize)]
#[serde(untagged, expecting = "`resolution` must be a number of grid vertices a side (2..=8193) or \"auto\"")]
enum ResolutionSpec {
    Fixed(i64),
    Named(String),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TerrainTextureTable {
    ramp: Option<SourceSpec>,
    layers: Option<Vec<LayerTable>>,
    detail: Option<DetailTable>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LayerTable {
    source: SourceSpec,
    min_height: Option<f32>,
    max_height: Option<f32>,
    min_slope: Option<f32>,
    max_slope: Option<f32>,
    uv_scale: Option<[f32; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DetailTable {
    source: SourceSpec,
    uv_scale: Option<[f32; 2]>,
}

/// The default resolution of a terrain's stand-in mesh before the camera picks its patches:
/// enough to frame and bound it.
const STAND_IN: u32 = 65;

impl Ctx<'_> {
    /// The terrain of `t`, its mesh (a fixed grid, or for "auto" a coarse stand-in the renderer
    /// replaces with the camera's patches) and its shading from `texture`.
    pub(super) fn terrain(
        &self,
        root: &AssetRoot,
        dir: &Path,
        span: std::ops::Range<usize>,
        t: &TerrainTable,
        texture: Option<&Spanned<TerrainTextureTable>>,
    ) -> Result<(Mesh, Arc<Terrain>), AssetError> {
        let (field, source) = match &t.height {
            HeightSpec::File(f) => {
                let path = root.resolve(dir, f).or_else(|e| self.err(span.clone(), format!("terrain `height`: {e}")))?;
                if let Some(why) = crate::asset::unreadable(&path) {
                    return self.err(span.clone(), format!("height map {} {why}", path.display()));
                }
                (HeightField::from_heights(heightmap::load_in(&path, root)?), path.display().to_string())
            }
            HeightSpec::Noise { noise } => {
                let n = self.noise(&span, noise, Noise { octaves: 6, ..Noise::new(2, 8, Interp::Quintic) })?;
                if n.dims != 2 || noise.scale.is_some() {
                    return self.err(span.clone(), "a terrain's noise is 2D (`dims` = 2) with no `scale`: one period spans the terrain");
                }
                let size = noise.size.unwrap_or(512);
                let texels = size as u64 * size as u64;
                root.budget
                    .check(format!("terrain noise `size` {size}"), &[(texels, "texels"), (4, "bytes")])
                    .map_err(|e| AssetError::new(self.path, Some(self.line(span.start)), e.to_string()))?;
                let field = HeightField::from_noise_with(&n, size, &root.progress).or_else(|e| self.err(span.clone(), format!("terrain {e}")))?;
                (field, format!("noise {size}² period {} octaves {}", n.period, n.octaves))
            }
        };
        if !t.size.iter().all(|s| s.is_finite() && *s > 0.0) {
            return self.err(span, format!("terrain `size` must be two finite numbers above 0, got {:?}", t.size));
        }
        if !t.height_scale.is_finite() {
            return self.err(span, format!("terrain `height_scale` must be finite, got {}", t.height_scale));
        }
        let resolution = match &t.resolution {
            None => Resolution::Auto,
            Some(ResolutionSpec::Named(s)) if s == "auto" => Resolution::Auto,
            Some(ResolutionSpec::Fixed(n)) if (2..=8193).contains(n) => Resolution::Fixed(*n as u32),
            Some(ResolutionSpec::Fixed(n)) => return self.err(span, format!("terrain `resolution` must be 2..=8193 or \"auto\", got {n}")),
            Some(ResolutionSpec::Named(s)) => return self.err(span, format!("terrain `resolution` must be 2..=8193 or \"auto\", got \"{s}\"")),
        };
        let normals = match t.normals.as_deref() {
            None | Some("central") => TerrainNormals::Central,
            Some("sobel") => TerrainNormals::Sobel,
            Some(o) => return self.err(span, format!("unknown terrain `normals` `{o}`; expected central or sobel")),
        };
        let pixel_error = t.pixel_error.unwrap_or(1.0);
        if !(pixel_error.is_finite() && pixel_error > 0.0) {
            return self.err(span, format!("terrain `pixel_error` must be a finite number of pixels above 0, got {pixel_error}"));
        }
        let tessellated = match t.method.as_deref() {
            None | Some("mesh") => false,
            Some("tessellation") => true,
            Some(o) => return self.err(span, format!("unknown terrain `method` `{o}`; expected mesh or tessellation")),
        };
        if let Some(i) = field.values.iter().position(|&v| !(v * t.height_scale).is_finite()) {
            let (x, y) = (i as u32 % field.width, i as u32 / field.width);
            return self.err(span, format!("terrain height {:e} at texel ({x}, {y}) times `height_scale` {:e} is not a finite f32", field.values[i], t.height_scale));
        }
        if let Resolution::Fixed(n) = resolution {
            // The grid's vertices (position, normal, UV), its triangles and normal field.
            let what = format!("terrain `resolution` {n} (line {})", self.line(span.start));
            root.budget.check(what, &[(n as u64 * n as u64, "vertices"), (68, "bytes")]).map_err(|e| AssetError::new(self.path, Some(self.line(span.start)), e.to_string()))?;
        }
        let terrain = Terrain { source, field, size: t.size, height_scale: t.height_scale, resolution, normals, pixel_error, skirts: t.skirts.unwrap_or(true), tessellated };
        let n = match resolution {
            Resolution::Fixed(n) => n,
            Resolution::Auto => STAND_IN,
        };
        // Tessellation: `resolution` is the coarse patch grid the stages refine (default 65).
        let (mut mesh, displacement) = match tessellated {
            true => {
                let (m, d) = terrain.tessellation_patches(n);
                (m, Some(d))
            }
            false => (terrain.grid(n, n), None),
        };
        mesh.materials[0].displacement = displacement;
        let color = match texture {
            Some(tt) => self.terrain_texture(root, dir, tt)?,
            None => (None, None),
        };
        mesh.materials[0].terrain = Some(TerrainShading {
            color: color.0,
            detail: color.1,
            field: terrain.field.clone(),
            size: terrain.size,
            height_scale: terrain.height_scale,
            normals,
        });
        Ok((mesh, Arc::new(terrain)))
    }

    #[allow(clippy::type_complexity)]
    fn terrain_texture(
        &self,
        root: &AssetRoot,
        dir: &Path,
        t: &Spanned<TerrainTextureTable>,
    ) -> Result<(Option<TerrainColor>, Option<(TextureSource, [f32; 2])>), AssetError> {
        let span = t.span();
        let t = t.get_ref();
        let scale = |s: Option<[f32; 2]>, key: &str| -> Result<[f32; 2], AssetError> {
            match s {
                Some(v) if !v.iter().all(|x| x.is_finite() && *x > 0.0) => self.err(span.clone(), format!("`{key}` must be two finite numbers above 0")),
                Some(v) => Ok(v),
                None => Ok([1.0; 2]),
            }
        };
        let color = match (&t.ramp, &t.layers) {
            (Some(_), Some(_)) => return self.err(span, "[object.terrain_texture] takes a `ramp` or `layers`, not both"),
            (Some(r), None) => Some(TerrainColor::Ramp(self.source(root, dir, &span, r)?)),
            (None, Some(l)) if l.is_empty() || l.len() > MAX_LAYERS => {
                return self.err(span, format!("`layers` takes 1 to {MAX_LAYERS} layers (one texture array), got {}", l.len()));
            }
            (None, Some(l)) => {
                let mut layers = Vec::new();
                for (i, layer) in l.iter().enumerate() {
                    let height = [layer.min_height.unwrap_or(-1.0), layer.max_height.unwrap_or(2.0)];
                    let slope = [layer.min_slope.unwrap_or(-90.0), layer.max_slope.unwrap_or(180.0)];
                    if !height.iter().chain(&slope).all(|v| v.is_finite()) || height[0] > height[1] || slope[0] > slope[1] {
                        return self.err(span, format!("layer {i}: its height and slope ranges must be finite, min ≤ max"));
                    }
                    layers.push(TerrainLayer { source: self.source(root, dir, &span, &layer.source)?, uv_scale: scale(layer.uv_scale, "uv_scale")?, height, slope });
                }
                Some(TerrainColor::Layers(layers))
            }
            (None, None) => None,
        };
        let detail = match &t.detail {
            Some(d) => Some((self.source(root, dir, &span, &d.source)?, scale(d.uv_scale, "detail uv_scale")?)),
            None => None,
        };
        Ok((color, detail))
    }
}
