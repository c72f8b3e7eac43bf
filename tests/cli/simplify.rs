//! `ashlar simplify` as a script meets it: the demo torus (about 4M triangles) reaches a
//! 500-triangle budget within 5% with its UVs and loads back through obj2json; two materials
//! stay two with no crack between them; `--lock-border` keeps an open grid's border;
//! `--error` alone stops at its limit; bad input exits 2 naming the flag or file and leaves no
//! file.

use crate::common;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::Instant;

use ashlar_tools::dense_torus::DenseTorus;
use ashlar_tools::obj_write::{obj_text, ObjWrite};
use ashlar::model::{DrawRange, Mesh};
use common::ashlar;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `ashlar simplify` in `dir` and asserts it succeeded; returns stdout.
fn simplify(dir: &Path, args: &[&str]) -> String {
    let mut all = vec!["simplify"];
    all.extend_from_slice(args);
    let o = ashlar(dir, &all);
    assert!(o.status.success(), "{all:?}: {}", stderr(&o));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The number after `label` on the stdout line that starts with it (`output: 500 triangles`).
fn printed(stdout: &str, label: &str) -> f64 {
    let line = stdout.lines().find(|l| l.starts_with(label)).unwrap_or_else(|| panic!("no `{label}` line in {stdout}"));
    line[label.len()..].split_whitespace().next().unwrap().parse().unwrap()
}

/// Writes `mesh` as an OBJ (welded `v`, per-vertex `vt`/`vn`) naming `materials` per range.
fn write_obj(path: &Path, mesh: &Mesh, mtllib: Option<&str>, materials: &[Option<String>]) {
    let libs: Vec<String> = mtllib.into_iter().map(String::from).collect();
    let w = ObjWrite { mtllibs: &libs, material_names: materials, texcoords: true, normals: true, weld_positions: true, ..Default::default() };
    std::fs::write(path, obj_text(mesh, &w)).unwrap();
}

/// An OBJ as written: `v`, `vt`, `vn`, the `usemtl` names, and each face's `v` indices (0-based).
#[derive(Default)]
struct Obj {
    v: Vec<[f32; 3]>,
    vt: Vec<[f32; 2]>,
    vn: usize,
    usemtl: Vec<String>,
    mtllib: Vec<String>,
    faces: Vec<[usize; 3]>,
}

fn read_obj(path: &Path) -> Obj {
    let text = std::fs::read_to_string(path).unwrap();
    let mut o = Obj::default();
    let nums = |w: &[&str]| w.iter().map(|x| x.parse::<f32>().unwrap()).collect::<Vec<_>>();
    for line in text.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.first().copied() {
            Some("v") => o.v.push(nums(&words[1..]).try_into().unwrap()),
            Some("vt") => o.vt.push(nums(&words[1..]).try_into().unwrap()),
            Some("vn") => o.vn += 1,
            Some("usemtl") => o.usemtl.push(words[1].into()),
            Some("mtllib") => o.mtllib.push(words[1].into()),
            Some("f") => {
                let f: Vec<usize> = words[1..].iter().map(|c| c.split('/').next().unwrap().parse::<usize>().unwrap() - 1).collect();
                o.faces.push(f.try_into().expect("triangles"));
            }
            _ => {}
        }
    }
    o
}

