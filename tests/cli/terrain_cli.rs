//! `ashlar terrain` as a script meets it: the OBJ's vertex heights are the height map's values
//! at the grid points (8- and 16-bit, the latter with no 8-bit round trip), other grids sample
//! bilinearly, a tilted plane's normals are the analytic normal, the OBJ loads back with
//! ashlar's own loader, the MTL names the ramp, and bad input exits 2 naming the flag or file
//! and leaves no file.

use crate::common;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Output;

use ashlar::asset::obj::ObjOptions;
use common::ashlar;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `ashlar terrain` in `dir` and asserts it succeeded; returns stdout.
fn terrain(dir: &Path, args: &[&str]) -> String {
    let mut all = vec!["terrain"];
    all.extend_from_slice(args);
    let o = ashlar(dir, &all);
    assert!(o.status.success(), "{all:?}: {}", stderr(&o));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn png8(path: &Path, w: u32, h: u32, values: &[u8]) {
    image::GrayImage::from_raw(w, h, values.to_vec()).unwrap().save(path).unwrap();
}

fn png16(path: &Path, w: u32, h: u32, values: &[u16]) {
    image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_raw(w, h, values.to_vec()).unwrap().save(path).unwrap();
}

/// The OBJ as written, read by this test's own parser: every `v`, `vt` and `vn`, the
/// triangles (as 0-based `v` indices, each corner checked to be `a/a/a`), and the comments.
#[derive(Debug, Default)]
struct Obj {
    v: Vec<[f32; 3]>,
    vt: Vec<[f32; 2]>,
    vn: Vec<[f32; 3]>,
    f: Vec<[usize; 3]>,
    comments: String,
    lines: Vec<String>,
}

fn read_obj(path: &Path) -> Obj {
    let text = std::fs::read_to_string(path).unwrap();
    let mut o = Obj::default();
    let nums = |rest: &[&str]| rest.iter().map(|s| s.parse::<f32>().unwrap_or_else(|_| panic!("bad number {s}"))).collect::<Vec<_>>();
    for line in text.lines() {
        o.lines.push(line.to_string());
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.first().copied() {
            Some("v") => o.v.push(nums(&words[1..]).try_into().unwrap()),
            Some("vt") => o.vt.push(nums(&words[1..]).try_into().unwrap()),
            Some("vn") => o.vn.push(nums(&words[1..]).try_into().unwrap()),
            Some("f") => {
                assert_eq!(words.len(), 4, "triangles only: {line}");
                let corner = |c: &str| {
                    let k: Vec<usize> = c.split('/').map(|x| x.parse().unwrap()).collect();
                    assert!(k.len() == 3 && k[0] == k[1] && k[1] == k[2], "corners are a/a/a: {line}");
                    k[0] - 1
                };
                o.f.push([corner(words[1]), corner(words[2]), corner(words[3])]);
            }
            Some(w) if w.starts_with('#') => {
                o.comments.push_str(line);
                o.comments.push('\n');
            }
            _ => {}
        }
    }
    assert_eq!(o.vt.len(), o.v.len(), "one vt per v");
    assert_eq!(o.vn.len(), o.v.len(), "one vn per v");
    assert!(o.f.iter().flatten().all(|&k| k < o.v.len()));
    o
}

/// |a − want| within f32 rounding of `scale`: the height is rounded to f32 once as a
/// normalised value and once more as a world height, each half an ulp.
fn close_to_scale(a: f32, want: f64, scale: f64) -> bool {
    (a as f64 - want).abs() <= scale.abs() * f32::EPSILON as f64 + 1e-30
}

/// Checks a full-resolution (one vertex per texel) OBJ against the texel values `h` (already
/// normalised, exact in f64), for a terrain of `size` at `hs`.
fn check_full_grid(obj: &Obj, w: usize, h: usize, heights: &[f64], size: [f64; 2], hs: f64) {
    assert_eq!(obj.v.len(), w * h, "one vertex per texel");
    assert_eq!(obj.f.len(), 2 * (w - 1) * (h - 1));
    for j in 0..h {
        for i in 0..w {
            let k = j * w + i;
            let [x, y, z] = obj.v[k];
            let wx = -size[0] / 2.0 + i as f64 * size[0] / (w - 1) as f64;
            let wz = -size[1] / 2.0 + j as f64 * size[1] / (h - 1) as f64;
            assert!((x as f64 - wx).abs() <= 1e-6 * size[0] && (z as f64 - wz).abs() <= 1e-6 * size[1], "texel ({i}, {j}) at {x}, {z}, want {wx}, {wz}");
            let want = heights[k] * hs;
            assert!(close_to_scale(y, want, hs), "texel ({i}, {j}): y {y}, want {want} (h {} × {hs})", heights[k]);
            let [u, v] = obj.vt[k];
            assert_eq!((u, v), (i as f32 / (w - 1) as f32, 1.0 - j as f32 / (h - 1) as f32), "vt of ({i}, {j})");
            let n = obj.vn[k];
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            assert!(n.iter().all(|c| c.is_finite()) && (len - 1.0).abs() < 1e-5 && n[1] > 0.0, "vn of ({i}, {j}): {n:?}");
        }
    }
}

/// The OBJ loads back with ashlar's own loader: same vertices, same normals.
fn check_loads_back(path: &Path, obj: &Obj) {
    let mesh = ashlar::model::load_mesh(path, &ObjOptions::default()).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(mesh.positions.len(), obj.v.len(), "the loader keeps one vertex per v/vt/vn");
    assert_eq!(mesh.triangle_count(), obj.f.len());
    assert!(mesh.normals_from_file, "the file's vn are used");
    let by_position: HashMap<[u32; 3], [f32; 3]> = obj.v.iter().zip(&obj.vn).map(|(p, n)| (p.map(f32::to_bits), *n)).collect();
    for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
        let want = by_position.get(&p.map(f32::to_bits)).unwrap_or_else(|| panic!("loaded position {p:?} is not in the file"));
        assert!((0..3).all(|c| (n[c] - want[c]).abs() < 1e-6), "normal at {p:?}: loaded {n:?}, file {want:?}");
    }
    assert_eq!(mesh.materials.iter().map(|m| m.name.as_str()).collect::<Vec<_>>(), ["terrain"]);
    assert_eq!(mesh.materials[0].diffuse, [1.0, 1.0, 1.0]);
}

