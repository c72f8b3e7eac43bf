//! Meshes out as Wavefront OBJ text, for the CLI's tools (`ashlar terrain`, `ashlar simplify`)
//! and tests. It lives in the model layer, not `asset`, because it reads a [`Mesh`] and
//! `asset` may not know the model.
//!
//! One `vt` and one `vn` per vertex; `v` lines one per vertex, or welded (one per distinct
//! position) so that a vertex split on a UV seam keeps one `v` and loaders that weld by index
//! see the seam as one surface. Numbers are in the shortest form that reads back to the same
//! f32 (Rust's `Display`). Lines are formatted in parallel chunks: a 4M-triangle mesh is some
//! 300 MB of text.

use std::fmt::Write as _;
use std::io::{self, Write};

use rayon::prelude::*;
use rustc_hash::FxHashMap;

use ashlar::model::{DrawRange, Mesh};

/// What [`obj_text`] writes besides the mesh's streams.
#[derive(Clone, Debug, Default)]
pub struct ObjWrite<'a> {
    /// Comment lines written first (each should start with `#` and end with a newline).
    pub header: &'a str,
    /// `mtllib` file names (spaces are escaped as `\ `).
    pub mtllibs: &'a [String],
    /// An `o` name, or none.
    pub object: Option<&'a str>,
    /// The `usemtl` name of each of the mesh's materials; `None` (or missing) writes no
    /// `usemtl`, for a fallback material that no MTL defines. Ranges with such a material are
    /// written first, before any `usemtl`, so a loader gives them its own default.
    pub material_names: &'a [Option<String>],
    /// Write `vt` (when the mesh has texture coordinates).
    pub texcoords: bool,
    /// Write `vn`.
    pub normals: bool,
    /// One `v` per distinct position (bitwise, −0 = +0) instead of one per vertex.
    pub weld_positions: bool,
}

/// Items per parallel formatting chunk.
const CHUNK: usize = 1 << 15;
/// Chunks formatted at once before they are written: the text in memory stays bounded
/// (about 64 × 32k lines, tens of MB) however large the mesh.
const BATCH: usize = 64;

/// Formats `items` as lines, in parallel chunks, written to `out` in order.
fn lines<T: Sync>(out: &mut dyn Write, items: &[T], f: impl Fn(&mut String, usize, &T) + Sync) -> io::Result<()> {
    for (b, batch) in items.chunks(CHUNK * BATCH).enumerate() {
        let parts: Vec<String> = batch
            .par_chunks(CHUNK)
            .enumerate()
            .map(|(c, chunk)| {
                let mut s = String::with_capacity(chunk.len() * 40);
                for (k, item) in chunk.iter().enumerate() {
                    f(&mut s, (b * BATCH + c) * CHUNK + k, item);
                }
                s
            })
            .collect();
        for p in parts {
            out.write_all(p.as_bytes())?;
        }
    }
    Ok(())
}

/// The `v` index (0-based) of each vertex and the positions to write.
fn welded(positions: &[[f32; 3]]) -> (Vec<u32>, Vec<[f32; 3]>) {
    let mut ids: FxHashMap<[u32; 3], u32> = FxHashMap::default();
    let mut unique = Vec::new();
    let of = positions
        .iter()
        .map(|p| {
            let next = unique.len() as u32;
            let id = *ids.entry(p.map(|x| (x + 0.0).to_bits())).or_insert(next);
            if id == next {
                unique.push(*p);
            }
            id
        })
        .collect();
    (of, unique)
}

/// The OBJ text of `mesh`: `header`, a count comment, `mtllib`, `o`, then `v`, `vt`, `vn` and
/// the faces of each draw range under its `usemtl`.
pub fn obj_text(mesh: &Mesh, w: &ObjWrite) -> String {
    let mut out = Vec::with_capacity(mesh.positions.len() * 80 + mesh.indices.len() * 14 + w.header.len() + 256);
    obj_write(mesh, w, &mut out).expect("writing to memory");
    String::from_utf8(out).expect("OBJ text is UTF-8")
}