/// Every edge (by `v` index, and the writer welds `v`) is used by exactly two triangles.
fn assert_closed(obj: &Obj) {
    let mut edges: HashMap<(usize, usize), u32> = HashMap::new();
    for f in &obj.faces {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            *edges.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let open = edges.values().filter(|&&n| n != 2).count();
    assert_eq!(open, 0, "{open} of {} edges are not shared by exactly two triangles (a crack)", edges.len());
}

#[test]
fn the_demo_mesh_reaches_500_triangles_keeps_uvs_and_round_trips_through_obj2json() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let t = Instant::now();
    let torus = DenseTorus::with_triangles(4_000_000);
    let mesh = torus.mesh();
    let generated = t.elapsed();
    write_obj(&d.join("dense.obj"), &mesh, None, &[]);
    eprintln!("demo torus: {} triangles generated in {generated:.2?}, written in {:.2?}", mesh.triangle_count(), t.elapsed() - generated);
    let t = Instant::now();
    let out = simplify(d, &["dense.obj", "--triangles", "500", "-o", "low.obj"]);
    eprintln!("simplify (the whole command) took {:.2?}:\n{out}", t.elapsed());
    assert_eq!(printed(&out, "input:"), mesh.triangle_count() as f64);
    let reached = printed(&out, "output:");
    assert!((reached - 500.0).abs() <= 25.0, "{reached} triangles");
    assert!(printed(&out, "error:") > 0.0);
    // Fold-overs are counted (the chart's larger budgets have some); at 500 there are none.
    assert_eq!(printed(&out, "uv fold-overs:"), 0.0);

    let low = read_obj(&d.join("low.obj"));
    assert_eq!(low.faces.len() as f64, reached);
    assert!(!low.vt.is_empty() && low.vt.iter().flatten().all(|x| (0.0..=1.0).contains(x)), "vt in [0, 1]");
    assert!(low.vn > 0, "the input's normals are kept");
    assert_closed(&low);

    let o = ashlar(d, &["obj2json", "low.obj", "-o", "low.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(d.join("low.json")).unwrap()).unwrap();
    assert_eq!(json["triangles"].as_array().unwrap().len() as f64, reached);
    assert!(json["texCoords"].as_array().is_some_and(|t| !t.is_empty()));
}

/// A torus whose triangles with u < ½ use material `a` and the rest `b`.
fn two_material_torus() -> Mesh {
    let mut mesh = DenseTorus { major_segments: 80, minor_segments: 28, ..Default::default() }.mesh();
    let uv = mesh.texcoords.clone().unwrap();
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for tri in mesh.indices.chunks_exact(3) {
        let u = tri.iter().map(|&i| uv[i as usize][0]).sum::<f32>() / 3.0;
        if u < 0.5 { a.extend_from_slice(tri) } else { b.extend_from_slice(tri) }
    }
    let (na, nb) = (a.len() as u32, b.len() as u32);
    mesh.indices = [a, b].concat();
    mesh.ranges = vec![DrawRange { first: 0, count: na, material: 0 }, DrawRange { first: na, count: nb, material: 1 }];
    mesh.materials.push(mesh.materials[0].clone());
    mesh
}

#[test]
fn two_materials_stay_two_with_no_crack_and_the_mtl_is_copied() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mesh = two_material_torus();
    std::fs::write(d.join("two.mtl"), "newmtl a\nKd 1 0 0\nnewmtl b\nKd 0 0 1\n").unwrap();
    write_obj(&d.join("two.obj"), &mesh, Some("two.mtl"), &[Some("a".into()), Some("b".into())]);
    std::fs::create_dir(d.join("out")).unwrap();
    let out = simplify(d, &["two.obj", "--triangles", "400", "-o", "out/low.obj"]);
    let low = read_obj(&d.join("out/low.obj"));
    assert_eq!(low.usemtl, ["a", "b"]);
    assert_eq!(low.mtllib, ["two.mtl"]);
    assert_eq!(std::fs::read(d.join("out/two.mtl")).unwrap(), std::fs::read(d.join("two.mtl")).unwrap());
    assert_closed(&low);
    let reached = printed(&out, "output:");
    assert!(reached < mesh.triangle_count() as f64 / 4.0, "{reached}");
    // It loads back in ashlar with both materials.
    let back = ashlar::model::load_mesh(&d.join("out/low.obj"), &Default::default()).unwrap();
    assert_eq!(back.ranges.len(), 2);
    assert_eq!(back.materials.iter().map(|m| m.name.as_str()).collect::<Vec<_>>(), ["a", "b"]);
    // Beside the input, the MTL is not copied onto itself.
    simplify(d, &["two.obj", "--ratio", "0.5", "-o", "half.obj"]);
    assert_eq!(read_obj(&d.join("half.obj")).mtllib, ["two.mtl"]);
}

/// An open n × n grid in XZ with gentle bumps, and UVs.
fn grid_obj(path: &Path, n: usize) -> Vec<[f32; 3]> {
    let mut s = String::new();
    let mut border = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (x, z) = (i as f32 / (n - 1) as f32, j as f32 / (n - 1) as f32);
            let y = 0.05 * (7.0 * x).sin() * (5.0 * z).cos();
            s += &format!("v {x} {y} {z}\nvt {x} {z}\n");
            if i == 0 || j == 0 || i == n - 1 || j == n - 1 {
                border.push([x, y, z]);
            }
        }
    }
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let a = j * n + i + 1;
            let (b, c, e) = (a + 1, a + n, a + n + 1);
            s += &format!("f {a}/{a} {c}/{c} {b}/{b}\nf {b}/{b} {c}/{c} {e}/{e}\n");
        }
    }
    std::fs::write(path, s).unwrap();
    border
}

