//! Triangle meshes with one draw range per material, built from OBJ data.

use glam::Vec3;

use super::material::Material;
use super::normals;
use super::triangulate::triangulate;
use crate::asset::obj::ObjModel;

/// A run of triangles drawn with one material.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DrawRange {
    /// First index into [`Mesh::indices`] (a multiple of 3).
    pub first: u32,
    /// Indices in the range, three per triangle.
    pub count: u32,
    /// Index into [`Mesh::materials`].
    pub material: usize,
}

/// One object, group and material range of the source, in triangles.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupRange {
    /// The `o` name, or empty.
    pub object: String,
    /// The `g` name, or empty.
    pub group: String,
    /// Index into [`Mesh::materials`].
    pub material: usize,
    /// First index (a multiple of 3).
    pub first: u32,
    /// Triangles in the range.
    pub count: u32,
}

#[derive(Clone, Debug, Default)]
/// A triangle mesh with per-vertex streams and per-material draw ranges.
pub struct Mesh {
    /// Vertex positions, unwelded (one per face corner), in the mesh's own coordinates.
    pub positions: Vec<[f32; 3]>,
    /// One per vertex, always: read from the file or generated.
    pub normals: Vec<[f32; 3]>,
    /// True when the file's faces referenced `vn` (some may still have been generated).
    pub normals_from_file: bool,
    /// Present when the file's faces referenced `vt`.
    pub texcoords: Option<Vec<[f32; 2]>>,
    /// Three indices per triangle, counter-clockwise as the file gave them.
    pub indices: Vec<u32>,
    /// Draw ranges: consecutive groups with one material merged.
    pub ranges: Vec<DrawRange>,
    /// Every object/group/material range, unmerged, for tools that report them.
    pub groups: Vec<GroupRange>,
    /// The materials the ranges refer to (a grey fallback is added where needed).
    pub materials: Vec<Material>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
/// An axis-aligned bounding box.
pub struct Bounds {
    /// The smallest corner.
    pub min: Vec3,
    /// The largest corner.
    pub max: Vec3,
}

impl Bounds {
    /// The box's centre.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }
    /// Half the diagonal: the radius of the sphere through the corners.
    pub fn radius(&self) -> f32 {
        (self.max - self.min).length() * 0.5
    }
    /// The smallest box holding both.
    pub fn union(self, o: Bounds) -> Bounds {
        Bounds { min: self.min.min(o.min), max: self.max.max(o.max) }
    }
}

impl Mesh {
    /// Triangulates the polygons (fans for convex ones, ear-clipping for the rest), fills in
    /// missing normals (area-weighted, per position) and makes the draw ranges. Groups without
    /// a material, or whose material is missing, use a grey fallback.
    pub fn from_obj(obj: &ObjModel) -> Mesh {
        Self::build(obj, obj.positions.clone(), obj.texcoords.clone())
    }

    /// As [`Mesh::from_obj`], taking the model so its big arrays move instead of copying.
    pub fn from_obj_owned(mut obj: ObjModel) -> Mesh {
        let positions = std::mem::take(&mut obj.positions);
        let texcoords = obj.texcoords.take();
        let mut mesh = Self::build(&ObjModel { positions: Vec::new(), ..obj }, positions, texcoords);
        mesh.positions.shrink_to_fit();
        mesh
    }

    fn build(obj: &ObjModel, positions: Vec<[f32; 3]>, texcoords: Option<Vec<[f32; 2]>>) -> Mesh {
        let tri = triangulate(&positions, obj.polygons());
        for &p in &tri.fanned_fallbacks {
            log::warn!(
                "{}:{}: polygon could not be ear-clipped (self-intersecting?); it was fanned",
                obj.path.display(),
                obj.polygon_lines[p]
            );
        }
        let mut materials: Vec<Material> = obj.materials.iter().map(Material::from_mtl).collect();
        let mut grey = None;
        let mut groups = Vec::new();
        let mut ranges: Vec<DrawRange> = Vec::new();
        for g in &obj.groups {
            let first = tri.polygon_first[g.first as usize];
            let count = tri.polygon_first[(g.first + g.count) as usize] - first;
            let material = g.material.unwrap_or_else(|| {
                *grey.get_or_insert_with(|| {
                    materials.push(Material::grey());
                    materials.len() - 1
                })
            });
            groups.push(GroupRange { object: g.object.clone(), group: g.group.clone(), material, first, count });
            if count == 0 {
                continue;
            }
            // Index ranges count indices, three per triangle.
            let (first, count) = (first * 3, count * 3);
            match ranges.last_mut() {
                Some(r) if r.material == material && r.first + r.count == first => r.count += count,
                _ => ranges.push(DrawRange { first, count, material }),
            }
        }
        let indices: Vec<u32> = tri.triangles.iter().flatten().copied().collect();
        let needs_generated = obj.normals.as_ref().is_none_or(|n| n.iter().any(Option::is_none));
        let generated = needs_generated.then(|| normals::area_weighted(&positions, &obj.position_ids, &tri.triangles));
        let normals = match (&obj.normals, &generated) {
            (Some(read), Some(gen)) => read.iter().zip(gen).map(|(r, g)| r.unwrap_or(*g)).collect(),
            (Some(read), None) => read.iter().map(|r| r.expect("none missing")).collect(),
            (None, Some(gen)) => gen.clone(),
            (None, None) => unreachable!("generated when the file has none"),
        };
        Mesh {
            positions,
            normals,
            normals_from_file: obj.normals.is_some(),
            texcoords,
            indices,
            ranges,
            groups,
            materials,
        }
    }

    /// `None` for a mesh with no vertices.
    pub fn bounds(&self) -> Option<Bounds> {
        let mut it = self.positions.iter().map(|&p| Vec3::from(p));
        let first = it.next()?;
        Some(it.fold(Bounds { min: first, max: first }, |b, p| Bounds { min: b.min.min(p), max: b.max.max(p) }))
    }

    /// Triangles in the mesh.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}
