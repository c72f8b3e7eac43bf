//! The OBJ/MTL loader and `obj2json` on the seed's examples and tinyobjloader's edge cases.

use crate::common;

use std::path::{Path, PathBuf};

use ashlar::asset::mtl::MapKind;
use ashlar::asset::obj::{self, ObjModel, ObjOptions};
use ashlar::model::Mesh;
use glam::DVec3;
use serde_json::Value;

fn edge(name: &str) -> PathBuf {
    common::asset(&format!("obj-edge/{name}"))
}

fn load(path: &Path) -> Result<ObjModel, String> {
    obj::load(path, &ObjOptions::default()).map_err(|e| e.to_string())
}

fn json_of(path: &Path) -> Value {
    let model = load(path).unwrap();
    serde_json::from_str(&ashlar_tools::obj2json::convert(&model, false, false)).unwrap()
}

#[test]
fn seed_examples_exact() {
    for (obj, expected) in [
        ("cube/cube.obj", "cube/expected.json"),
        ("seed/square/square.obj", "seed/square/expected.json"),
        ("seed/square-normals/square-normals.obj", "seed/square-normals/expected.json"),
    ] {
        let want: Value = serde_json::from_str(&std::fs::read_to_string(common::asset(expected)).unwrap()).unwrap();
        assert_eq!(json_of(&common::asset(obj)), want, "{obj}");
    }
}

#[test]
fn js_form_is_the_seeds() {
    let model = load(&common::asset("seed/square/square.obj")).unwrap();
    let js = ashlar_tools::obj2json::convert(&model, true, false);
    let want = "var obj = {\n    positions : [\n        [ -1, -1, 0 ],\n        [ 1, -1, 0 ],\n        [ 1, 1, 0 ],\n        [ -1, 1, 0 ],\n    ],\n    triangles : [\n        [ 0, 1, 2 ],\n        [ 0, 2, 3 ],\n    ],\n}\n";
    assert_eq!(js, want);
}

#[test]
fn numbers_are_shortest_f32() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("n.obj");
    std::fs::write(&p, "v 1.000000 0.100000 -2.5e-3\nv 1.000001 3 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let model = load(&p).unwrap();
    let text = ashlar_tools::obj2json::convert(&model, false, false);
    assert!(text.contains("[1,0.1,-0.0025]") && text.contains("[1.000001,3,0]"), "{text}");
}

/// The intended outcome of each edge case: loads, or fails naming this line and text.
fn expected_failure(name: &str) -> Option<(usize, &'static str)> {
    Some(match name {
        "invalid-relative-texture-index.obj" => (2, "out of range"),
        "invalid-relative-vertex-index.obj" => (1, "out of range"),
        "issue-140-zero-face-idx.obj" => (16, "index 0"),
        "test-nan.obj" => (12, "NaN"),
        _ => return None,
    })
}

#[test]
fn every_edge_case_loads_or_fails_as_intended() {
    let mut seen = 0;
    for entry in std::fs::read_dir(common::asset("obj-edge")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "obj") {
            continue;
        }
        seen += 1;
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let result = std::panic::catch_unwind(|| load(&path)).unwrap_or_else(|_| panic!("{name}: panicked"));
        match (expected_failure(&name), result) {
            (None, Ok(m)) => {
                // Whatever loads must triangulate and convert without panicking, arrays aligned.
                let mesh = Mesh::from_obj(&m);
                assert_eq!(mesh.normals.len(), mesh.positions.len(), "{name}");
                if let Some(t) = &mesh.texcoords {
                    assert_eq!(t.len(), mesh.positions.len(), "{name}");
                }
                assert!(mesh.indices.iter().all(|&i| (i as usize) < mesh.positions.len()), "{name}");
                ashlar_tools::obj2json::convert(&m, true, true);
            }
            (None, Err(e)) => panic!("{name} should load: {e}"),
            (Some((line, what)), Ok(_)) => panic!("{name} should fail at line {line} ({what})"),
            (Some((line, what)), Err(e)) => {
                assert!(e.contains(&format!("{name}:{line}:")) && e.contains(what), "{name}: {e}");
            }
        }
    }
    assert!(seen >= 40, "only {seen} OBJ files found");
}