#[test]
fn lock_border_keeps_every_border_vertex_of_an_open_grid() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let border = grid_obj(&d.join("grid.obj"), 40);
    simplify(d, &["grid.obj", "--ratio", "0.05", "--lock-border", "-o", "locked.obj"]);
    let locked = read_obj(&d.join("locked.obj"));
    let kept: Vec<[u32; 3]> = locked.v.iter().map(|p| p.map(f32::to_bits)).collect();
    let missing = border.iter().filter(|p| !kept.contains(&p.map(f32::to_bits))).count();
    assert_eq!(missing, 0, "{missing} of {} border vertices moved or went", border.len());
    assert_eq!(locked.vn, 0, "an input without vn gets none with --normals keep");
    // Without the lock the border simplifies too (so the test above tests something).
    simplify(d, &["grid.obj", "--ratio", "0.05", "--normals", "recompute", "-o", "free.obj"]);
    let free = read_obj(&d.join("free.obj"));
    let kept: Vec<[u32; 3]> = free.v.iter().map(|p| p.map(f32::to_bits)).collect();
    assert!(border.iter().any(|p| !kept.contains(&p.map(f32::to_bits))));
    assert_eq!(free.vn, free.vt.len(), "--normals recompute writes one vn per vertex");
}

#[test]
fn an_error_limit_alone_stops_at_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mesh = DenseTorus { major_segments: 120, minor_segments: 42, ..Default::default() }.mesh();
    write_obj(&d.join("t.obj"), &mesh, None, &[]);
    for limit in [0.002, 0.02] {
        let out = simplify(d, &["t.obj", "--error", &limit.to_string(), "-o", "e.obj"]);
        let error = printed(&out, "error:");
        let reached = printed(&out, "output:");
        assert!(error <= limit, "error {error} above the limit {limit}");
        assert!(reached < mesh.triangle_count() as f64, "{reached}");
        assert!(error > limit / 10.0, "it went as far as the limit allows: {error}");
    }
}

/// Each bad input exits 2, names `what` on stderr, and leaves nothing but the inputs.
#[test]
fn bad_input_exits_2_naming_the_flag_or_file_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mesh = DenseTorus { major_segments: 12, minor_segments: 4, ..Default::default() }.mesh();
    std::fs::write(d.join("m.mtl"), "newmtl grey\nKd 0.5 0.5 0.5\n").unwrap();
    write_obj(&d.join("ok.obj"), &mesh, Some("m.mtl"), &[Some("grey".into())]);
    std::fs::write(d.join("empty.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
    std::fs::write(d.join("bad.obj"), "v 0 0 0\nf 1 2 3\n").unwrap();
    std::fs::create_dir(d.join("out")).unwrap();
    let inputs: Vec<PathBuf> = ["bad.obj", "empty.obj", "m.mtl", "ok.obj", "out"].iter().map(|n| d.join(n)).collect();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["missing.obj", "--triangles", "10"], "missing.obj"),
        (vec!["empty.obj", "--triangles", "10"], "empty.obj"),
        (vec!["bad.obj", "--triangles", "10"], "bad.obj"),
        (vec!["ok.obj", "--triangles", "0"], "--triangles"),
        (vec!["ok.obj", "--triangles", "-5"], "--triangles"),
        (vec!["ok.obj", "--triangles", "x"], "--triangles"),
        (vec!["ok.obj", "--ratio", "0"], "--ratio"),
        (vec!["ok.obj", "--ratio", "1.5"], "--ratio"),
        (vec!["ok.obj", "--ratio", "nan"], "--ratio"),
        (vec!["ok.obj", "--error", "-0.1"], "--error"),
        (vec!["ok.obj", "--error", "NaN"], "--error"),
        (vec!["ok.obj", "--triangles", "10", "--ratio", "0.5"], "--ratio"),
        (vec!["ok.obj"], "--triangles"),
        (vec!["ok.obj", "--triangles", "10", "--normals", "flat"], "--normals"),
    ];
    for (args, what) in &cases {
        let mut all = vec!["simplify"];
        all.extend_from_slice(args);
        all.extend(["-o", "out/s.obj"]);
        let o = ashlar(d, &all);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{all:?}: {err}");
        assert!(err.contains(what), "{all:?}: stderr should name {what}: {err}");
        let mut left: Vec<PathBuf> = std::fs::read_dir(d).unwrap().map(|e| e.unwrap().path()).collect();
        left.sort();
        assert_eq!(left, inputs, "{all:?} left files behind");
        assert_eq!(std::fs::read_dir(d.join("out")).unwrap().count(), 0, "{all:?} wrote into out/");
    }
    let o = ashlar(d, &["simplify", "ok.obj", "--triangles", "10", "-o", "s.txt"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("-o"), "{}", stderr(&o));
}
