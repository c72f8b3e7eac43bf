//! The seed's OBJ→JSON converter (`ashlar obj2json`). Vertices are unwelded so that
//! `normals[i]` and `texCoords[i]` belong to `positions[i]`, ready for `drawElements`; the
//! loader and triangulation are the renderer's own, so what it prints is what ashlar draws.

use std::fmt::Write as _;

use ashlar::asset::mtl::{MtlMaterial, TextureMap};
use ashlar::asset::obj::ObjModel;
use ashlar::model::{mikktspace, seed_tangents, Mesh, SeedTangents, TangentMethod};
use ashlar::{Error, Result};

/// f32 in the shortest form that reads back to the same f32: `1`, not `1.000000`.
fn num(out: &mut String, x: f32) {
    write!(out, "{x}").unwrap();
}

fn string(out: &mut String, s: &str) {
    out.push_str(&serde_json::to_string(s).expect("a string serialises"));
}

/// The rows of one array, JSON (`[1,-1,-1]`) or the seed's JS (`[ 1, -1, -1 ]`) style.
fn rows<const N: usize, T: Copy>(out: &mut String, js: bool, key: &str, items: &[[T; N]], f: fn(&mut String, T)) {
    if js {
        writeln!(out, "    {key} : [").unwrap();
    } else {
        writeln!(out, "  \"{key}\": [").unwrap();
    }
    for (i, item) in items.iter().enumerate() {
        out.push_str(if js { "        [ " } else { "    [" });
        for (k, v) in item.iter().enumerate() {
            if k > 0 {
                out.push_str(if js { ", " } else { "," });
            }
            f(out, *v);
        }
        out.push_str(if js { " ]," } else { "]" });
        if !js && i + 1 < items.len() {
            out.push(',');
        }
        out.push('\n');
    }
    out.push_str(if js { "    ],\n" } else { "  ]" });
}

fn opt_vec(out: &mut String, v: Option<[f32; 3]>) {
    match v {
        Some([a, b, c]) => {
            out.push('[');
            num(out, a);
            out.push(',');
            num(out, b);
            out.push(',');
            num(out, c);
            out.push(']');
        }
        None => out.push_str("null"),
    }
}

fn opt_num(out: &mut String, v: Option<f32>) {
    match v {
        Some(x) => num(out, x),
        None => out.push_str("null"),
    }
}

fn map_json(out: &mut String, m: &TextureMap) {
    out.push_str("{\"kind\":");
    string(out, m.kind.key());
    out.push_str(",\"file\":");
    string(out, &m.file);
    let o = &m.options;
    let mut fields: Vec<(&str, String)> = Vec::new();
    let mut f = |k: &'static str, s: String| fields.push((k, s));
    let n = |x: f32| {
        let mut s = String::new();
        num(&mut s, x);
        s
    };
    let v = |x: &[f32]| format!("[{}]", x.iter().map(|&y| n(y)).collect::<Vec<_>>().join(","));
    let st = |x: &str| serde_json::to_string(x).unwrap();
    if let Some(x) = o.bm { f("bm", n(x)) }
    if let Some(x) = o.boost { f("boost", n(x)) }
    if let Some(x) = &o.s { f("s", v(x)) }
    if let Some(x) = &o.o { f("o", v(x)) }
    if let Some(x) = &o.t { f("t", v(x)) }
    if let Some(x) = o.clamp { f("clamp", x.to_string()) }
    if let Some(x) = o.blendu { f("blendu", x.to_string()) }
    if let Some(x) = o.blendv { f("blendv", x.to_string()) }
    if let Some(x) = o.cc { f("cc", x.to_string()) }
    if let Some(x) = &o.mm { f("mm", v(x)) }
    if let Some(x) = &o.imfchan { f("imfchan", st(x)) }
    if let Some(x) = o.texres { f("texres", x.to_string()) }
    if let Some(x) = &o.colorspace { f("colorspace", st(x)) }
    if let Some(x) = &o.kind { f("type", st(x)) }
    out.push_str(",\"options\":{");
    out.push_str(&fields.iter().map(|(k, s)| format!("\"{k}\":{s}")).collect::<Vec<_>>().join(","));
    out.push_str("}}");
}

fn material_json(out: &mut String, m: &MtlMaterial) {
    out.push_str("{\"name\":");
    string(out, &m.name);
    for (k, v) in [("Ka", m.ka), ("Kd", m.kd), ("Ks", m.ks), ("Ke", m.ke)] {
        write!(out, ",\"{k}\":").unwrap();
        opt_vec(out, v);
    }
    for (k, v) in [("Ns", m.ns), ("Ni", m.ni), ("d", m.d)] {
        write!(out, ",\"{k}\":").unwrap();
        opt_num(out, v);
    }
    out.push_str(",\"illum\":");
    match m.illum {
        Some(i) => write!(out, "{i}").unwrap(),
        None => out.push_str("null"),
    }
    out.push_str(",\"maps\":[");
    for (i, map) in m.maps.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        map_json(out, map);
    }
    out.push_str("]}");
}

/// The tangent arrays `--tangents` adds.
enum Frames {
    Seed(SeedTangents),
    Mikk(Vec<[f32; 4]>),
}

