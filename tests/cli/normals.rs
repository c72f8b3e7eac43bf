//! Normals for files that have none (issue 11, part 1): smoothing groups, the 30° crease
//! angle, the scene's `normals` key, and `obj2json --normals`.

use crate::common;

use std::path::{Path, PathBuf};

use ashlar::asset::obj::{self, ObjModel, ObjOptions};
use ashlar::model::{Mesh, NormalMode, Scene};
use glam::{DVec3, Vec3};
use serde_json::Value;

const CUBE_V: &str = "v 1 -1 -1\nv 1 -1 1\nv -1 -1 1\nv -1 -1 -1\nv 1 1 -1\nv 1 1 1\nv -1 1 1\nv -1 1 -1\n";
/// The seed cube's faces, counter-clockwise from outside.
const CUBE_F: &str = "f 1 2 3 4\nf 5 8 7 6\nf 2 6 7 3\nf 3 7 8 4\nf 5 1 4 8\nf 1 5 6 2\n";

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn model(text: &str) -> ObjModel {
    let dir = tempfile::tempdir().unwrap();
    obj::load(&write(dir.path(), "m.obj", text), &ObjOptions::default()).unwrap()
}

fn cube(smoothing: &str) -> String {
    format!("{CUBE_V}{smoothing}{CUBE_F}")
}

/// Each triangle's corners carry its own face normal.
fn assert_flat(m: &Mesh) {
    for t in m.indices.chunks_exact(3) {
        // f64: the built-in sphere's triangles at the poles are thin enough to lose f32 digits.
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| DVec3::from(m.positions[i as usize].map(f64::from)));
        let face = (b - a).cross(c - a).normalize();
        for &i in t {
            let n = DVec3::from(m.normals[i as usize].map(f64::from));
            assert!(n.dot(face) > 1.0 - 1e-6, "corner {i}: {n:?} on a face {face:?} ({a:?}, {b:?}, {c:?})");
        }
    }
}

/// Every vertex at one position has one normal, and each is a unit vector.
fn assert_shared(m: &Mesh) {
    for (i, p) in m.positions.iter().enumerate() {
        for (j, q) in m.positions.iter().enumerate() {
            if p == q {
                assert_eq!(m.normals[i], m.normals[j], "vertices {i} and {j} at {p:?}");
            }
        }
    }
}

fn assert_aligned(m: &Mesh) {
    let n = m.positions.len();
    assert_eq!(m.normals.len(), n);
    assert!(m.texcoords.as_ref().is_none_or(|t| t.len() == n));
    assert!(m.indices.iter().all(|&i| (i as usize) < n));
    for v in &m.normals {
        assert!(v.iter().all(|x| x.is_finite()) && (Vec3::from(*v).length() - 1.0).abs() < 1e-5, "{v:?}");
    }
}

#[test]
fn smoothing_groups_are_read_per_face() {
    let m = model(&format!("{CUBE_V}f 1 2 3 4\ns 1\nf 5 8 7 6\nf 2 6 7 3\ns off\nf 3 7 8 4\ns 0\nf 5 1 4 8\ns 7\nf 1 5 6 2\n"));
    assert_eq!(m.smoothing, Some(vec![0, 1, 1, 0, 0, 7]), "faces before the first `s` are off");
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    assert_eq!(model(&cube("")).smoothing, None);
    let bad = model(&cube("s on\n"));
    assert_eq!(bad.smoothing, Some(vec![0; 6]));
    assert!(bad.warnings.iter().any(|w| w.contains("m.obj:9:") && w.contains("`s`")), "{:?}", bad.warnings);
}