/// As [`obj_text`], streamed to `out`, so a large mesh's text is never whole in memory.
pub fn obj_write(mesh: &Mesh, w: &ObjWrite, out: &mut dyn Write) -> io::Result<()> {
    let n = mesh.positions.len();
    out.write_all(w.header.as_bytes())?;
    writeln!(out, "# {n} vertices, {} triangles", mesh.triangle_count())?;
    for m in w.mtllibs {
        writeln!(out, "mtllib {}", m.replace(' ', "\\ "))?;
    }
    if let Some(o) = w.object {
        writeln!(out, "o {o}")?;
    }
    let (v_of, unique) = if w.weld_positions { welded(&mesh.positions) } else { (Vec::new(), Vec::new()) };
    let v = if w.weld_positions { &unique } else { &mesh.positions };
    lines(out, v, |s, _, p| writeln!(s, "v {} {} {}", p[0], p[1], p[2]).unwrap())?;
    let uvs = mesh.texcoords.as_ref().filter(|t| w.texcoords && t.len() == n);
    if let Some(uvs) = uvs {
        lines(out, uvs, |s, _, t| writeln!(s, "vt {} {}", t[0], t[1]).unwrap())?;
    }
    let normals = (w.normals && mesh.normals.len() == n).then_some(&mesh.normals);
    if let Some(normals) = normals {
        lines(out, normals, |s, _, v| writeln!(s, "vn {} {} {}", v[0], v[1], v[2]).unwrap())?;
    }
    let name = |m: usize| w.material_names.get(m).and_then(|n| n.as_deref());
    let (mut ranges, named): (Vec<&DrawRange>, Vec<&DrawRange>) = mesh.ranges.iter().partition(|r| name(r.material).is_none());
    ranges.extend(named);
    let (uv, nv) = (uvs.is_some(), normals.is_some());
    for r in ranges {
        if let Some(m) = name(r.material) {
            writeln!(out, "usemtl {m}")?;
        }
        let tris = &mesh.indices[r.first as usize..(r.first + r.count) as usize];
        let tris: Vec<&[u32]> = tris.chunks_exact(3).collect();
        lines(out, &tris, |s, _, tri| {
            s.push('f');
            for &i in tri.iter() {
                let k = i + 1;
                let p = if w.weld_positions { v_of[i as usize] + 1 } else { k };
                match (uv, nv) {
                    (true, true) => write!(s, " {p}/{k}/{k}"),
                    (true, false) => write!(s, " {p}/{k}"),
                    (false, true) => write!(s, " {p}//{k}"),
                    (false, false) => write!(s, " {p}"),
                }
                .unwrap();
            }
            s.push('\n');
        })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use ashlar::asset::obj::{parse, ObjOptions};

    #[test]
    fn welded_positions_load_back_with_the_same_vertices() {
        let mesh = crate::dense_torus::DenseTorus { major_segments: 6, minor_segments: 4, ..Default::default() }.mesh();
        let names = [Some("grey".to_string())];
        let text = obj_text(&mesh, &ObjWrite { material_names: &names, texcoords: true, normals: true, weld_positions: true, ..Default::default() });
        assert_eq!(text.lines().filter(|l| l.starts_with("v ")).count(), 6 * 4, "seam positions are welded");
        assert!(text.lines().any(|l| l == "usemtl grey"));
        let obj = parse(std::path::Path::new("t.obj"), text.as_bytes(), &ObjOptions::default(), &|_| Ok(None)).unwrap();
        let back = Mesh::from_obj_file_vertices(&obj);
        assert_eq!(back.positions.len(), mesh.positions.len());
        assert_eq!(back.indices.len(), mesh.indices.len());
        let (bt, mt) = (back.texcoords.as_ref().unwrap(), mesh.texcoords.as_ref().unwrap());
        for (&b, &m) in back.indices.iter().zip(&mesh.indices) {
            let (b, m) = (b as usize, m as usize);
            assert_eq!((back.positions[b], back.normals[b], bt[b]), (mesh.positions[m], mesh.normals[m], mt[m]));
        }
    }
}