/// Computes `method`'s frames on the mesh's streams as printed (no `flip_y`) and its normals
/// (the file's, or those the renderer generates). MikkTSpace splits vertices, so the mesh's
/// streams and indices are replaced by its output; the triangle order, and so the groups, hold.
fn tangent_frames(mesh: &mut Mesh, method: TangentMethod, path: &std::path::Path) -> Result<Frames> {
    let Some(uvs) = &mesh.texcoords else {
        return Err(Error::Usage(format!(
            "{}: --tangents needs texture coordinates (`vt`), and the file has none",
            path.display()
        )));
    };
    let name = path.display().to_string();
    Ok(match method {
        TangentMethod::Seed | TangentMethod::SeedGramSchmidt => {
            let s = match method {
                TangentMethod::Seed => seed_tangents(&mesh.positions, &mesh.normals, uvs, &mesh.indices),
                _ => ashlar::model::tangents::seed_gram_schmidt(&mesh.positions, &mesh.normals, uvs, &mesh.indices),
            };
            s.warn_fallbacks(&name);
            Frames::Seed(s)
        }
        TangentMethod::MikkTSpace => {
            let m = mikktspace(&mesh.positions, &mesh.normals, uvs, &mesh.indices).map_err(|e| Error::Usage(format!("{name}: {e}")))?;
            m.warn_fallbacks(&name);
            mesh.positions = m.positions;
            mesh.normals = m.normals;
            mesh.texcoords = Some(m.uvs);
            mesh.indices = m.indices;
            Frames::Mikk(m.tangents)
        }
    })
}

/// The converter's text for an already-loaded model.
pub fn convert(model: &ObjModel, js: bool, materials: bool) -> String {
    // The file's own vertices: the renderer splits them where generated normals differ, which
    // only `--normals` prints.
    convert_mesh(model, Mesh::from_obj_file_vertices(model), None, js, materials)
}

/// As [`convert`], with `normals` always printed (`--normals`): the renderer's, generated as
/// `model::normals` says for a file without `vn`, on vertices split where they differ.
pub fn convert_with_normals(model: &ObjModel, js: bool, materials: bool) -> String {
    let mut mesh = Mesh::from_obj(model);
    // `convert_mesh` prints the normals a mesh has from its file; these are printed alike.
    mesh.normals_from_file = true;
    convert_mesh(model, mesh, None, js, materials)
}

/// As [`convert`], with `method`'s tangent frames (and the normals they were built on)
/// added. Errors when the model has no texture coordinates.
pub fn convert_with_tangents(model: &ObjModel, js: bool, materials: bool, method: TangentMethod) -> Result<String> {
    let mut mesh = Mesh::from_obj(model);
    let frames = tangent_frames(&mut mesh, method, &model.path)?;
    Ok(convert_mesh(model, mesh, Some(frames), js, materials))
}

fn convert_mesh(model: &ObjModel, mesh: Mesh, frames: Option<Frames>, js: bool, materials: bool) -> String {
    let triangles: Vec<[u32; 3]> = mesh.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
    let mut out = String::with_capacity(mesh.positions.len() * 40 + triangles.len() * 24);
    out.push_str(if js { "var obj = {\n" } else { "{\n" });
    let sep = |out: &mut String| {
        if !js {
            out.push_str(",\n");
        }
    };
    rows(&mut out, js, "positions", &mesh.positions, num);
    // A tangent frame is T, B and N: with tangents, the normals they were built on always print.
    if mesh.normals_from_file || frames.is_some() {
        sep(&mut out);
        rows(&mut out, js, "normals", &mesh.normals, num);
    }
    if let Some(t) = &mesh.texcoords {
        sep(&mut out);
        rows(&mut out, js, "texCoords", t, num);
    }
    match &frames {
        Some(Frames::Seed(s)) => {
            sep(&mut out);
            rows(&mut out, js, "tangents", &s.tangents, num);
            sep(&mut out);
            rows(&mut out, js, "bitangents", &s.bitangents, num);
        }
        Some(Frames::Mikk(t)) => {
            sep(&mut out);
            rows(&mut out, js, "tangents", t, num);
        }
        None => {}
    }
    sep(&mut out);
    rows(&mut out, js, "triangles", &triangles, |o, i| write!(o, "{i}").unwrap());
    if materials {
        sep(&mut out);
        out.push_str(if js { "    materials : [" } else { "  \"materials\": [" });
        for (i, m) in model.materials.iter().enumerate() {
            out.push_str(if i > 0 { ",\n    " } else { "\n    " });
            material_json(&mut out, m);
        }
        out.push_str(if js { "\n    ],\n" } else { "\n  ]" });
        sep(&mut out);
        out.push_str(if js { "    groups : [" } else { "  \"groups\": [" });
        for (i, (g, src)) in mesh.groups.iter().zip(&model.groups).enumerate() {
            out.push_str(if i > 0 { ",\n    " } else { "\n    " });
            out.push_str("{\"object\":");
            string(&mut out, &g.object);
            out.push_str(",\"group\":");
            string(&mut out, &g.group);
            out.push_str(",\"material\":");
            match src.material {
                Some(m) => string(&mut out, &model.materials[m].name),
                None => out.push_str("null"),
            }
            write!(out, ",\"first\":{},\"count\":{}}}", g.first, g.count).unwrap();
        }
        out.push_str(if js { "\n    ],\n" } else { "\n  ]" });
    }
    out.push_str(if js { "}\n" } else { "\n}\n" });
    out
}
