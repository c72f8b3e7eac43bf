//! Triangle meshes with one draw range per material, built from OBJ data.

use glam::Vec3;

use rustc_hash::FxHashMap;

use super::material::Material;
use super::normals::{self, corner_normals, Corners, NormalMode, Rule};
use super::triangulate::{triangulate, Triangulation};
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
    /// True when the normals are the file's `vn` (some may still have been generated, for
    /// corners without one); false when they were all generated.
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
    /// As [`Mesh::one_material`], in the default white material (a generator's mesh, e.g. a
    /// terrain's, whose look its scene gives).
    pub fn white(positions: Vec<[f32; 3]>, normals: Vec<[f32; 3]>, texcoords: Vec<[f32; 2]>, indices: Vec<u32>, name: &str) -> Mesh {
        Self::one_material(positions, normals, texcoords, indices, name, Material::white())
    }

    /// A mesh of these streams (normals and UVs one per vertex, as a generator makes them)
    /// with one draw range and one group, `name`, in `material`.
    pub fn one_material(positions: Vec<[f32; 3]>, normals: Vec<[f32; 3]>, texcoords: Vec<[f32; 2]>, indices: Vec<u32>, name: &str, material: Material) -> Mesh {
        let count = indices.len() as u32;
        Mesh {
            positions,
            normals,
            normals_from_file: true,
            texcoords: Some(texcoords),
            indices,
            ranges: vec![DrawRange { first: 0, count, material: 0 }],
            groups: vec![GroupRange { object: name.into(), group: String::new(), material: 0, first: 0, count: count / 3 }],
            materials: vec![material],
        }
    }

    /// Triangulates the polygons (fans for convex ones, ear-clipping for the rest), makes the
    /// draw ranges and the normals of [`NormalMode::Auto`]. Groups without a material, or whose
    /// material is missing, use a grey fallback.
    pub fn from_obj(obj: &ObjModel) -> Mesh {
        Self::from_obj_with(obj, NormalMode::Auto)
    }

    /// As [`Mesh::from_obj`], with normals made as `normals` says. Generated normals unweld
    /// the mesh per (position, uv, normal): a vertex is split where its faces' normals differ.
    /// A mode other than `Auto` replaces the file's `vn` too.
    pub fn from_obj_with(obj: &ObjModel, normals: NormalMode) -> Mesh {
        match generation_rule(obj, normals) {
            Some(rule) => Self::generated(obj, &obj.positions, obj.texcoords.as_deref(), rule),
            None => Self::build(obj, obj.positions.clone(), obj.texcoords.clone()),
        }
    }

    /// As [`Mesh::from_obj`], taking the model so its big arrays move instead of copying.
    pub fn from_obj_owned(obj: ObjModel) -> Mesh {
        Self::from_obj_owned_with(obj, NormalMode::Auto)
    }

    /// As [`Mesh::from_obj_with`], taking the model so its big arrays move instead of copying.
    pub fn from_obj_owned_with(mut obj: ObjModel, normals: NormalMode) -> Mesh {
        if let Some(rule) = generation_rule(&obj, normals) {
            return Self::generated(&obj, &obj.positions, obj.texcoords.as_deref(), rule);
        }
        let positions = std::mem::take(&mut obj.positions);
        let texcoords = obj.texcoords.take();
        let mut mesh = Self::build(&ObjModel { positions: Vec::new(), ..obj }, positions, texcoords);
        mesh.positions.shrink_to_fit();
        mesh
    }

    /// The file's own vertices, one per distinct (v, vt, vn) as `obj2json` prints them without
    /// `--normals`: nothing is split, and corners without `vn` get area-weighted normals per
    /// position. The renderer draws [`Mesh::from_obj`]; the two differ only for files without `vn`.
    pub fn from_obj_file_vertices(obj: &ObjModel) -> Mesh {
        Self::build(obj, obj.positions.clone(), obj.texcoords.clone())
    }

    /// The same triangles with normals made as `normals` says (`Auto` keeps them), for meshes
    /// made without a file, such as the built-ins: positions with equal coordinates count as
    /// one, and each triangle is a face of its own.
    pub fn with_normals(self, normals: NormalMode) -> Mesh {
        if normals == NormalMode::Auto {
            return self;
        }
        let points: Vec<[f32; 3]> = self.indices.iter().map(|&i| self.positions[i as usize]).collect();
        let mut weld: FxHashMap<[u32; 3], u32> = FxHashMap::default();
        let position_of: Vec<u32> = points
            .iter()
            .map(|p| {
                let next = weld.len() as u32;
                *weld.entry(p.map(|x| (x + 0.0).to_bits())).or_insert(next)
            })
            .collect();
        let count = self.triangle_count() as u32;
        let triangles: Vec<[u32; 3]> = (0..count).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
        let polygon_first: Vec<u32> = (0..=count).collect();
        let arities = vec![3; count as usize];
        let corners = Corners { points: &points, position_of: &position_of, arities: &arities, triangles: &triangles, polygon_first: &polygon_first };
        let generated = corner_normals(&corners, normals.rule(None));
        let uv = self.texcoords.as_ref().map(|t| self.indices.iter().map(|&i| t[i as usize]).collect::<Vec<_>>());
        let (positions, texcoords, normals, indices) = unweld(&position_of, &points, uv.as_deref(), &generated, &triangles);
        Mesh { positions, normals, normals_from_file: false, texcoords, indices, ..self }
    }

    /// Generated normals: triangulated in corner space (corner c of the file's faces is point
    /// c), so that each corner gets its own normal before vertices are shared again.
    fn generated(obj: &ObjModel, positions: &[[f32; 3]], texcoords: Option<&[[f32; 2]]>, rule: Rule) -> Mesh {
        let points: Vec<[f32; 3]> = obj.corners.iter().map(|&v| positions[v as usize]).collect();
        let ids: Vec<u32> = (0..points.len() as u32).collect();
        let mut at = 0usize;
        let polygons = obj.arities.iter().map(|&n| {
            at += n as usize;
            &ids[at - n as usize..at]
        });
        // The same coordinates in the same order: the same triangles as the file's vertices give.
        let tri = triangulate(&points, polygons);
        let (ranges, groups, materials) = Self::ranges(obj, &tri);
        let position_of: Vec<u32> = obj.corners.iter().map(|&v| obj.position_ids[v as usize]).collect();
        let corners = Corners { points: &points, position_of: &position_of, arities: &obj.arities, triangles: &tri.triangles, polygon_first: &tri.polygon_first };
        let generated = corner_normals(&corners, rule);
        let uv = texcoords.map(|t| obj.corners.iter().map(|&v| t[v as usize]).collect::<Vec<_>>());
        let (positions, texcoords, normals, indices) = unweld(&position_of, &points, uv.as_deref(), &generated, &tri.triangles);
        Mesh { positions, normals, normals_from_file: false, texcoords, indices, ranges, groups, materials }
    }

    /// Draw ranges, group ranges and materials of a triangulated model; warns about polygons
    /// that had to be fanned.
    fn ranges(obj: &ObjModel, tri: &Triangulation) -> (Vec<DrawRange>, Vec<GroupRange>, Vec<Material>) {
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
        (ranges, groups, materials)
    }

    /// The file's vertices as they are: its `vn`, and area-weighted normals for corners without.
    fn build(obj: &ObjModel, positions: Vec<[f32; 3]>, texcoords: Option<Vec<[f32; 2]>>) -> Mesh {
        let tri = triangulate(&positions, obj.polygons());
        let (ranges, groups, materials) = Self::ranges(obj, &tri);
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

/// The rule for generating every normal, or `None` to keep the file's (its `vn`, completed
/// area-weighted where some corners lack one).
fn generation_rule(obj: &ObjModel, normals: NormalMode) -> Option<Rule<'_>> {
    match (normals, &obj.normals) {
        (NormalMode::Auto, Some(_)) => None,
        (mode, _) => Some(mode.rule(obj.smoothing.as_deref())),
    }
}