#[test]
fn cube_with_s_off_is_flat_and_with_s_1_smooth() {
    let flat = Mesh::from_obj(&model(&cube("s off\n")));
    assert_aligned(&flat);
    assert_flat(&flat);
    assert_eq!(flat.positions.len(), 24, "each corner once per face");
    assert!(!flat.normals_from_file);

    let smooth = Mesh::from_obj(&model(&cube("s 1\n")));
    assert_aligned(&smooth);
    assert_shared(&smooth);
    assert_eq!(smooth.positions.len(), 8);
    // Three right angles at each corner: the angle-weighted normal is the diagonal.
    for (p, n) in smooth.positions.iter().zip(&smooth.normals) {
        assert!(Vec3::from(*n).dot(Vec3::from(*p).normalize()) > 1.0 - 1e-6, "{p:?}: {n:?}");
    }
    // Two groups: faces of group 2 (x = +1, and the top) share with each other only.
    let two = Mesh::from_obj(&model(&format!("{CUBE_V}s 1\nf 1 2 3 4\ns 2\nf 5 8 7 6\ns 1\nf 2 6 7 3\nf 3 7 8 4\nf 5 1 4 8\ns 2\nf 1 5 6 2\n")));
    assert_aligned(&two);
    let at = |p: [f32; 3]| two.positions.iter().zip(&two.normals).filter(|(q, _)| **q == p).map(|(_, n)| *n).collect::<Vec<_>>();
    assert_eq!(at([1.0, 1.0, 1.0]).len(), 2, "one normal per group at a corner of both");
    assert_eq!(at([-1.0, -1.0, -1.0]).len(), 1, "a corner of group 1 only");
}

#[test]
fn the_seed_cube_without_vn_or_s_is_flat() {
    let scene = Scene::builtin_default();
    let m = &scene.objects[0].mesh;
    assert_aligned(m);
    assert_flat(m);
    assert_eq!(m.positions.len(), 24);
    assert_eq!((m.ranges[0].count, m.ranges[1].count), (30, 6), "the draw ranges are unchanged");
}

/// An `n`-sided prism of radius 1 from y = −1 to 1, with n-gon caps, and no `s`.
fn prism(n: usize) -> String {
    let mut t = String::new();
    for y in [-1.0, 1.0] {
        for k in 0..n {
            let a = k as f64 / n as f64 * std::f64::consts::TAU;
            t += &format!("v {} {y} {}\n", a.cos(), a.sin());
        }
    }
    for k in 0..n {
        let (b0, b1) = (k + 1, (k + 1) % n + 1);
        t += &format!("f {b0} {} {} {b1}\n", b0 + n, b1 + n);
    }
    t += &format!("f {}\n", (1..=n).map(|i| i.to_string()).collect::<Vec<_>>().join(" "));
    t += &format!("f {}\n", (n + 1..=2 * n).rev().map(|i| i.to_string()).collect::<Vec<_>>().join(" "));
    t
}

#[test]
fn a_prism_is_smooth_around_and_split_at_its_caps() {
    // 16 sides: 22.5° between neighbours, under the 30° crease; the caps meet the sides at 90°.
    // (A 12-sided prism's sides meet at exactly 30°, the crease itself, which splits.)
    let m = Mesh::from_obj(&model(&prism(16)));
    assert_aligned(&m);
    assert_eq!(m.positions.len(), 64, "each rim position: one side vertex, one cap vertex");
    let (mut side, mut cap) = (0, 0);
    for (p, n) in m.positions.iter().zip(&m.normals) {
        if n[1].abs() < 1e-6 {
            let radial = Vec3::new(p[0], 0.0, p[2]).normalize();
            assert!(Vec3::from(*n).dot(radial) > 1.0 - 1e-6, "{p:?}: {n:?} is not radial");
            side += 1;
        } else {
            assert_eq!(*n, [0.0, p[1].signum(), 0.0], "{p:?}");
            cap += 1;
        }
    }
    assert_eq!((side, cap), (32, 32));
    let flat = Mesh::from_obj_with(&model(&prism(16)), NormalMode::Flat);
    assert_flat(&flat);
    assert_eq!(flat.positions.len(), 16 * 4 + 32);
}