#[test]
fn eight_bit_heights_are_the_texel_values_and_the_obj_loads_back() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (5usize, 4usize);
    let mut texels: Vec<u8> = (0..w * h).map(|k| ((k * 53 + 7) % 256) as u8).collect();
    texels[0] = 0;
    texels[w * h - 1] = 255;
    png8(&dir.path().join("h8.png"), w as u32, h as u32, &texels);
    let out = terrain(dir.path(), &["h8.png", "--size", "8,6", "--height-scale", "20", "-o", "t8.obj"]);
    assert!(out.contains(&format!("{} vertices, {} triangles", w * h, 2 * (w - 1) * (h - 1))), "{out}");
    let obj = read_obj(&dir.path().join("t8.obj"));
    let heights: Vec<f64> = texels.iter().map(|&v| v as f64 / 255.0).collect();
    check_full_grid(&obj, w, h, &heights, [8.0, 6.0], 20.0);
    assert!(obj.comments.contains("no skirts"), "{}", obj.comments);
    assert!(obj.lines.iter().any(|l| l == "mtllib t8.mtl") && obj.lines.iter().any(|l| l == "usemtl terrain"));
    let mtl = std::fs::read_to_string(dir.path().join("t8.mtl")).unwrap();
    assert!(mtl.contains("newmtl terrain") && mtl.contains("Kd 1 1 1"), "{mtl}");
    assert!(!mtl.contains("map_Kd"), "no ramp, no map: {mtl}");
    check_loads_back(&dir.path().join("t8.obj"), &obj);
}