#[test]
fn texture_options_issue_85() {
    let m = load(&edge("texture-options-issue-85.obj")).unwrap();
    let by = |name: &str| m.materials.iter().find(|x| x.name == name).unwrap();
    let d = by("default");
    assert_eq!(d.map(MapKind::Ka).unwrap().options.clamp, Some(true));
    assert_eq!(d.map(MapKind::Kd).unwrap().options.o, Some([0.1, 0.0, 0.0]));
    assert_eq!(d.map(MapKind::Ks).unwrap().options.s, Some([0.1, 0.2, 1.0]));
    assert_eq!(d.map(MapKind::Ns).unwrap().options.t, Some([0.1, 0.2, 0.3]));
    let bump = d.map(MapKind::Bump).unwrap();
    assert_eq!((bump.file.as_str(), bump.options.bm), ("bumpmap.jpg", Some(3.0)));
    let b2 = by("bm2");
    assert_eq!(b2.map(MapKind::Kd).unwrap().options.blendu, Some(true));
    assert_eq!(b2.map(MapKind::Ks).unwrap().options.blendv, Some(false));
    assert_eq!(b2.map(MapKind::Ns).unwrap().options.mm, Some([0.1, 0.3]));
    let bump2 = b2.map(MapKind::Bump).unwrap();
    assert_eq!(bump2.file, "bumpmap2.jpg", "options after the file name are options");
    assert_eq!((bump2.options.imfchan.as_deref(), bump2.options.bm), (Some("r"), Some(1.5)));
}

#[test]
fn inconsistent_faces_stay_aligned() {
    // issue-161: every face is v/vt except the last, `f 5 1 3`.
    let m = load(&edge("issue-161-inconsistent-f.obj")).unwrap();
    let t = m.texcoords.as_ref().unwrap();
    assert_eq!(t.len(), m.positions.len());
    let last: Vec<u32> = m.polygons().last().unwrap().to_vec();
    for v in last {
        assert_eq!(t[v as usize], [0.0, 0.0], "a corner without vt gets [0, 0]");
    }
    assert!(m.warnings.iter().any(|w| w.contains("no texture coordinate") && w.contains("issue-161-inconsistent-f.obj:")), "{:?}", m.warnings);
}

#[test]
fn invalid_faces_are_skipped_with_a_warning() {
    let m = load(&edge("invalid-face-definition.obj")).unwrap();
    assert_eq!(m.arities.len(), 0);
    assert!(m.warnings.iter().any(|w| w.contains(":15:") && w.contains("skipped 2")), "{:?}", m.warnings);
}

#[test]
fn several_mtllib_files_on_one_line() {
    let m = load(&edge("mtllib-multiple-files-issue-112.obj")).unwrap();
    assert!(!m.materials.is_empty());
    let missing = m.warnings.iter().filter(|w| w.contains("not found") && w.contains("invalid-file")).count();
    assert_eq!(missing, 2, "{:?}", m.warnings);
    assert!(m.groups.iter().all(|g| g.material.is_some()), "usemtl resolves into the third file");
    // Escaped spaces name files with spaces.
    let m = load(&edge("mtl filename with whitespace issue46.obj")).unwrap();
    assert!(!m.materials.is_empty(), "{:?}", m.warnings);
}

#[test]
fn w_component_is_not_applied() {
    let m = load(&edge("cube-vertex-w-component.obj")).unwrap();
    assert_eq!(m.positions[0], [0.0, 2.0, 2.0]);
}