/// Two unit quads sharing the edge (0,0,0)–(1,0,0), the second folded down by 40°.
fn fold() -> String {
    let (s, c) = 40f64.to_radians().sin_cos();
    format!("v 0 0 0\nv 1 0 0\nv 1 0 -1\nv 0 0 -1\nv 0 {} {c}\nv 1 {} {c}\nf 1 2 3 4\nf 1 5 6 2\n", -s, -s)
}

#[test]
fn a_40_degree_edge_splits_under_30_and_joins_under_45() {
    let m30 = Mesh::from_obj(&model(&fold()));
    assert_eq!(m30.positions.len(), 8, "auto: the 30° crease splits the shared edge");
    assert_flat(&m30);
    let m45 = Mesh::from_obj_with(&model(&fold()), NormalMode::CreaseAngle(45.0));
    assert_eq!(m45.positions.len(), 6);
    assert_shared(&m45);
    // Both faces have a right angle at the shared corners: the normal is their bisector, 20° from +Y.
    let n = Vec3::from(m45.normals[0]);
    assert!((n.dot(Vec3::Y) - 20f32.to_radians().cos()).abs() < 1e-6, "{n:?}");

    // The same through the scene file.
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "fold.obj", &fold());
    let mesh_of = |extra: &str| {
        let scene = write(dir.path(), "s.toml", &format!("[[object]]\nmesh = \"fold.obj\"\n{extra}"));
        Scene::load(&scene).unwrap().objects.remove(0).mesh.positions.len()
    };
    assert_eq!(mesh_of(""), 8);
    assert_eq!(mesh_of("normals = \"auto\"\n"), 8);
    assert_eq!(mesh_of("normals = { crease_angle = 45.0 }\n"), 6);
    assert_eq!(mesh_of("normals = { crease_angle = 30 }\n"), 8, "an integer is degrees too");
    assert_eq!(mesh_of("normals = \"smooth\"\n"), 6);
    assert_eq!(mesh_of("normals = \"flat\"\n"), 8);
}

#[test]
fn flat_and_smooth_override_groups_vn_and_built_ins() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "smooth.obj", &cube("s 1\n"));
    write(d, "flat.obj", &cube("s off\n"));
    // A cube whose one vn points up at every corner.
    let vn: String = CUBE_F.lines().map(|l| l.split(' ').map(|w| if w == "f" { w.to_string() } else { format!("{w}//1") }).collect::<Vec<_>>().join(" ") + "\n").collect();
    write(d, "vn.obj", &format!("{CUBE_V}vn 0 1 0\n{vn}"));
    let load = |mesh: &str, normals: &str| {
        let scene = write(d, "s.toml", &format!("[[object]]\nmesh = \"{mesh}\"\nnormals = {normals}\n"));
        Scene::load(&scene).unwrap_or_else(|e| panic!("{e}")).objects.remove(0).mesh
    };
    let m = load("smooth.obj", "\"flat\"");
    assert_flat(&m);
    assert_eq!(m.positions.len(), 24);
    let m = load("flat.obj", "\"smooth\"");
    assert_shared(&m);
    assert_eq!(m.positions.len(), 8);
    assert_eq!(load("vn.obj", "\"auto\"").normals, vec![[0.0, 1.0, 0.0]; 8], "auto keeps the file's vn");
    let m = load("vn.obj", "\"flat\"");
    assert_flat(&m);
    assert!(!m.normals_from_file);
    // Built-ins keep their normals under auto, and are regenerated otherwise.
    let sphere = load("sphere", "\"auto\"");
    assert!(sphere.normals_from_file);
    let faceted = load("sphere", "\"flat\"");
    assert_aligned(&faceted);
    assert_flat(&faceted);
    assert_eq!(faceted.triangle_count(), sphere.triangle_count());
    let cube = load("cube", "\"smooth\"");
    assert_shared(&cube);
    // Smooth: one vertex per distinct (position, uv) of the built-in cube's 24.
    let built_in = load("cube", "\"auto\"");
    let uv = built_in.texcoords.as_ref().unwrap();
    let distinct: std::collections::HashSet<_> = built_in.positions.iter().zip(uv).map(|(p, t)| (p.map(f32::to_bits), t.map(f32::to_bits))).collect();
    assert_eq!(cube.positions.len(), distinct.len());
    assert!(distinct.len() < 24);
    assert_flat(&load("cube", "{ crease_angle = 30.0 }"));
}