type Unwelded = (Vec<[f32; 3]>, Option<Vec<[f32; 2]>>, Vec<[f32; 3]>, Vec<u32>);

/// One vertex per distinct (position, uv, normal) among the corners, in order of first use,
/// so a model whose normals split nothing keeps the file's numbering (but for `vt` of equal
/// value, which merge); and the triangles in those vertices.
fn unweld(position_of: &[u32], points: &[[f32; 3]], uv: Option<&[[f32; 2]]>, normals: &[[f32; 3]], triangles: &[[u32; 3]]) -> Unwelded {
    let mut ids: FxHashMap<(u32, [u32; 2], [u32; 3]), u32> = FxHashMap::default();
    let (mut positions, mut texcoords, mut out_normals) = (Vec::new(), uv.map(|_| Vec::new()), Vec::new());
    let vertex_of: Vec<u32> = (0..points.len())
        .map(|c| {
            let t = uv.map(|u| u[c]);
            let key = (position_of[c], t.map_or([0; 2], |t| t.map(f32::to_bits)), normals[c].map(f32::to_bits));
            let next = positions.len() as u32;
            let id = *ids.entry(key).or_insert(next);
            if id == next {
                positions.push(points[c]);
                out_normals.push(normals[c]);
                if let (Some(all), Some(t)) = (&mut texcoords, t) {
                    all.push(t);
                }
            }
            id
        })
        .collect();
    let indices = triangles.iter().flatten().map(|&c| vertex_of[c as usize]).collect();
    (positions, texcoords, out_normals, indices)
}