#[test]
fn texture_file_names_with_spaces() {
    let m = load(&edge("texture-filename-with-whitespace.obj")).unwrap();
    let white = m.materials.iter().find(|x| x.name == "white").unwrap();
    assert_eq!(white.map(MapKind::Kd).unwrap().file, "texture 01.png");
    let red = m.materials.iter().find(|x| x.name == "red").unwrap();
    let bump = red.map(MapKind::Bump).unwrap();
    assert_eq!((bump.file.as_str(), bump.options.bm), ("bump 01.png", Some(2.0)));
}

/// Polygon area (by Newell's normal) and the triangles' areas must agree, every triangle must
/// keep the polygon's winding, and every triangle's centroid must lie inside the polygon.
/// Slivers whose area is within what f32 rounding of the coordinates can make (a corner that
/// is straight but for rounding, fanned as the seed does) are exempt from the last two.
fn assert_covers_exactly(name: &str, m: &ObjModel) {
    let mesh = Mesh::from_obj(m);
    let tris: Vec<[u32; 3]> = mesh.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
    let p = |i: u32| DVec3::from(m.positions[i as usize].map(f64::from));
    // The mesh's vertices are split where generated normals differ: its own positions.
    let q = |i: u32| DVec3::from(mesh.positions[i as usize].map(f64::from));
    let mut at = 0usize;
    for poly in m.polygons() {
        let n_tris = poly.len() - 2;
        let mine = &tris[at..at + n_tris];
        at += n_tris;
        let c = poly.iter().map(|&i| p(i)).sum::<DVec3>() / poly.len() as f64;
        let newell: DVec3 = (0..poly.len()).map(|k| (p(poly[k]) - c).cross(p(poly[(k + 1) % poly.len()]) - c)).sum();
        let n = newell.normalize();
        let area = newell.length() / 2.0;
        let u = n.any_orthonormal_vector();
        let v = n.cross(u);
        let to2 = |q: DVec3| [(q - c).dot(u), (q - c).dot(v)];
        let ring: Vec<[f64; 2]> = poly.iter().map(|&i| to2(p(i))).collect();
        let delta = poly.iter().map(|&i| p(i).abs().max_element()).fold(0.0, f64::max) * f64::from(f32::EPSILON) * 0.5;
        let mut sum = 0.0;
        for t in mine {
            let [a, b, cc] = t.map(|i| to2(q(i)));
            let signed = ((b[0] - a[0]) * (cc[1] - a[1]) - (b[1] - a[1]) * (cc[0] - a[0])) / 2.0;
            let longest = [(a, b), (b, cc), (cc, a)].iter().map(|(x, y)| (x[0] - y[0]).hypot(x[1] - y[1])).fold(0.0, f64::max);
            sum += signed;
            if signed.abs() <= 2.0 * 3f64.sqrt() * delta * longest {
                continue; // a rounding-level sliver
            }
            assert!(signed > -1e-9 * area, "{name}: triangle {t:?} is flipped");
            let centroid = [(a[0] + b[0] + cc[0]) / 3.0, (a[1] + b[1] + cc[1]) / 3.0];
            assert!(inside(&ring, centroid), "{name}: triangle {t:?} lies outside its polygon");
        }
        assert!((sum - area).abs() <= 1e-6 * area.max(1e-12), "{name}: triangles cover {sum}, polygon {area}");
    }
}

fn inside(ring: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut inside = false;
    for k in 0..ring.len() {
        let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
        if (a[1] > p[1]) != (b[1] > p[1]) && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0] {
            inside = !inside;
        }
    }
    inside
}

#[test]
fn concave_polygons_are_covered_exactly() {
    for name in ["issue-319-002.obj", "issue-319-003.obj", "issue-330.obj"] {
        let m = load(&edge(name)).unwrap();
        assert!(m.arities.iter().any(|&a| a >= 4), "{name} has polygons");
        assert_covers_exactly(name, &m);
    }
}

