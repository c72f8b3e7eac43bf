//! Built-in meshes a scene can name instead of a file: `quad`, `plane`, `cube`, `sphere`,
//! `cylinder`.
//! Each has texture coordinates and a white material, so textures show as they are.

use std::f32::consts::PI;

use super::material::Material;
use super::mesh::Mesh;

/// The built-in meshes a scene file can name as `mesh`.
pub const NAMES: [&str; 5] = ["quad", "plane", "cube", "sphere", "cylinder"];

/// The built-in mesh called `name`, if there is one.
pub fn by_name(name: &str) -> Option<Mesh> {
    Some(match name {
        "quad" => quad(),
        "plane" => plane(),
        "cube" => cube(),
        "sphere" => sphere(48, 24),
        "cylinder" => cylinder(64, 8),
        _ => return None,
    })
}

fn finish(positions: Vec<[f32; 3]>, normals: Vec<[f32; 3]>, texcoords: Vec<[f32; 2]>, indices: Vec<u32>, name: &str) -> Mesh {
    Mesh::one_material(positions, normals, texcoords, indices, name, Material::white())
}

/// The seed's square: ±0.7 in XY facing +Z, UVs 0..1, indices [0,1,2, 0,2,3].
pub fn quad() -> Mesh {
    let s = 0.7;
    finish(
        vec![[-s, -s, 0.0], [s, -s, 0.0], [s, s, 0.0], [-s, s, 0.0]],
        vec![[0.0, 0.0, 1.0]; 4],
        vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        vec![0, 1, 2, 0, 2, 3],
        "quad",
    )
}

/// 20×20 in XZ at y = 0, normal +Y, UVs 0..1 across the whole plane (u along +x, v along −z).
pub fn plane() -> Mesh {
    let h = 10.0;
    finish(
        vec![[-h, 0.0, h], [h, 0.0, h], [h, 0.0, -h], [-h, 0.0, -h]],
        vec![[0.0, 1.0, 0.0]; 4],
        vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        vec![0, 1, 2, 0, 2, 3],
        "plane",
    )
}

/// 2×2×2, centred, UVs 0..1 on every face, counter-clockwise seen from outside.
pub fn cube() -> Mesh {
    let (mut p, mut n, mut t, mut idx) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    // (normal, u axis, v axis): u × v = normal, so each face winds outwards.
    let faces: [([f32; 3], [f32; 3], [f32; 3]); 6] = [
        ([1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]),
        ([-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
        ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]),
        ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
    ];
    for (normal, u, v) in faces {
        let base = p.len() as u32;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            p.push(std::array::from_fn(|k| normal[k] + su * u[k] + sv * v[k]));
            n.push(normal);
            t.push([(su + 1.0) / 2.0, (sv + 1.0) / 2.0]);
        }
        idx.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    finish(p, n, t, idx, "cube")
}

/// Radius 1; u by longitude (0..1 from −x round through +z), v by latitude (0 south, 1 north).
/// The seam column is duplicated so u runs 0..1 without wrapping back.
pub fn sphere(slices: u32, stacks: u32) -> Mesh {
    let (mut p, mut t) = (Vec::new(), Vec::new());
    for j in 0..=stacks {
        let v = j as f32 / stacks as f32;
        let lat = (v - 0.5) * PI;
        for i in 0..=slices {
            let u = i as f32 / slices as f32;
            let lon = u * 2.0 * PI;
            p.push([-lat.cos() * lon.cos(), lat.sin(), lat.cos() * lon.sin()]);
            t.push([u, v]);
        }
    }
    let mut idx = Vec::new();
    let row = slices + 1;
    for j in 0..stacks {
        for i in 0..slices {
            let a = j * row + i;
            let (b, c, d) = (a + 1, a + row + 1, a + row);
            idx.extend_from_slice(&[a, b, c, a, c, d]);
        }
    }
    let n = p.clone();
    finish(p, n, t, idx, "sphere")
}

