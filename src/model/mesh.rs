//! Triangle meshes with one draw range per material, built from OBJ data.

use glam::Vec3;

use super::material::Material;
use super::normals;
use crate::asset::obj::ObjFile;

/// A run of triangles drawn with one material.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DrawRange {
    /// First index into [`Mesh::indices`] (a multiple of 3).
    pub first: u32,
    pub count: u32,
    pub material: usize,
}

#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    /// Empty when the source had no texture coordinates.
    pub texcoords: Vec<[f32; 2]>,
    pub indices: Vec<u32>,
    pub ranges: Vec<DrawRange>,
    pub materials: Vec<Material>,
    /// True when the normals were generated rather than read.
    pub generated_normals: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    pub min: Vec3,
    pub max: Vec3,
}

impl Bounds {
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }
    pub fn radius(&self) -> f32 {
        (self.max - self.min).length() * 0.5
    }
    pub fn union(self, o: Bounds) -> Bounds {
        Bounds { min: self.min.min(o.min), max: self.max.max(o.max) }
    }
}

impl Mesh {
    /// Triangulates (a fan per polygon, in the seed's order), generates area-weighted normals
    /// where the file has none, and makes one draw range per group with faces. Groups without
    /// a material, and every group when the MTL is missing, use a grey fallback.
    pub fn from_obj(obj: &ObjFile) -> Mesh {
        let mut mesh = Mesh::default();
        let mut materials: Vec<Material> = obj.materials.iter().map(Material::from_mtl).collect();
        let mut grey = None;
        let any_normals = obj.groups.iter().any(|g| !g.normals.is_empty());
        let any_uvs = obj.groups.iter().any(|g| !g.texcoords.is_empty());
        let mut needs_normals = false;
        for g in &obj.groups {
            let base = mesh.positions.len() as u32;
            mesh.positions.extend_from_slice(&g.positions);
            // Keep attribute arrays aligned with positions even when only some groups have them.
            if g.normals.len() == g.positions.len() {
                mesh.normals.extend_from_slice(&g.normals);
            } else {
                needs_normals = true;
                mesh.normals.extend(std::iter::repeat_n([f32::NAN; 3], g.positions.len()));
            }
            if any_uvs {
                if g.texcoords.len() == g.positions.len() {
                    mesh.texcoords.extend_from_slice(&g.texcoords);
                } else {
                    mesh.texcoords.extend(std::iter::repeat_n([0.0; 2], g.positions.len()));
                }
            }
            let first = mesh.indices.len() as u32;
            let mut at = 0usize;
            for &arity in &g.face_arities {
                let face = &g.indices[at..at + arity as usize];
                at += arity as usize;
                for k in 1..face.len().saturating_sub(1) {
                    mesh.indices.extend_from_slice(&[base + face[0], base + face[k], base + face[k + 1]]);
                }
            }
            let count = mesh.indices.len() as u32 - first;
            if count == 0 {
                continue;
            }
            let material = match g.material {
                Some(m) => m,
                None => *grey.get_or_insert_with(|| {
                    materials.push(Material::grey());
                    materials.len() - 1
                }),
            };
            // Consecutive groups with one material draw as one range.
            match mesh.ranges.last_mut() {
                Some(r) if r.material == material && r.first + r.count == first => r.count += count,
                _ => mesh.ranges.push(DrawRange { first, count, material }),
            }
        }
        if needs_normals || !any_normals {
            let tris: Vec<[u32; 3]> = mesh.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
            let generated = normals::area_weighted(&mesh.positions, &tris);
            for (n, g) in mesh.normals.iter_mut().zip(generated) {
                if n[0].is_nan() {
                    *n = g;
                }
            }
            mesh.generated_normals = true;
        }
        mesh.materials = materials;
        mesh
    }

    /// `None` for a mesh with no vertices.
    pub fn bounds(&self) -> Option<Bounds> {
        let mut it = self.positions.iter().map(|&p| Vec3::from(p));
        let first = it.next()?;
        Some(it.fold(Bounds { min: first, max: first }, |b, p| Bounds { min: b.min.min(p), max: b.max.max(p) }))
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}
