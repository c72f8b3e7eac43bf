//! `[object.normal_map]`, `[object.bump_map]` and the procedural `normal_bumps` and
//! `height_bumps` sources: the scene file's keys for the maps that perturb shading.

use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use super::{Ctx, SourceSpec, MAX_SIZE};
use crate::asset::AssetError;
use crate::asset::AssetRoot;
use crate::model::bump_map::{BumpMap, BumpMethod};
use crate::model::displacement::{Displacement, Subdivision};
use crate::model::subdivide::subdivided_triangles;
use crate::model::normal_map::{NormalMap, NormalSpace};
use crate::model::tangents::TangentMethod;
use crate::model::TextureSource;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct NormalMapTable {
    /// Required at object level; in `[object.materials."name"]` it may be left out to change
    /// how the material's own (MTL `norm`) map is read.
    source: Option<SourceSpec>,
    y: Option<Spanned<String>>,
    strength: Option<Spanned<f32>>,
    tangents: Option<Spanned<String>>,
    space: Option<Spanned<String>>,
    flip_y: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct BumpMapTable {
    source: SourceSpec,
    scale: Option<Spanned<f32>>,
    method: Option<Spanned<String>>,
    /// Parallax occlusion's march steps, 8..=64.
    layers: Option<Spanned<u32>>,
    flip_y: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct DisplacementTable {
    source: SourceSpec,
    scale: Option<Spanned<f32>>,
    bias: Option<Spanned<f32>>,
    subdivide: Option<Spanned<SubdivideSpec>>,
    flip_y: Option<bool>,
}

#[derive(Deserialize)]
#[serde(untagged, expecting = "`subdivide` must be a number of levels (0..=8) or \"adaptive\"")]
enum SubdivideSpec {
    Levels(u32),
    Named(String),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct BumpsTable {
    size: u32,
    cells: u32,
}

impl Ctx<'_> {
    /// `{ normal_bumps = { size, cells } }`: the procedural bump grid.
    pub(super) fn bumps(&self, span: &std::ops::Range<usize>, b: &BumpsTable) -> Result<TextureSource, AssetError> {
        if b.size == 0 || b.size > MAX_SIZE || b.cells == 0 || b.cells > b.size {
            return self.err(span.clone(), format!("`normal_bumps` needs size in 1..={MAX_SIZE} and cells in 1..=size"));
        }
        Ok(TextureSource::NormalBumps { size: b.size, cells: b.cells })
    }

    /// `{ height_bumps = { size, cells } }`: the bump grid's heights.
    pub(super) fn height_bumps(&self, span: &std::ops::Range<usize>, b: &BumpsTable) -> Result<TextureSource, AssetError> {
        match self.bumps(span, b)? {
            TextureSource::NormalBumps { size, cells } => Ok(TextureSource::HeightBumps { size, cells }),
            other => Ok(other),
        }
    }

    /// The object's bump map, applied to every material of its mesh.
    pub(super) fn bump_map(&self, root: &AssetRoot, dir: &Path, t: &Spanned<BumpMapTable>) -> Result<BumpMap, AssetError> {
        let span = t.span();
        let t = t.get_ref();
        let mut method = BumpMethod::Derivatives;
        if let Some(m) = &t.method {
            method = m.get_ref().parse::<BumpMethod>().or_else(|e| self.err(m.span(), e))?;
        }
        if let (BumpMethod::ParallaxOcclusion { layers }, Some(l)) = (&mut method, &t.layers) {
            if !(8..=64).contains(l.get_ref()) {
                return self.err(l.span(), format!("parallax `layers` must be 8..=64, got {}", l.get_ref()));
            }
            *layers = *l.get_ref();
        } else if let Some(l) = &t.layers {
            return self.err(l.span(), "`layers` applies to method = \"parallax_occlusion\" only");
        }
        let scale = self.finite(&t.scale, "bump `scale`", 1.0)?;
        let mut b = BumpMap::new(self.source(root, dir, &span, &t.source)?, scale, method);
        if let Some(f) = t.flip_y {
            b.texture.flip_y = f;
        }
        Ok(b)
    }

    /// `value` if finite, `default` if absent; NaN and infinities are refused.
    fn finite(&self, value: &Option<Spanned<f32>>, what: &str, default: f32) -> Result<f32, AssetError> {
        match value {
            Some(s) if !s.get_ref().is_finite() => self.err(s.span(), format!("{what} must be a finite number, got {}", s.get_ref())),
            Some(s) => Ok(*s.get_ref()),
            None => Ok(default),
        }
    }

    /// The object's displacement map, applied to every material of its mesh. `subdivide`
    /// is checked against the mesh's triangle count here, before anything is subdivided.
    pub(super) fn displacement(&self, root: &AssetRoot, dir: &Path, t: &Spanned<DisplacementTable>, triangles: usize) -> Result<Displacement, AssetError> {
        let span = t.span();
        let t = t.get_ref();
        let scale = self.finite(&t.scale, "displacement `scale`", 1.0)?;
        let bias = self.finite(&t.bias, "displacement `bias`", 0.0)?;
        let subdivide = match &t.subdivide {
            None => Subdivision::Adaptive,
            Some(s) => match s.get_ref() {
                SubdivideSpec::Levels(n) => {
                    if let Err(e) = subdivided_triangles(triangles, *n) {
                        return self.err(s.span(), e.to_string());
                    }
                    Subdivision::Levels(*n)
                }
                SubdivideSpec::Named(a) if a == "adaptive" => Subdivision::Adaptive,
                SubdivideSpec::Named(a) => return self.err(s.span(), format!("`subdivide` is a number of levels or \"adaptive\", not `{a}`")),
            },
        };
        let mut d = Displacement::new(self.source(root, dir, &span, &t.source)?, scale, bias, subdivide);
        if let Some(f) = t.flip_y {
            d.texture.flip_y = f;
        }
        Ok(d)
    }

    /// The object's normal map, applied to every material of its mesh.
    pub(super) fn normal_map(&self, root: &AssetRoot, dir: &Path, t: &Spanned<NormalMapTable>) -> Result<NormalMap, AssetError> {
        let Some(source) = &t.get_ref().source else {
            return self.err(t.span(), "[object.normal_map] needs `source` (a file or { normal_bumps = {...} })");
        };
        let mut n = NormalMap::new(self.source(root, dir, &t.span(), source)?);
        self.normal_settings(&mut n, t)?;
        Ok(n)
    }

    /// A material's own normal map (`have`, from its MTL `norm`) as `t` changes it: replaced
    /// when `t` has a `source`, else read with `t`'s `y`, `strength`, `tangents` and `space`.
    pub(super) fn material_normal_map(&self, root: &AssetRoot, dir: &Path, t: &Spanned<NormalMapTable>, have: Option<NormalMap>, material: &str) -> Result<NormalMap, AssetError> {
        match (have, &t.get_ref().source) {
            (_, Some(_)) => self.normal_map(root, dir, t),
            (Some(mut n), None) => {
                self.normal_settings(&mut n, t)?;
                Ok(n)
            }
            (None, None) => self.err(t.span(), format!("material `{material}` has no normal map (MTL `norm`) to change; give `source`")),
        }
    }

    fn normal_settings(&self, n: &mut NormalMap, t: &Spanned<NormalMapTable>) -> Result<(), AssetError> {
        let t = t.get_ref();
        if let Some(f) = t.flip_y {
            n.texture.flip_y = f;
        }
        if let Some(y) = &t.y {
            n.green = match y.get_ref().as_str() {
                "+y" | "y" => 1.0,
                "-y" => -1.0,
                other => return self.err(y.span(), format!("normal-map `y` is \"+y\" (OpenGL) or \"-y\" (DirectX), not `{other}`")),
            };
        }
        if let Some(s) = &t.strength {
            if !s.get_ref().is_finite() || *s.get_ref() < 0.0 {
                return self.err(s.span(), format!("normal-map `strength` must be a finite number >= 0, got {}", s.get_ref()));
            }
            n.strength = *s.get_ref();
        }
        if let Some(m) = &t.tangents {
            n.tangents = m.get_ref().parse::<TangentMethod>().or_else(|e| self.err(m.span(), e))?;
        }
        if let Some(sp) = &t.space {
            n.space = sp.get_ref().parse::<NormalSpace>().or_else(|e| self.err(sp.span(), e))?;
        }
        Ok(())
    }
}