#[test]
fn sixteen_bit_heights_keep_every_value_with_no_eight_bit_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (4usize, 3usize);
    let texels: Vec<u16> = vec![0, 1, 32767, 65534, 65535, 2, 257, 256, 12345, 40000, 65533, 3];
    png16(&dir.path().join("h16.png"), w as u32, h as u32, &texels);
    // At height_scale 65535 a vertex's y is the 16-bit value itself; an 8-bit round trip would
    // move 1 to 0 and 32767 to 32896, far beyond f32 rounding of 65535 (about 0.004).
    for hs in [65535.0, 1000.0, 0.5] {
        let hs_text = hs.to_string();
        terrain(dir.path(), &["h16.png", "--size", "3,2", "--height-scale", &hs_text, "-o", "t16.obj"]);
        let obj = read_obj(&dir.path().join("t16.obj"));
        let heights: Vec<f64> = texels.iter().map(|&v| v as f64 / 65535.0).collect();
        check_full_grid(&obj, w, h, &heights, [3.0, 2.0], hs);
        assert!(obj.comments.contains("16-bit"), "{}", obj.comments);
        if hs == 65535.0 {
            for (k, &v) in texels.iter().enumerate() {
                assert_eq!(obj.v[k][1].round() as u16, v, "texel {k}");
            }
        }
    }
    check_loads_back(&dir.path().join("t16.obj"), &read_obj(&dir.path().join("t16.obj")));
}

#[test]
fn non_square_and_two_by_two_height_maps() {
    let dir = tempfile::tempdir().unwrap();
    for (w, h) in [(7usize, 3usize), (3, 7), (2, 2)] {
        let texels: Vec<u16> = (0..w * h).map(|k| (k as u32 * 9973 % 65536) as u16).collect();
        png16(&dir.path().join("h.png"), w as u32, h as u32, &texels);
        terrain(dir.path(), &["h.png", "--size", "14,3", "--height-scale", "7.5", "-o", "t.obj"]);
        let obj = read_obj(&dir.path().join("t.obj"));
        let heights: Vec<f64> = texels.iter().map(|&v| v as f64 / 65535.0).collect();
        check_full_grid(&obj, w, h, &heights, [14.0, 3.0], 7.5);
        check_loads_back(&dir.path().join("t.obj"), &obj);
    }
}

#[test]
fn other_resolutions_sample_the_field_bilinearly() {
    let dir = tempfile::tempdir().unwrap();
    let texels: [u16; 9] = [0, 65535, 1000, 30000, 5, 60000, 12345, 54321, 777];
    png16(&dir.path().join("h.png"), 3, 3, &texels);
    let out = terrain(dir.path(), &["h.png", "--size", "4,4", "--height-scale", "10", "--resolution", "5", "-o", "t.obj"]);
    assert!(out.contains("25 vertices, 32 triangles"), "{out}");
    let obj = read_obj(&dir.path().join("t.obj"));
    assert_eq!(obj.v.len(), 25);
    assert!(obj.comments.contains("no skirts"), "{}", obj.comments);
    let t = |i: usize, j: usize| texels[j * 3 + i] as f64 / 65535.0;
    // Grid point (a, b) of 5 is at texel coordinates (a/2, b/2).
    for b in 0..5 {
        for a in 0..5 {
            let (x, y) = (a as f64 / 2.0, b as f64 / 2.0);
            let (i, j) = ((x.floor() as usize).min(1), (y.floor() as usize).min(1));
            let (fx, fy) = (x - i as f64, y - j as f64);
            let want = (t(i, j) * (1.0 - fx) * (1.0 - fy) + t(i + 1, j) * fx * (1.0 - fy) + t(i, j + 1) * (1.0 - fx) * fy + t(i + 1, j + 1) * fx * fy) * 10.0;
            let v = obj.v[b * 5 + a];
            assert!(close_to_scale(v[1], want, 10.0), "grid ({a}, {b}): y {} want {want}", v[1]);
            assert_eq!([v[0], v[2]], [-2.0 + a as f32, -2.0 + b as f32]);
        }
    }
    // The midpoints spelled out: between texels 0 and 1 of the top row, and the centre of
    // the top-left cell.
    assert!(close_to_scale(obj.v[1][1], (0.0 + 1.0) / 2.0 * 10.0, 10.0));
    assert!(close_to_scale(obj.v[6][1], (0.0 + 65535.0 + 30000.0 + 5.0) / 4.0 / 65535.0 * 10.0, 10.0));
    check_loads_back(&dir.path().join("t.obj"), &obj);
}

