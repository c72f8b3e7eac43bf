//! `[object.materials."NAME"]`: one material of the object's mesh set apart from the rest, for
//! the keys that `[[object]]` applies to every material. The common case is a file whose
//! materials disagree, e.g. one DirectX-style (−y) normal map among OpenGL-style ones:
//!
//! ```toml
//! [object.materials."stone"]
//! normal_map = { y = "-y" }       # the MTL's own `norm` map, read as DirectX; or a new `source`
//! # bump_map = {...}, displacement = {...}, solid = {...}, unlit = true: as at object level
//! ```
//!
//! Overrides apply after the object-level keys. A name that is not one of the mesh's materials
//! is an error naming the line and the materials there are.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use super::{maps, solid, Ctx};
use crate::asset::{AssetError, AssetRoot};
use crate::model::Mesh;

/// The keys one material may override.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MaterialTable {
    normal_map: Option<Spanned<maps::NormalMapTable>>,
    bump_map: Option<Spanned<maps::BumpMapTable>>,
    displacement: Option<Spanned<maps::DisplacementTable>>,
    solid: Option<Spanned<solid::SolidTable>>,
    unlit: Option<bool>,
}

impl Ctx<'_> {
    /// Applies each `[object.materials."NAME"]` table to the material of that name.
    pub(super) fn material_overrides(&self, root: &AssetRoot, dir: &Path, mesh: &mut Mesh, tables: &BTreeMap<String, Spanned<MaterialTable>>, object: &str) -> Result<(), AssetError> {
        let triangles = mesh.indices.len() / 3;
        for (name, t) in tables {
            let Some(m) = mesh.materials.iter().position(|m| m.name == *name) else {
                let names: Vec<&str> = mesh.materials.iter().map(|m| m.name.as_str()).collect();
                return self.err(t.span(), format!("[object.materials.\"{name}\"]: `{object}` has no material `{name}`; its materials are {}", names.join(", ")));
            };
            let m = &mut mesh.materials[m];
            let t = t.get_ref();
            if let Some(n) = &t.normal_map {
                m.normal_map = Some(self.material_normal_map(root, dir, n, m.normal_map.take(), name)?);
            }
            if let Some(b) = &t.bump_map {
                m.bump_map = Some(self.bump_map(root, dir, b)?);
            }
            if let Some(d) = &t.displacement {
                m.displacement = Some(self.displacement(root, dir, d, triangles)?);
            }
            if let Some(s) = &t.solid {
                m.solid = Some(self.solid(root, dir, s)?);
            }
            if let Some(u) = t.unlit {
                m.unlit = u;
            }
        }
        Ok(())
    }
}
