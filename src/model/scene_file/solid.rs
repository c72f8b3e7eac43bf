//! `[object.solid]` (the seed's solid textures) and the fractal-noise tables it shares with
//! the `{ noise = {...} }` texture source.
//!
//! ```toml
//! [object.solid]
//! pattern = "wood"                # wood, marble or noise; see `model::solid`
//! colors = [[0.30, 0.13, 0.04], [0.75, 0.47, 0.22]]  # linear RGB at v = 0 and v = 1
//! turbulence = 0.6                # how far the noise moves the rings, in ring periods
//! ring_scale = 4.0                # rings (marble: bands) per pattern unit
//! noise = { period = 16, octaves = 4, interp = "smoothstep", seed = 0, lacunarity = 2.0, gain = 0.5, scale = 2.0 }
//! storage = "procedural"          # or "3d": baked into a 3D image on the GPU
//! resolution = 128                # "3d": voxels along the longest axis, 32..=512
//! source = { raw = "wood.bin", size = [64, 64, 64], format = "r8" }  # or a raw volume (r8, rgba8)
//! band_limit = true               # fade terms finer than the pixel (voxel) footprint to their mean
//! ```

use std::path::Path;
use std::sync::Arc;

use serde::Deserialize;
use toml::Spanned;

use super::Ctx;
use crate::asset::{AssetError, AssetRoot};
use crate::model::noise::{Interp, Noise};
use crate::model::solid::{SolidPattern, SolidStorage, SolidTexture, VolumeFormat, MAX_VOXELS};