#[test]
fn a_tilted_plane_has_the_analytic_normal() {
    let dir = tempfile::tempdir().unwrap();
    // h = (8000 i + 5000 j) / 65535 on a 6 × 4 map over 10 × 6 world units at height 13.
    let (w, h) = (6usize, 4usize);
    let texels: Vec<u16> = (0..w * h).map(|k| (8000 * (k % w) + 5000 * (k / w)) as u16).collect();
    png16(&dir.path().join("plane.png"), w as u32, h as u32, &texels);
    let (sx, sz, hs) = (10.0f64, 6.0f64, 13.0f64);
    let gx = 8000.0 / 65535.0 * hs / (sx / (w - 1) as f64);
    let gz = 5000.0 / 65535.0 * hs / (sz / (h - 1) as f64);
    let len = (gx * gx + 1.0 + gz * gz).sqrt();
    let want = [-gx / len, 1.0 / len, -gz / len];
    for normals in ["central", "sobel"] {
        for resolution in [None, Some("9")] {
            let mut args = vec!["plane.png", "--size", "10,6", "--height-scale", "13", "--normals", normals, "-o", "plane.obj"];
            if let Some(r) = resolution {
                args.extend(["--resolution", r]);
            }
            terrain(dir.path(), &args);
            let obj = read_obj(&dir.path().join("plane.obj"));
            for (k, n) in obj.vn.iter().enumerate() {
                let d = (0..3).map(|c| (n[c] as f64 - want[c]).abs()).fold(0.0, f64::max);
                assert!(n.iter().all(|c| c.is_finite()) && d < 1e-4, "{normals} {resolution:?}: vertex {k} at {:?}: vn {n:?}, want {want:?}", obj.v[k]);
            }
            assert!(obj.comments.contains(&format!("normals {normals}")), "{}", obj.comments);
        }
    }
}

#[test]
fn the_ramp_is_named_by_the_mtl_and_copied_beside_the_obj() {
    let dir = tempfile::tempdir().unwrap();
    let ramps = dir.path().join("ramps");
    std::fs::create_dir(&ramps).unwrap();
    image::RgbImage::from_fn(16, 1, |x, _| image::Rgb([x as u8 * 16, 128, 255 - x as u8 * 16])).save(ramps.join("ramp.png")).unwrap();
    png8(&dir.path().join("h.png"), 3, 2, &[0, 50, 100, 150, 200, 250]);
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    terrain(dir.path(), &["h.png", "--size", "1,1", "--height-scale", "1", "--ramp", "ramps/ramp.png", "-o", "out/t.obj"]);
    let mtl = std::fs::read_to_string(out.join("t.mtl")).unwrap();
    assert!(mtl.lines().any(|l| l == "map_Kd ramp.png"), "{mtl}");
    assert!(mtl.contains("height ramp"), "the MTL says the map is a height ramp: {mtl}");
    assert_eq!(std::fs::read(out.join("ramp.png")).unwrap(), std::fs::read(ramps.join("ramp.png")).unwrap(), "copied beside the OBJ");
    let mesh = ashlar::model::load_mesh(&out.join("t.obj"), &ObjOptions::default()).unwrap();
    assert_eq!(mesh.materials[0].name, "terrain");
    assert!(!mesh.materials[0].units.is_empty(), "the loader finds the ramp as a texture");
    // A ramp already beside the OBJ is used where it is.
    terrain(&out, &["../h.png", "--size", "1,1", "--height-scale", "1", "--ramp", "ramp.png", "-o", "u.obj"]);
    assert!(std::fs::read_to_string(out.join("u.mtl")).unwrap().contains("map_Kd ramp.png"));
}

