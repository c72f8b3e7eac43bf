//! `ashlar bake-normals` as the issue states it: a mesh baked onto itself gives the flat map
//! with no misses, in both tangent frames; an analytic bumpy sphere baked onto a plain one
//! renders like the dense mesh; `--unwrap` lays out a mesh without UVs; and bad input exits 2
//! naming the file, leaving no map.

use crate::common;

use std::path::Path;

use ashlar_tools::dense_torus::DenseTorus;
use ashlar::model::primitives;
use common::bake::{bake, bumpy_sphere, flip, no_hit, render, scene, write_obj};

fn texels(path: &Path) -> image::RgbImage {
    image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb8()
}

/// Every texel of `img` is the flat normal (0, 0, 1) within 1/255: (127 or 128, 127 or 128,
/// 254 or 255). Returns the worst texel, if any is off.
fn off_flat(img: &image::RgbImage) -> Option<(u32, u32, [u8; 3])> {
    img.enumerate_pixels().find(|(_, _, p)| !((127..=128).contains(&p[0]) && (127..=128).contains(&p[1]) && p[2] >= 254)).map(|(x, y, p)| (x, y, p.0))
}

#[test]
fn baking_a_mesh_onto_itself_gives_the_flat_map_with_no_misses() {
    let dir = tempfile::tempdir().unwrap();
    write_obj(&dir.path().join("torus.obj"), &DenseTorus::with_triangles(20_000).mesh());
    write_obj(&dir.path().join("sphere.obj"), &bumpy_sphere(64, 32, 0.05));
    for mesh in ["torus.obj", "sphere.obj"] {
        for tangents in ["mikktspace", "seed"] {
            let (ok, out, err) = bake(dir.path(), &[mesh, mesh, "-o", "n.png", "--size", "256", "--samples", "4", "--tangents", tangents]);
            assert!(ok, "{mesh} {tangents}: {err}");
            assert_eq!(no_hit(&out), 0, "{mesh} {tangents}: {out}");
            assert!(err.contains("covered: 65536 texels"), "{mesh}: the layout covers the whole square: {err}");
            let img = texels(&dir.path().join("n.png"));
            assert_eq!(off_flat(&img), None, "{mesh} {tangents}");
        }
    }
}

#[test]
fn a_baked_bumpy_sphere_renders_like_the_dense_one() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_obj(&d.join("high.obj"), &bumpy_sphere(512, 256, 0.04));
    write_obj(&d.join("low.obj"), &primitives::sphere(48, 24));
    let (ok, out, err) = bake(d, &["high.obj", "low.obj", "-o", "n.png", "--size", "1024", "--samples", "4"]);
    assert!(ok, "{err}");
    assert_eq!(no_hit(&out), 0, "{err}");
    let eye = [0.0, 0.6, 3.4];
    let dense = render(d, "dense", &scene("high.obj", None, 256, eye));
    let plain = render(d, "plain", &scene("low.obj", None, 256, eye));
    let mapped = render(d, "mapped", &scene("low.obj", Some(("n.png", "mikktspace")), 256, eye));
    let (without, with) = (flip(&dense, &plain), flip(&dense, &mapped));
    eprintln!("FLIP against the dense render: plain sphere {without:.4}, with the baked map {with:.4}");
    // The bound: the chart's bake family puts a 2,304-triangle mesh with its map at about a
    // third of the plain mesh's error; what is left is silhouette and filtering.
    assert!(with < 0.45 * without, "the map recovers most of the bumps: {with:.4} vs {without:.4}");
    assert!(with < 0.05, "{with:.4}");
}