#[test]
fn bad_input_names_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("v 1 2\n", 1, "at least 3"),
        ("v 1 2 3\nv 1 x 3\n", 2, "`x`"),
        ("v 1 2 3\nv 1 2 3\nv 1 2 3\nf 1 2 4\n", 4, "out of range"),
        ("v 1 2 3\nv 1 2 3\nv 1 2 3\nf 1/1 2 3\nvt 0 0\nf 1/2 2/1 3/1\n", 6, "texture coordinate index 2"),
        ("v 1 2 3\nv 1 2 3\nv 1 2 3\nf 1 2 3/4/5/6\n", 4, "more than v/vt/vn"),
        ("v 1e39 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n", 1, "infinity"),
        ("v 1.2.3 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n", 1, "1.2.3"),
        ("mtllib ../../secret.mtl\n", 1, ".."),
    ];
    for (i, (text, line, what)) in cases.iter().enumerate() {
        let p = dir.path().join(format!("bad{i}.obj"));
        std::fs::write(&p, text).unwrap();
        let e = load(&p).unwrap_err();
        assert!(e.contains(&format!("bad{i}.obj:{line}:")) && e.contains(what), "case {i}: {e}");
    }
    let e = load(&dir.path().join("absent.obj")).unwrap_err();
    assert!(e.contains("absent.obj") && e.contains("cannot read"), "{e}");
}

#[test]
fn continuations_comments_negative_indices_and_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("forms.obj");
    let mut text = b"o caf\xe9\nv 0 0 0\nv 1 0 \\\n 0\nv 1 1 0 # corner\nv 0 1 0\nvt 0.5\nvn 0 0 1\n".to_vec();
    text.extend_from_slice(b"f -4/1/1 -3/1/1 -2/1/1 -1/1/1 # quad\nl 1 2\np 3\n");
    std::fs::write(&p, text).unwrap();
    let m = load(&p).unwrap();
    assert_eq!(m.positions, [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]]);
    assert_eq!(m.texcoords.as_ref().unwrap()[0], [0.5, 0.0], "one-component vt gets v = 0");
    assert_eq!(m.arities, [4], "l and p make no polygons");
    assert_eq!(m.groups[0].object, "caf\u{fffd}");
}

#[test]
fn materials_and_groups_in_json() {
    let model = load(&common::asset("cube/cube.obj")).unwrap();
    let v: Value = serde_json::from_str(&ashlar_tools::obj2json::convert(&model, false, true)).unwrap();
    let mats = v["materials"].as_array().unwrap();
    assert_eq!(mats[1]["name"], "Material.001");
    assert_eq!(mats[1]["Kd"], serde_json::json!([1, 0.45, 0]));
    assert_eq!(mats[0]["illum"], 0);
    let groups = v["groups"].as_array().unwrap();
    assert_eq!(groups.len(), 2);
    assert_eq!((groups[0]["first"].as_u64(), groups[0]["count"].as_u64()), (Some(0), Some(10)));
    assert_eq!((groups[1]["first"].as_u64(), groups[1]["count"].as_u64()), (Some(10), Some(2)));
    assert_eq!(groups[1]["material"], "Material.001");
}

#[test]
fn outside_paths_need_permission() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("model");
    std::fs::create_dir(&sub).unwrap();
    std::fs::write(dir.path().join("shared.mtl"), "newmtl m\nKd 0 1 0\n").unwrap();
    std::fs::write(sub.join("m.obj"), "mtllib ../shared.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n").unwrap();
    let e = load(&sub.join("m.obj")).unwrap_err();
    assert!(e.contains("m.obj:1:") && e.contains("allow-outside-assets"), "{e}");
    let m = obj::load(&sub.join("m.obj"), &ObjOptions { allow_outside_assets: true, ..Default::default() }).unwrap();
    assert_eq!(m.materials[0].kd, Some([0.0, 1.0, 0.0]));
}
