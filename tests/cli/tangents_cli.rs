//! `ashlar obj2json --tangents`: the seed's example triangle's T and B as printed, MikkTSpace's
//! re-split vertices with every array aligned, and the refusals.

use crate::common;

use common::ashlar;
use serde_json::Value;

/// The seed's example triangle, texture coordinates (0.5, 0), (1, 0.5), (0, 1), at (0,0,0),
/// (1,0,0), (0,1,0) and with no `vn` (so the generated normals, +Z, are used). Worked by hand
/// in `src/model/tangents_tests.rs`: T = (4/3, −2/3, 0), B = (2/3, 2/3, 0).
const SEED_TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.5 0\nvt 1 0.5\nvt 0 1\nf 1/1 2/2 3/3\n";

/// Two unit squares in XY; the right one mirrors u, so the seam's two corners split.
const MIRRORED: &str = "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\n\
                        vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\nvn 0 0 1\n\
                        f 1/1/1 2/2/1 5/4/1 4/3/1\nf 2/2/1 3/1/1 6/3/1 5/4/1\n";

fn run(dir: &std::path::Path, args: &[&str]) -> Value {
    let o = ashlar(dir, args);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn rows(v: &Value, key: &str) -> Vec<Vec<f64>> {
    v[key].as_array().unwrap_or_else(|| panic!("no `{key}` in {v}")).iter().map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()).collect()
}

fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6)
}

#[test]
fn seed_tangents_of_the_seed_triangle() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("tri.obj"), SEED_TRIANGLE).unwrap();
    let v = run(dir.path(), &["obj2json", "tri.obj", "--tangents", "seed"]);
    for key in ["positions", "normals", "texCoords", "tangents", "bitangents"] {
        assert_eq!(rows(&v, key).len(), 3, "{key}: {v}");
    }
    assert_eq!(rows(&v, "triangles"), [[0.0, 1.0, 2.0]]);
    assert!(rows(&v, "normals").iter().all(|n| close(n, &[0.0, 0.0, 1.0])), "{v}");
    assert!(rows(&v, "tangents").iter().all(|t| close(t, &[4.0 / 3.0, -2.0 / 3.0, 0.0])), "{v}");
    assert!(rows(&v, "bitangents").iter().all(|b| close(b, &[2.0 / 3.0, 2.0 / 3.0, 0.0])), "{v}");

    let v = run(dir.path(), &["obj2json", "tri.obj", "--tangents", "mikktspace"]);
    let r5 = 5f64.sqrt();
    assert!(rows(&v, "tangents").iter().all(|t| close(t, &[2.0 / r5, -1.0 / r5, 0.0, 1.0])), "{v}");
    assert!(v.get("bitangents").is_none());

    let o = ashlar(dir.path(), &["obj2json", "tri.obj", "--tangents", "seed", "--js"]);
    let js = String::from_utf8_lossy(&o.stdout);
    assert!(js.contains("    tangents : [\n        [ 1.3333334, -0.6666667, 0 ],") && js.contains("    bitangents : ["), "{js}");
}

#[test]
fn mikktspace_splits_the_mirror_seam_and_keeps_arrays_aligned() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("mirror.obj"), MIRRORED).unwrap();
    let plain = run(dir.path(), &["obj2json", "mirror.obj"]);
    let v = run(dir.path(), &["obj2json", "mirror.obj", "--tangents", "mikktspace", "--materials"]);
    let (p, n, uv, t, tris) = (rows(&v, "positions"), rows(&v, "normals"), rows(&v, "texCoords"), rows(&v, "tangents"), rows(&v, "triangles"));
    // 6 unwelded (v, vt, vn) vertices; the 2 seam ones split.
    assert_eq!(rows(&plain, "positions").len(), 6);
    assert!([n.len(), uv.len(), t.len()].iter().all(|&l| l == p.len()) && p.len() == 8, "{v}");
    assert_eq!(tris.len(), 4);
    assert_eq!(v["groups"][0]["count"], 4, "the groups still cover the triangles");
    // Corner by corner, the same triangles as without --tangents: same positions and UVs.
    let (pp, puv, ptris) = (rows(&plain, "positions"), rows(&plain, "texCoords"), rows(&plain, "triangles"));
    for (tri, ptri) in tris.iter().zip(&ptris) {
        for (&i, &j) in tri.iter().zip(ptri) {
            let (i, j) = (i as usize, j as usize);
            assert!(close(&p[i], &pp[j]) && close(&uv[i], &puv[j]), "corner {i} vs {j}");
        }
    }
    // The left square's tangent is +x with w = +1; the mirrored right one's −x with w = −1.
    for (k, tri) in tris.iter().enumerate() {
        let want = if k < 2 { [1.0, 0.0, 0.0, 1.0] } else { [-1.0, 0.0, 0.0, -1.0] };
        assert!(tri.iter().all(|&i| close(&t[i as usize], &want)), "triangle {k}: {v}");
    }
}

#[test]
fn tangents_refuse_a_file_without_vt_and_an_unknown_method() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bare.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let o = ashlar(dir.path(), &["obj2json", "bare.obj", "--tangents", "seed", "-o", "out.json"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("bare.obj") && err.contains("`vt`"), "{err}");
    assert!(!dir.path().join("out.json").exists(), "no output on failure");

    std::fs::write(dir.path().join("tri.obj"), SEED_TRIANGLE).unwrap();
    let o = ashlar(dir.path(), &["obj2json", "tri.obj", "--tangents", "gram-schmidt"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("seed or mikktspace"), "{err}");
}