/// Each bad input exits 2, names `what` on stderr, and leaves nothing but the inputs.
#[test]
fn bad_input_exits_2_naming_the_flag_or_file_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    png8(&d.join("ok.png"), 3, 3, &[0, 1, 2, 3, 4, 5, 6, 7, 8]);
    png8(&d.join("thin.png"), 1, 5, &[0, 1, 2, 3, 4]);
    png8(&d.join("flat.png"), 5, 1, &[0, 1, 2, 3, 4]);
    std::fs::write(d.join("text.png"), "not an image\n").unwrap();
    png8(&d.join("wide.png"), 8194, 2, &vec![7; 8194 * 2]);
    let inputs: Vec<PathBuf> = ["ok.png", "thin.png", "flat.png", "text.png", "wide.png"].iter().map(|n| d.join(n)).collect();
    let base = |h: &'static str| vec![h, "--size", "4,4", "--height-scale", "2"];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (base("text.png"), "text.png"),
        (base("thin.png"), "thin.png"),
        (base("flat.png"), "flat.png"),
        (base("missing.png"), "missing.png"),
        (base("wide.png"), "wide.png"),
        (vec!["ok.png", "--size", "0,4", "--height-scale", "2"], "--size"),
        (vec!["ok.png", "--size", "4,-1", "--height-scale", "2"], "--size"),
        (vec!["ok.png", "--size", "inf,4", "--height-scale", "2"], "--size"),
        (vec!["ok.png", "--size", "nan,4", "--height-scale", "2"], "--size"),
        (vec!["ok.png", "--size", "4", "--height-scale", "2"], "--size"),
        (vec!["ok.png", "--size", "4,4", "--height-scale", "nan"], "--height-scale"),
        (vec!["ok.png", "--size", "4,4", "--height-scale", "inf"], "--height-scale"),
        (vec!["ok.png", "--size", "4,4", "--height-scale", "-inf"], "--height-scale"),
        ([base("ok.png"), vec!["--resolution", "1"]].concat(), "--resolution"),
        ([base("ok.png"), vec!["--resolution", "0"]].concat(), "--resolution"),
        ([base("ok.png"), vec!["--resolution", "-4"]].concat(), "--resolution"),
        ([base("ok.png"), vec!["--resolution", "8194"]].concat(), "--resolution"),
        ([base("ok.png"), vec!["--resolution", "x"]].concat(), "--resolution"),
        ([base("ok.png"), vec!["--ramp", "nope.png"]].concat(), "nope.png"),
        ([base("ok.png"), vec!["--ramp", "text.png"]].concat(), "--ramp"),
        ([base("ok.png"), vec!["--pixel-error", "1"]].concat(), "--camera"),
        ([base("ok.png"), vec!["--camera", "1,2,3"]].concat(), "--camera"),
        ([base("ok.png"), vec!["--camera", "1,2,3,1,2,3"]].concat(), "--camera"),
        ([base("ok.png"), vec!["--camera", "0,5,9,0,0,0", "--pixel-error", "0"]].concat(), "--pixel-error"),
        ([base("ok.png"), vec!["--camera", "0,5,9,0,0,0", "--pixel-error", "nan"]].concat(), "--pixel-error"),
        ([base("ok.png"), vec!["--camera", "0,5,9,0,0,0", "--resolution", "5"]].concat(), "--resolution"),
    ];
    for (args, what) in &cases {
        for out in ["t.obj", "t.txt"] {
            let mut all = vec!["terrain"];
            all.extend_from_slice(args);
            all.extend(["-o", out]);
            let o = ashlar(d, &all);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{all:?}: {err}");
            // With a .txt output the -o check may be what fails first; either names a culprit.
            if out == "t.obj" {
                assert!(err.contains(what), "{all:?}: stderr should name {what}: {err}");
            }
            let mut left: Vec<PathBuf> = std::fs::read_dir(d).unwrap().map(|e| e.unwrap().path()).collect();
            left.sort();
            let mut want = inputs.clone();
            want.sort();
            assert_eq!(left, want, "{all:?} left files behind");
        }
    }
    // The wide map is fine as a smaller grid.
    let o = ashlar(d, &["terrain", "wide.png", "--size", "4,4", "--height-scale", "2", "--resolution", "3", "-o", "w.obj"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = ashlar(d, &["terrain", "ok.png", "--size", "4,4", "--height-scale", "2", "-o", "t.mtl"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("-o"), "{}", stderr(&o));
}

/// A smooth 16-bit field of `n` × `n` texels: hills of about a tenth of the span.
fn hills(n: usize) -> Vec<u16> {
    (0..n * n)
        .map(|k| {
            let (i, j) = ((k % n) as f64, (k / n) as f64);
            let v = 32767.0 + 20000.0 * (i * 0.07).sin() * (j * 0.05).cos() + 8000.0 * (i * 0.31 + j * 0.23).sin();
            v.round().clamp(0.0, 65535.0) as u16
        })
        .collect()
}

#[test]
fn pixel_error_writes_the_level_of_detail_with_skirts() {
    let dir = tempfile::tempdir().unwrap();
    let n = 257usize;
    let texels = hills(n);
    png16(&dir.path().join("hills.png"), n as u32, n as u32, &texels);
    let full = 2 * (n - 1) * (n - 1);
    let field = |x: f32, z: f32| -> Option<f64> {
        // The texel a vertex stands on: LOD vertices are lattice points, which are texels.
        let (fi, fj) = ((x as f64 + 50.0) / 100.0 * (n - 1) as f64, (z as f64 + 50.0) / 100.0 * (n - 1) as f64);
        let (i, j) = (fi.round(), fj.round());
        ((fi - i).abs() < 1e-3 && (fj - j).abs() < 1e-3).then(|| texels[j as usize * n + i as usize] as f64 / 65535.0 * 10.0)
    };
    // Far away: much coarser than the full grid. Near and low: finer patches beside coarse
    // ones, so skirts.
    for (camera, pixel_error, coarse) in [("0,300,400,0,0,0", "1", true), ("0,6,55,0,0,0", "0.5", false)] {
        let out = terrain(dir.path(), &["hills.png", "--size", "100,100", "--height-scale", "10", "--camera", camera, "--pixel-error", pixel_error, "-o", "lod.obj"]);
        assert!(out.contains("level of detail") && out.contains(&format!("against {full} for the full grid")), "{out}");
        let obj = read_obj(&dir.path().join("lod.obj"));
        assert!(obj.comments.contains("skirts included"), "the header says skirts are included: {}", obj.comments);
        assert!(obj.comments.contains(&format!("pixel error {pixel_error}")), "{}", obj.comments);
        assert!(!obj.f.is_empty());
        if coarse {
            assert!(obj.f.len() * 2 < full, "{camera}: {} triangles, full grid {full}", obj.f.len());
        }
        let mut on_surface = 0;
        for (k, v) in obj.v.iter().enumerate() {
            let h = field(v[0], v[2]).unwrap_or_else(|| panic!("vertex {k} at {v:?} is not on a texel"));
            assert!(v[1] as f64 <= h + 1e-5, "vertex {k} at {v:?} is above the field ({h})");
            if close_to_scale(v[1], h, 10.0) {
                on_surface += 1;
            }
            assert!(obj.vn[k].iter().all(|c| c.is_finite()), "vn {k}: {:?}", obj.vn[k]);
        }
        let skirts: usize = out.split(" of them skirts").next().and_then(|s| s.rsplit('(').next()).and_then(|s| s.trim().parse().ok()).unwrap_or_else(|| panic!("{out}"));
        assert!(on_surface * 2 > obj.v.len(), "most vertices are the field's own heights: {on_surface} of {}", obj.v.len());
        if !coarse {
            assert!(skirts > 0, "near the surface, patches of different levels meet: {out}");
        }
        check_loads_back(&dir.path().join("lod.obj"), &obj);
    }
}
