//! `--unwrap`: a UV layout for a mesh that has none, so it can be baked onto.
//!
//! Hand-written because no usable crate does it: `xatlas-rs` 0.1.3 (the only UV-atlas crate on
//! crates.io) ships bindings generated on Windows, with MSVC-mangled symbol names that do not
//! link on Linux, and has not been updated since 2019.
//!
//! The layout is the simplest one without overlaps: every triangle gets half of a square cell
//! of a k × k grid (two triangles a cell, one each side of the diagonal), mapped affinely onto
//! that right triangle and inset by a margin of texels, so islands never share a texel and
//! dilation has room. Angles are not kept, which costs texel density but not correctness: the
//! tangent frame follows the mapping, and the baker writes normals in that frame. Every
//! triangle is its own island, so every edge is a seam; dilation pads them.

use super::MAX_SIZE;
use ashlar::model::Mesh;

/// The margin in texels around each triangle's half-cell, at the map size the layout is for.
pub const MARGIN_TEXELS: f64 = 2.0;

/// Why a layout cannot be made.
#[derive(Debug, thiserror::Error)]
#[error("--unwrap: {0}")]
pub struct UnwrapError(String);

/// `mesh` with every triangle's corners split off and laid out as the module note says, for
/// a `size`² map.
pub fn unwrap(mesh: &Mesh, size: u32) -> Result<Mesh, UnwrapError> {
    let tris = mesh.indices.len() / 3;
    if tris == 0 {
        return Err(UnwrapError("the mesh has no triangles".into()));
    }
    let k = (tris.div_ceil(2) as f64).sqrt().ceil() as usize;
    let cell = size.min(MAX_SIZE) as f64 / k as f64;
    // The two triangles of a cell each keep a margin on their three sides; below ~3 margins a
    // cell has no room for a texel centre inside either.
    if cell < 4.0 * MARGIN_TEXELS {
        return Err(UnwrapError(format!(
            "{tris} triangles need a {k}×{k} grid, {cell:.1} texels a cell at --size {size}; use a larger --size (at least {}) or a simpler mesh",
            (k as f64 * 4.0 * MARGIN_TEXELS).ceil() as u32
        )));
    }
    // The inset in cell units: the margin from the cell's sides and, for the diagonal, the
    // same margin measured perpendicular to it (√2 along each axis).
    let m = MARGIN_TEXELS / cell;
    let d = m * std::f64::consts::SQRT_2;
    let lower = [[m, m], [1.0 - m - d, m], [m, 1.0 - m - d]];
    let upper = [[1.0 - m, 1.0 - m], [m + d, 1.0 - m], [1.0 - m, m + d]];
    let mut out = Mesh {
        positions: Vec::with_capacity(tris * 3),
        normals: Vec::with_capacity(tris * 3),
        texcoords: Some(Vec::with_capacity(tris * 3)),
        indices: (0..tris as u32 * 3).collect(),
        ..mesh.clone()
    };
    out.positions.clear();
    out.normals.clear();
    let uvs = out.texcoords.as_mut().expect("set above");
    for (t, c) in mesh.indices.chunks_exact(3).enumerate() {
        let (cellx, celly) = ((t / 2) % k, (t / 2) / k);
        let corners = if t % 2 == 0 { lower } else { upper };
        for (j, &i) in c.iter().enumerate() {
            out.positions.push(mesh.positions[i as usize]);
            out.normals.push(mesh.normals[i as usize]);
            let [u, v] = corners[j];
            uvs.push([((cellx as f64 + u) / k as f64) as f32, ((celly as f64 + v) / k as f64) as f32]);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bake::overlapping_texels;
    use ashlar::model::primitives::sphere;

    #[test]
    fn the_layout_has_no_overlaps_and_stays_in_the_unit_square() {
        let mut m = sphere(24, 12);
        m.texcoords = None;
        let u = unwrap(&m, 512).unwrap();
        assert_eq!(u.triangle_count(), m.triangle_count());
        let uv = u.texcoords.as_ref().unwrap();
        assert!(uv.iter().all(|t| (0.0..=1.0).contains(&t[0]) && (0.0..=1.0).contains(&t[1])));
        assert_eq!(overlapping_texels(&u, 512, 4).unwrap(), 0);
        // Each triangle keeps its winding in UV (the lower and upper corner orders are both
        // counter-clockwise), so no island is mirrored.
        for c in u.indices.chunks_exact(3) {
            let [a, b, d] = [0, 1, 2].map(|j| glam::Vec2::from(uv[c[j] as usize]));
            assert!((b - a).perp_dot(d - a) > 0.0);
        }
    }

    #[test]
    fn too_many_triangles_for_the_size_is_an_error_naming_the_size() {
        let m = sphere(96, 48);
        let e = unwrap(&m, 64).unwrap_err().to_string();
        assert!(e.contains("--size"), "{e}");
    }
}