/// A fractal noise: what `Noise` holds, each key optional, and for a texture source its size.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct NoiseTable {
    dims: Option<u32>,
    /// Texels per side of a texture source.
    pub(super) size: Option<u32>,
    period: Option<u32>,
    octaves: Option<u32>,
    interp: Option<String>,
    seed: Option<u32>,
    lacunarity: Option<f64>,
    gain: Option<f64>,
    /// Lattice units per pattern unit (solid textures only).
    pub(super) scale: Option<f32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SolidTable {
    pattern: Spanned<String>,
    colors: Option<Spanned<[[f32; 3]; 2]>>,
    turbulence: Option<Spanned<f32>>,
    ring_scale: Option<Spanned<f32>>,
    noise: Option<Spanned<NoiseTable>>,
    storage: Option<Spanned<String>>,
    resolution: Option<Spanned<u32>>,
    source: Option<Spanned<RawTable>>,
    band_limit: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawTable {
    raw: String,
    size: [u32; 3],
    format: String,
}

impl Ctx<'_> {
    /// The noise of `t` over `base`, checked: an error names the key and the line.
    pub(super) fn noise(&self, span: &std::ops::Range<usize>, t: &NoiseTable, base: Noise) -> Result<Noise, AssetError> {
        let mut n = base;
        if let Some(d) = t.dims {
            n.dims = d;
        }
        if let Some(p) = t.period {
            n.period = p;
        }
        if let Some(o) = t.octaves {
            n.octaves = o;
        }
        if let Some(i) = &t.interp {
            n.interp = i.parse::<Interp>().or_else(|e| self.err(span.clone(), format!("noise `interp`: {e}")))?;
        }
        if let Some(s) = t.seed {
            n.seed = s;
        }
        if let Some(l) = t.lacunarity {
            n.lacunarity = l;
        }
        if let Some(g) = t.gain {
            n.gain = g;
        }
        n.check().or_else(|e| self.err(span.clone(), format!("noise {e}")))?;
        Ok(n)
    }

    /// `{ noise = { dims, size, ... } }` as a texture source: dims 1 or 2 (a 2D texture), and
    /// a size that a texture may have.
    pub(super) fn noise_source(&self, span: &std::ops::Range<usize>, t: &NoiseTable) -> Result<crate::model::TextureSource, AssetError> {
        let noise = self.noise(span, t, Noise { octaves: 4, ..Noise::new(2, 16, Interp::Smoothstep) })?;
        if noise.dims == 3 {
            return self.err(span.clone(), "a noise texture source is 1D or 2D (`dims` = 1 or 2); 3D noise belongs in [object.solid]");
        }
        if t.scale.is_some() {
            return self.err(span.clone(), "a noise texture source has no `scale`: it spans one period across the texture");
        }
        let size = t.size.unwrap_or(256);
        if size == 0 || size > super::MAX_SIZE {
            return self.err(span.clone(), format!("noise `size` must be 1..={}, got {size}", super::MAX_SIZE));
        }
        Ok(crate::model::TextureSource::Noise { noise, size })
    }

    /// `[object.solid]`.
    pub(super) fn solid(&self, root: &AssetRoot, dir: &Path, t: &Spanned<SolidTable>) -> Result<SolidTexture, AssetError> {
        let span = t.span();
        let t = t.get_ref();
        let pattern = t.pattern.get_ref().parse::<SolidPattern>().or_else(|e| self.err(t.pattern.span(), e))?;
        let mut s = SolidTexture::new(pattern);
        if let Some(c) = &t.colors {
            if c.get_ref().iter().flatten().any(|x| !x.is_finite() || *x < 0.0) {
                return self.err(c.span(), "`colors` must be two linear RGB colours of finite, non-negative numbers");
            }
            s.colors = *c.get_ref();
        }
        for (key, v, slot) in [("turbulence", &t.turbulence, &mut s.turbulence), ("ring_scale", &t.ring_scale, &mut s.ring_scale)] {
            if let Some(v) = v {
                if !v.get_ref().is_finite() || *v.get_ref() < 0.0 {
                    return self.err(v.span(), format!("`{key}` must be a finite number of at least 0, got {}", v.get_ref()));
                }
                *slot = *v.get_ref();
            }
        }
        if let Some(n) = &t.noise {
            let table = n.get_ref();
            if table.dims.is_some_and(|d| d != 3) || table.size.is_some() {
                return self.err(n.span(), "a solid texture's noise is 3D and sized by the object: give no `dims` or `size`");
            }
            s.noise = self.noise(&n.span(), table, s.noise)?;
            if let Some(scale) = table.scale {
                if !(scale.is_finite() && scale > 0.0) {
                    return self.err(n.span(), format!("noise `scale` must be a finite number above 0, got {scale}"));
                }
                s.noise_scale = scale;
            }
        }
        if let Some(b) = t.band_limit {
            s.band_limit = b;
        }
        let storage = t.storage.as_ref().map(|s| (s.get_ref().as_str(), s.span()));
        s.storage = match (storage.clone(), &t.resolution, &t.source) {
            (_, _, Some(raw)) => {
                if let Some((name, at)) = storage.filter(|(n, _)| *n != "3d") {
                    return self.err(at, format!("`storage = \"{name}\"` with a raw `source`: a raw volume is stored, say \"3d\" or nothing"));
                }
                self.raw(root, dir, raw)?
            }
            (None | Some(("procedural", _)), None, None) => SolidStorage::Procedural,
            (None | Some(("procedural", _)), Some(r), None) => return self.err(r.span(), "`resolution` is for `storage = \"3d\"`"),
            (Some(("3d", _)), r, None) => {
                let resolution = r.as_ref().map_or(128, |r| *r.get_ref());
                if !(32..=512).contains(&resolution) {
                    return self.err(r.as_ref().map_or(span.clone(), |r| r.span()), format!("`resolution` must be 32..=512, got {resolution}"));
                }
                SolidStorage::Voxels { resolution }
            }
            (Some((other, at)), _, None) => return self.err(at, format!("unknown `storage` `{other}`; expected procedural or 3d")),
        };
        Ok(s)
    }

    /// `source = { raw, size, format }`: the file read whole, its length checked against its size.
    fn raw(&self, root: &AssetRoot, dir: &Path, t: &Spanned<RawTable>) -> Result<SolidStorage, AssetError> {
        let span = t.span();
        let t = t.get_ref();
        let format = match t.format.as_str() {
            "r8" => VolumeFormat::R8,
            "rgba8" => VolumeFormat::Rgba8,
            other => return self.err(span, format!("unknown raw `format` `{other}`; expected r8 or rgba8")),
        };
        if t.size.contains(&0) {
            return self.err(span, format!("raw `size` must be at least 1 on every axis, got {:?}", t.size));
        }
        let voxels = t.size.iter().map(|&s| s as u64).product::<u64>();
        if voxels > MAX_VOXELS {
            return self.err(span, format!("raw `size` {:?} is {voxels} voxels, above the limit of 4096³ = {MAX_VOXELS}", t.size));
        }
        let path = root.resolve(dir, &t.raw).or_else(|e| self.err(span.clone(), format!("raw `source`: {e}")))?;
        let want = voxels * format.bytes();
        let cannot = |e: std::io::Error| AssetError::new(&path, None, format!("cannot read the raw volume: {e}"));
        // One handle for the size check and the read, checked against the folder itself.
        let mut file = root.open(&path).map_err(cannot)?;
        let len = file.metadata().map_err(cannot)?.len();
        if len != want {
            return Err(AssetError::new(
                &path,
                None,
                format!("the raw volume is {len} bytes; size {:?} in {} needs {want} (line {} of {})", t.size, t.format, self.line(span.start), self.path.display()),
            ));
        }
        let mut bytes = Vec::with_capacity(want as usize);
        std::io::Read::read_to_end(&mut file, &mut bytes).map_err(cannot)?;
        if bytes.len() as u64 != want {
            return Err(AssetError::new(&path, None, format!("the raw volume changed size while it was read: {} bytes, expected {want}", bytes.len())));
        }
        Ok(SolidStorage::Raw { path, size: t.size, format, bytes: Arc::new(bytes) })
    }
}