#[test]
fn zero_area_faces_get_finite_normals() {
    // A sliver and a point-like face next to a real one, with no vn.
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\nf 2 4 1\n";
    for mode in [NormalMode::Auto, NormalMode::Flat, NormalMode::Smooth, NormalMode::CreaseAngle(180.0), NormalMode::CreaseAngle(0.0)] {
        let m = Mesh::from_obj_with(&model(text), mode);
        assert_aligned(&m);
    }
}

#[test]
fn obj2json_normals_prints_the_renderers_normals_aligned_and_split() {
    let dir = tempfile::tempdir().unwrap();
    let cube = common::asset("cube/cube.obj");
    let o = common::ashlar(dir.path(), &["obj2json", cube.to_str().unwrap(), "--normals"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    // The shortest text of an f32 reads back to the same f32.
    let rows = |k: &str| -> Vec<Vec<f32>> {
        v[k].as_array().unwrap_or_else(|| panic!("no {k}")).iter().map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap() as f32).collect()).collect()
    };
    let (p, n, t) = (rows("positions"), rows("normals"), rows("triangles"));
    assert_eq!((p.len(), n.len()), (24, 24), "8 corners, split three ways by the flat faces");
    assert!(v.get("texCoords").is_none());
    assert_eq!(t.len(), 12);
    // As the renderer draws it, vertex by vertex.
    let mesh = &Scene::builtin_default().objects[0].mesh;
    assert_eq!(p, mesh.positions.iter().map(|x| x.to_vec()).collect::<Vec<_>>());
    assert_eq!(n, mesh.normals.iter().map(|x| x.to_vec()).collect::<Vec<_>>());
    assert_eq!(t, mesh.indices.chunks(3).map(|x| x.iter().map(|&i| i as f32).collect::<Vec<_>>()).collect::<Vec<_>>());

    // With texture coordinates: the unfolded cube's 14 (v, vt) become 24 (v, vt, normal).
    let unfolded = common::manifest_dir().join("examples/unfolded-cube.obj");
    let o = common::ashlar(dir.path(), &["obj2json", unfolded.to_str().unwrap(), "--normals", "--materials"]);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let len = |k: &str| v[k].as_array().unwrap().len();
    assert_eq!((len("positions"), len("normals"), len("texCoords"), len("triangles")), (24, 24, 24, 12));
    assert!(len("groups") >= 1);
    // Without the flag, the file's own vertices and no normals, as before.
    let o = common::ashlar(dir.path(), &["obj2json", unfolded.to_str().unwrap()]);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((len_of(&v, "positions"), len_of(&v, "texCoords")), (14, 14));
    assert!(v.get("normals").is_none());
}

fn len_of(v: &Value, k: &str) -> usize {
    v[k].as_array().unwrap().len()
}

#[test]
fn bad_normals_values_exit_2_naming_the_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(common::asset("cube/cube.obj"), dir.path().join("cube.obj")).unwrap();
    for (value, what) in [
        ("\"bogus\"", "bogus"),
        ("{ crease_angle = -1.0 }", "0..=180"),
        ("{ crease_angle = nan }", "0..=180"),
        ("{ crease_angle = 180.5 }", "0..=180"),
        ("{ angle = 45.0 }", "crease_angle"),
        ("45", "crease_angle"),
    ] {
        write(dir.path(), "scene.toml", &format!("[output]\nsize = [8, 8]\n[[object]]\nmesh = \"cube.obj\"\nnormals = {value}\n"));
        let o = common::ashlar(dir.path(), &["render", "scene.toml", "-o", "out.png"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{value}: {err}");
        assert!(err.contains("scene.toml:5") && err.contains(what), "{value}: {err}");
        assert!(!dir.path().join("out.png").exists());
    }
}