/// The seed's wood cylinder: radius 1 about +Y from y = −1 to 1, `slices` round and `stacks`
/// up the side, with flat caps. The side's u runs by longitude as the sphere's (0..1 from −x
/// round through +z, the seam duplicated) and v up it; each cap is mapped flat, u along +x and
/// v along −z seen from above, so a 2D image shows undistorted on it. Side and caps do not
/// share vertices: the rim is a hard edge.
pub fn cylinder(slices: u32, stacks: u32) -> Mesh {
    let (mut p, mut n, mut t, mut idx) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for j in 0..=stacks {
        let v = j as f32 / stacks as f32;
        for i in 0..=slices {
            let u = i as f32 / slices as f32;
            let (s, c) = (u * 2.0 * PI).sin_cos();
            p.push([-c, v * 2.0 - 1.0, s]);
            n.push([-c, 0.0, s]);
            t.push([u, v]);
        }
    }
    let row = slices + 1;
    for j in 0..stacks {
        for i in 0..slices {
            let a = j * row + i;
            // As the sphere's quads: (a, a+1, a+row+1) winds outwards.
            idx.extend_from_slice(&[a, a + 1, a + row + 1, a, a + row + 1, a + row]);
        }
    }
    for (y, ny) in [(1.0f32, 1.0f32), (-1.0, -1.0)] {
        let centre = p.len() as u32;
        p.push([0.0, y, 0.0]);
        n.push([0.0, ny, 0.0]);
        t.push([0.5, 0.5]);
        for i in 0..slices {
            let (s, c) = (i as f32 / slices as f32 * 2.0 * PI).sin_cos();
            p.push([-c, y, s]);
            n.push([0.0, ny, 0.0]);
            t.push([0.5 - 0.5 * c, 0.5 - 0.5 * s]);
        }
        for i in 0..slices {
            let (a, b) = (centre + 1 + i, centre + 1 + (i + 1) % slices);
            // The rim runs counter-clockwise seen from +y (longitude goes from -x towards +z):
            // as is on top, reversed below.
            if ny > 0.0 { idx.extend_from_slice(&[centre, a, b]) } else { idx.extend_from_slice(&[centre, b, a]) }
        }
    }
    finish(p, n, t, idx, "cylinder")
}

/// A torus about +Y, ring radius `major` and tube radius `minor`, `rings` × `sides` quads.
/// u runs round the ring as the sphere's longitude does (0..1 from −x round through +z), v
/// round the tube (0 at the outer equator, 1/4 on top), so (∂P/∂u, ∂P/∂v, N) is right-handed
/// with N outwards. Both seams are duplicated, so u and v each run 0..1 without wrapping.
pub fn torus(rings: u32, sides: u32, major: f32, minor: f32) -> Mesh {
    let (mut p, mut n, mut t) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..=sides {
        let v = j as f32 / sides as f32;
        let (sb, cb) = (v * 2.0 * PI).sin_cos();
        for i in 0..=rings {
            let u = i as f32 / rings as f32;
            let (sa, ca) = (u * 2.0 * PI).sin_cos();
            let ring = major + minor * cb;
            p.push([-ring * ca, minor * sb, ring * sa]);
            n.push([-cb * ca, sb, cb * sa]);
            t.push([u, v]);
        }
    }
    let mut idx = Vec::new();
    let row = rings + 1;
    for j in 0..sides {
        for i in 0..rings {
            let a = j * row + i;
            let (b, c, d) = (a + 1, a + row + 1, a + row);
            idx.extend_from_slice(&[a, b, c, a, c, d]);
        }
    }
    finish(p, n, t, idx, "torus")
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn windings_face_outwards() {
        for name in NAMES {
            let m = by_name(name).unwrap();
            for tri in m.indices.chunks_exact(3) {
                let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| Vec3::from(m.positions[i as usize]));
                let face = (b - a).cross(c - a);
                if face.length() < 1e-9 {
                    continue; // pole triangles of the sphere
                }
                let n = Vec3::from(m.normals[tri[0] as usize]);
                assert!(face.dot(n) > 0.0, "{name}: triangle {tri:?} winds inwards");
            }
        }
    }

    #[test]
    fn torus_winds_outwards_with_unit_normals() {
        let m = torus(12, 6, 1.0, 0.4);
        assert_eq!(m.indices.len() / 3, 2 * 12 * 6);
        for tri in m.indices.chunks_exact(3) {
            let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| Vec3::from(m.positions[i as usize]));
            let n = Vec3::from(m.normals[tri[0] as usize]);
            assert!((n.length() - 1.0).abs() < 1e-6 && (b - a).cross(c - a).dot(n) > 0.0, "triangle {tri:?}");
        }
    }
}
