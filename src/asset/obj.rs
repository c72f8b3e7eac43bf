//! Wavefront OBJ files into CPU data, through tobj.
//!
//! Polygons are kept untriangulated (`face_arities`); triangulation and normal generation are
//! the model layer's job. Each tobj model is one object/group/material range, in file order.

use std::path::{Path, PathBuf};

use super::error::AssetError;
use super::mtl::{self, MtlMaterial};

/// One object, group or material range of an OBJ file, with per-vertex attributes aligned.
#[derive(Clone, Debug, Default)]
pub struct ObjGroup {
    pub name: String,
    /// Index into [`ObjFile::materials`]; `None` for faces before any `usemtl`.
    pub material: Option<usize>,
    pub positions: Vec<[f32; 3]>,
    /// Empty when the faces reference no `vn`.
    pub normals: Vec<[f32; 3]>,
    /// Empty when the faces reference no `vt`.
    pub texcoords: Vec<[f32; 2]>,
    pub indices: Vec<u32>,
    /// Vertex count of each polygon, in order.
    pub face_arities: Vec<u32>,
}

#[derive(Clone, Debug, Default)]
pub struct ObjFile {
    pub path: PathBuf,
    pub groups: Vec<ObjGroup>,
    pub materials: Vec<MtlMaterial>,
    /// Why materials are missing, when an `mtllib` could not be read: the caller warns and
    /// falls back to grey rather than failing the load.
    pub material_problem: Option<String>,
}

/// Reads an OBJ file and the MTL files it names (relative to the OBJ's folder).
pub fn load(path: &Path) -> Result<ObjFile, AssetError> {
    let bytes = std::fs::read(path).map_err(|e| AssetError::new(path, None, format!("cannot read OBJ file: {e}")))?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    parse(path, &String::from_utf8_lossy(&bytes), &|name| {
        let p = dir.join(name.replace('\\', "/"));
        std::fs::read(&p)
            .map(|b| String::from_utf8_lossy(&b).into_owned())
            .map_err(|e| format!("cannot read MTL file {}: {e}", p.display()))
    })
}

/// Parses OBJ text. `read_mtl` returns the text of an `mtllib` file by the name the OBJ gives.
pub fn parse(
    path: &Path,
    text: &str,
    read_mtl: &dyn Fn(&str) -> Result<String, String>,
) -> Result<ObjFile, AssetError> {
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let problem = std::cell::RefCell::new(None::<String>);
    let loaded = tobj::load_obj_buf(&mut text.as_bytes(), &options, |mtl_path| {
        let name = mtl_path.to_string_lossy();
        let result = read_mtl(&name).and_then(|t| mtl::parse(Path::new(name.as_ref()), &t));
        match result {
            Ok(materials) => {
                let map = mtl::index(&materials).into_iter().map(|(k, v)| (k.to_string(), v)).collect();
                Ok((materials.into_iter().map(mtl::to_tobj).collect(), map))
            }
            Err(e) => {
                *problem.borrow_mut() = Some(e);
                Err(tobj::LoadError::OpenFileFailed)
            }
        }
    });
    let (models, materials) = loaded.map_err(|e| AssetError::new(path, None, format!("invalid OBJ: {e}")))?;
    let mut problem = problem.into_inner();
    let materials: Vec<MtlMaterial> = match materials {
        Ok(m) => m.into_iter().map(mtl::from_tobj).collect(),
        Err(e) => {
            problem.get_or_insert_with(|| format!("materials unavailable: {e}"));
            Vec::new()
        }
    };
    let mut groups = Vec::new();
    for model in models {
        let m = model.mesh;
        let triples = |v: &[f32]| v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect::<Vec<_>>();
        let face_arities = if m.face_arities.is_empty() {
            // tobj leaves this empty when every face is a triangle.
            vec![3; m.indices.len() / 3]
        } else {
            m.face_arities
        };
        let group = ObjGroup {
            name: model.name,
            material: m.material_id.filter(|&i| i < materials.len()),
            positions: triples(&m.positions),
            normals: triples(&m.normals),
            texcoords: m.texcoords.chunks_exact(2).map(|c| [c[0], c[1]]).collect(),
            indices: m.indices,
            face_arities,
        };
        if let Some(bad) = group.positions.iter().chain(&group.normals).flatten().find(|x| !x.is_finite()) {
            return Err(AssetError::new(path, None, format!("invalid OBJ: non-finite number {bad} in vertex data")));
        }
        if group.texcoords.iter().flatten().any(|x| !x.is_finite()) {
            return Err(AssetError::new(path, None, "invalid OBJ: non-finite texture coordinate"));
        }
        groups.push(group);
    }
    Ok(ObjFile { path: path.to_path_buf(), groups, materials, material_problem: problem })
}