#[test]
fn unwrap_lays_out_a_mesh_without_uvs_and_bakes_onto_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_obj(&d.join("high.obj"), &bumpy_sphere(256, 128, 0.04));
    let mut low = primitives::sphere(24, 12);
    low.texcoords = None;
    write_obj(&d.join("low.obj"), &low);
    let (ok, _, err) = bake(d, &["high.obj", "low.obj", "-o", "n.png", "--size", "512"]);
    assert!(!ok && err.contains("low.obj") && err.contains("texture coordinates"), "{err}");
    let (ok, out, err) = bake(d, &["high.obj", "low.obj", "-o", "n.png", "--size", "1024", "--samples", "4", "--unwrap", "low-uv.obj"]);
    assert!(ok, "{err}");
    assert_eq!(no_hit(&out), 0);
    let laid = ashlar::model::load_mesh(&d.join("low-uv.obj"), &Default::default()).unwrap();
    assert_eq!(laid.triangle_count(), low.triangle_count());
    assert!(laid.texcoords.is_some());
    let eye = [0.0, 0.6, 3.4];
    let dense = render(d, "dense", &scene("high.obj", None, 256, eye));
    let plain = render(d, "plain", &scene("low-uv.obj", None, 256, eye));
    let mapped = render(d, "mapped", &scene("low-uv.obj", Some(("n.png", "mikktspace")), 256, eye));
    let (without, with) = (flip(&dense, &plain), flip(&dense, &mapped));
    eprintln!("--unwrap: FLIP plain {without:.4}, mapped {with:.4}");
    assert!(with < 0.6 * without, "{with:.4} vs {without:.4}");
}

#[test]
fn bad_input_exits_2_naming_the_file_and_writes_no_map() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_obj(&d.join("m.obj"), &primitives::sphere(16, 8));
    let mut bare = primitives::sphere(16, 8);
    bare.texcoords = None;
    write_obj(&d.join("bare.obj"), &bare);
    std::fs::write(d.join("points.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
    // Two triangles on one UV triangle: every texel of it claimed twice.
    std::fs::write(d.join("overlap.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nvt 0.1 0.1\nvt 0.9 0.1\nvt 0.1 0.9\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\nf 4/1/1 5/2/1 6/3/1\n").unwrap();
    let cases: &[(&[&str], &[&str])] = &[
        (&["missing.obj", "m.obj"], &["missing.obj"]),
        (&["m.obj", "missing.obj"], &["missing.obj"]),
        (&["m.obj", "bare.obj"], &["bare.obj", "texture coordinates"]),
        (&["m.obj", "m.obj", "--size", "0"], &["--size"]),
        (&["m.obj", "m.obj", "--size", "16385"], &["--size", "16384"]),
        (&["points.obj", "m.obj"], &["points.obj", "no faces"]),
        (&["m.obj", "points.obj"], &["points.obj", "no faces"]),
        (&["m.obj", "overlap.obj"], &["overlap.obj", "overlap"]),
        (&["m.obj", "m.obj", "--samples", "0"], &["--samples"]),
        (&["m.obj", "m.obj", "--max-distance", "nan"], &["--max-distance"]),
    ];
    for (args, want) in cases {
        let mut all = args.to_vec();
        all.extend_from_slice(&["-o", "n.png"]);
        let o = common::ashlar(d, &[&["bake-normals"], &all[..]].concat());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        for w in *want {
            assert!(err.contains(w), "{args:?}: want `{w}` in {err}");
        }
        assert!(!d.join("n.png").exists(), "{args:?} left a map");
    }
    // The overlap message counts the texels: the UV triangle covers ~ 0.32 of 1024².
    let (_, _, err) = bake(d, &["m.obj", "overlap.obj", "-o", "n.png", "--size", "64"]);
    let count: usize = err.split("overlap: ").nth(1).and_then(|s| s.split(' ').next()).and_then(|n| n.parse().ok()).unwrap_or_else(|| panic!("{err}"));
    assert!((1100..1500).contains(&count), "{count}: {err}");
    // --allow-overlap bakes anyway and says how much it let through.
    let (ok, _, err) = bake(d, &["m.obj", "overlap.obj", "-o", "n.png", "--size", "64", "--allow-overlap"]);
    assert!(ok, "{err}");
    assert!(err.contains(&format!("overlap: {count} texels")), "{err}");
    assert!(d.join("n.png").exists());
}
