//! Trust, as a careless or hostile user tests it: no command writes over a file it reads, a
//! failed command leaves nothing and replaces nothing, and no file outside the model's folder
//! is read, even through a link swapped while the command runs or a FIFO in a file's place.

use crate::common;

use std::path::Path;
use std::process::Output;
use std::time::Duration;

use common::ashlar;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn refused(o: &Output, names: &str) {
    assert_eq!(o.status.code(), Some(2), "{}", stderr(o));
    assert!(stderr(o).contains(names), "the message names {names}: {}", stderr(o));
}

/// Every file under `dir` with its bytes, to prove a refused command changed nothing.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            let name = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
            if p.is_dir() && !p.is_symlink() {
                v.push((format!("{name}/"), Vec::new()));
                stack.push(p);
            } else {
                v.push((name, std::fs::read(&p).unwrap_or_default()));
            }
        }
    }
    v.sort();
    v
}

fn png(path: &Path, rgb: [u8; 3]) {
    image::RgbImage::from_pixel(4, 4, image::Rgb(rgb)).save(path).unwrap();
}

/// A textured quad scene reading `tex`, unlit so the texture's colour is the pixel's.
fn textured_scene(tex: &str) -> String {
    format!("[output]\nsize = [16, 16]\nsamples = 1\n[[object]]\nmesh = \"quad\"\nunlit = true\n[[object.texture]]\nsource = \"{tex}\"\n")
}

#[test]
fn render_refuses_to_write_over_its_own_scene_file() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("s.toml"), textured_scene("t.png")).unwrap();
    png(&d.path().join("t.png"), [0, 200, 0]);
    let before = snapshot(d.path());
    refused(&ashlar(d.path(), &["render", "s.toml", "-o", "s.toml"]), "s.toml");
    assert_eq!(snapshot(d.path()), before);
}

#[test]
fn the_default_output_name_never_replaces_the_scenes_texture() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("wood.toml"), textured_scene("wood.png")).unwrap();
    png(&d.path().join("wood.png"), [150, 100, 50]);
    let before = snapshot(d.path());
    refused(&ashlar(d.path(), &["render", "wood.toml"]), "wood.png");
    refused(&ashlar(d.path(), &["render", "wood.toml", "--out-dir", "."]), "wood.png");
    assert_eq!(snapshot(d.path()), before);
    assert!(ashlar(d.path(), &["render", "wood.toml", "-o", "render.png"]).status.success());
}

#[test]
fn a_batch_never_replaces_a_texture_that_another_scene_reads() {
    let d = tempfile::tempdir().unwrap();
    // a.toml's render would be a.png; b.toml reads a texture named a.png.
    std::fs::write(d.path().join("a.toml"), textured_scene("t.png")).unwrap();
    std::fs::write(d.path().join("b.toml"), textured_scene("a.png")).unwrap();
    png(&d.path().join("t.png"), [0, 200, 0]);
    png(&d.path().join("a.png"), [0, 0, 200]);
    let before = snapshot(d.path());
    refused(&ashlar(d.path(), &["render", "a.toml", "b.toml", "--out-dir", "."]), "a.png");
    assert_eq!(snapshot(d.path()), before);
}

#[test]
fn render_refuses_a_reference_that_is_its_own_output() {
    let d = tempfile::tempdir().unwrap();
    png(&d.path().join("ref.png"), [1, 2, 3]);
    let before = snapshot(d.path());
    refused(&ashlar(d.path(), &["render", "-o", "ref.png", "--reference", "ref.png"]), "ref.png");
    assert_eq!(snapshot(d.path()), before);
}

#[test]
fn cubemap_refuses_its_own_input_and_leaves_nothing_when_a_later_level_fails() {
    let d = tempfile::tempdir().unwrap();
    image::RgbImage::from_fn(32, 16, |x, _| image::Rgb([x as u8 * 8, 0, 0])).save(d.path().join("self.png")).unwrap();
    let before = snapshot(d.path());
    refused(&ashlar(d.path(), &["cubemap", "self.png", "-o", "self.png"]), "self.png");
    assert_eq!(snapshot(d.path()), before);

    // A cross's level 1 cannot be written (a folder holds its name): level 0 must not land.
    std::fs::create_dir(d.path().join("x-1.png")).unwrap();
    let before = snapshot(d.path());
    let o = ashlar(d.path(), &["cubemap", "self.png", "-o", "x.png", "--levels"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(snapshot(d.path()), before, "no level, no temporary");

    // Faces: level 1's folder is a file, so the faces of level 0 must not land either.
    std::fs::create_dir(d.path().join("lvf")).unwrap();
    std::fs::write(d.path().join("lvf/1"), b"in the way").unwrap();
    let before = snapshot(d.path());
    let o = ashlar(d.path(), &["cubemap", "self.png", "-o", "lvf", "--format", "faces", "--levels"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(snapshot(d.path()), before);
    // With the way clear, every level lands.
    std::fs::remove_file(d.path().join("lvf/1")).unwrap();
    let o = ashlar(d.path(), &["cubemap", "self.png", "-o", "lvf", "--format", "faces", "--levels"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.path().join("lvf/px.png").is_file() && d.path().join("lvf/1/nz.png").is_file());
}

/// HIGH, a quad with UVs, and LOW, the same quad without, for bake-normals.
fn bake_inputs(d: &Path) {
    let quad = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n";
    std::fs::write(d.join("high.obj"), format!("{quad}vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n")).unwrap();
    std::fs::write(d.join("low.obj"), format!("{quad}vn 0 0 1\nf 1//1 2//1 3//1\nf 1//1 3//1 4//1\n")).unwrap();
    std::fs::write(d.join("U.obj"), b"# an earlier unwrap, to be kept\n").unwrap();
}

#[test]
fn bake_normals_writes_no_unwrap_before_every_check_and_never_over_an_input() {
    let d = tempfile::tempdir().unwrap();
    bake_inputs(d.path());
    std::fs::create_dir(d.path().join("dir.png")).unwrap();
    let before = snapshot(d.path());
    let base = ["high.obj", "low.obj", "--size", "16"];
    let cases: [(&[&str], &str); 7] = [
        (&["--unwrap", "U.obj", "-o", "n.png", "--samples", "0"], "--samples"),
        (&["--unwrap", "U.obj", "-o", "n.png", "--max-distance", "0"], "--max-distance"),
        (&["--unwrap", "U.obj", "-o", "n.png", "--max-distance", "NaN"], "--max-distance"),
        (&["--unwrap", "U.obj", "-o", "dir.png"], "dir.png"),
        (&["--unwrap", "high.obj", "-o", "n.png", "--samples", "0"], "--samples"),
        (&["--unwrap", "low.obj", "-o", "n.png"], "low.obj"),
        (&["--unwrap", "same.png", "-o", "same.png"], "same.png"),
    ];
    for (extra, names) in cases {
        let args: Vec<&str> = ["bake-normals"].iter().chain(&base).chain(extra).copied().collect();
        refused(&ashlar(d.path(), &args), names);
        assert_eq!(snapshot(d.path()), before, "{extra:?} changed nothing");
    }
    refused(&ashlar(d.path(), &["bake-normals", "high.obj", "low.obj", "--unwrap", "high.obj", "-o", "n.png"]), "high.obj");
    assert_eq!(snapshot(d.path()), before);
    // A bake that succeeds writes both, together.
    let o = ashlar(d.path(), &["bake-normals", "high.obj", "low.obj", "--size", "16", "--unwrap", "U.obj", "-o", "n.png"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read_to_string(d.path().join("U.obj")).unwrap().contains("vt "));
    assert!(d.path().join("n.png").is_file());
}

#[test]
fn terrain_never_copies_its_ramp_over_an_input_or_an_unnamed_file() {
    let d = tempfile::tempdir().unwrap();
    std::fs::create_dir(d.path().join("ramps")).unwrap();
    image::GrayImage::from_fn(4, 4, |x, y| image::Luma([(x * 40 + y * 10) as u8])).save(d.path().join("h.png")).unwrap();
    png(&d.path().join("ramps/h.png"), [9, 9, 9]);
    let t = |args: &[&str]| {
        let all: Vec<&str> = ["terrain", "h.png", "--size", "1,1", "--height-scale", "1"].iter().chain(args).copied().collect();
        ashlar(d.path(), &all)
    };
    let before = snapshot(d.path());
    // The ramp would be copied as ./h.png: the height map itself.
    refused(&t(&["--ramp", "ramps/h.png", "-o", "t.obj"]), "h.png");
    assert_eq!(snapshot(d.path()), before);
    // A failed OBJ write (a folder holds its name) leaves neither the MTL nor the ramp copy.
    std::fs::create_dir_all(d.path().join("out/t.obj")).unwrap();
    let before = snapshot(d.path());
    assert_eq!(t(&["--ramp", "ramps/h.png", "-o", "out/t.obj"]).status.code(), Some(2));
    assert_eq!(snapshot(d.path()), before);
    // An unrelated, different file where the copy would go is refused, not replaced.
    std::fs::remove_dir(d.path().join("out/t.obj")).unwrap();
    std::fs::write(d.path().join("out/h.png"), b"someone else's").unwrap();
    let before = snapshot(d.path());
    refused(&t(&["--ramp", "ramps/h.png", "-o", "out/t.obj"]), "out/h.png");
    assert_eq!(snapshot(d.path()), before);
    // The same copy already there (a rerun) is fine.
    std::fs::copy(d.path().join("ramps/h.png"), d.path().join("out/h.png")).unwrap();
    assert!(t(&["--ramp", "ramps/h.png", "-o", "out/t.obj"]).status.success());
    assert!(d.path().join("out/t.obj").is_file() && d.path().join("out/t.mtl").is_file());
}

#[test]
fn simplify_never_replaces_an_unnamed_mtl_and_leaves_nothing_on_failure() {
    let d = tempfile::tempdir().unwrap();
    let grid: String = (0..5).flat_map(|j| (0..5).map(move |i| format!("v {i} {j} 0\nvt {} {}\n", i as f32 / 4.0, j as f32 / 4.0))).collect();
    let faces: String = (0..4)
        .flat_map(|j| (0..4).map(move |i| (1 + i + 5 * j, 2 + i + 5 * j, 7 + i + 5 * j, 6 + i + 5 * j)))
        .map(|(a, b, c, e)| format!("f {a}/{a} {b}/{b} {c}/{c}\nf {a}/{a} {c}/{c} {e}/{e}\n"))
        .collect();
    std::fs::write(d.path().join("m.obj"), format!("mtllib m.mtl\n{grid}usemtl grey\n{faces}")).unwrap();
    std::fs::write(d.path().join("m.mtl"), "newmtl grey\nKd 0.5 0.5 0.5\n").unwrap();
    std::fs::create_dir(d.path().join("o")).unwrap();
    std::fs::write(d.path().join("o/m.mtl"), "newmtl mine\nKd 1 0 0\n").unwrap();
    let before = snapshot(d.path());
    refused(&ashlar(d.path(), &["simplify", "m.obj", "-o", "o/s.obj", "--ratio", "0.5"]), "o/m.mtl");
    assert_eq!(snapshot(d.path()), before);
    refused(&ashlar(d.path(), &["simplify", "m.obj", "-o", "m.obj", "--ratio", "0.5"]), "m.obj");
    assert_eq!(snapshot(d.path()), before);
    // A failed OBJ write leaves no MTL copy.
    std::fs::remove_file(d.path().join("o/m.mtl")).unwrap();
    std::fs::create_dir(d.path().join("o/s.obj")).unwrap();
    let before = snapshot(d.path());
    assert_eq!(ashlar(d.path(), &["simplify", "m.obj", "-o", "o/s.obj", "--ratio", "0.5"]).status.code(), Some(2));
    assert_eq!(snapshot(d.path()), before);
}

#[test]
fn obj2json_and_diff_refuse_outputs_that_are_inputs() {
    let d = tempfile::tempdir().unwrap();
    common::quad_obj(d.path(), "m");
    std::fs::write(d.path().join("q.mtl"), "newmtl m\nKd 1 1 1\n").unwrap();
    png(&d.path().join("a.png"), [1, 2, 3]);
    png(&d.path().join("b.png"), [4, 5, 6]);
    let before = snapshot(d.path());
    refused(&ashlar(d.path(), &["obj2json", "q.obj", "-o", "q.mtl"]), "q.mtl");
    refused(&ashlar(d.path(), &["obj2json", "q.obj", "-o", "q.obj"]), "q.obj");
    refused(&ashlar(d.path(), &["diff", "a.png", "b.png", "--diff-image", "a.png"]), "a.png");
    refused(&ashlar(d.path(), &["diff", "a.png", "b.png", "--triptych", "b.png"]), "b.png");
    refused(&ashlar(d.path(), &["diff", "a.png", "b.png", "--report", "r.html"]), "--dir");
    std::fs::create_dir(d.path().join("e")).unwrap();
    std::fs::create_dir(d.path().join("f")).unwrap();
    let before_dirs = snapshot(d.path());
    refused(&ashlar(d.path(), &["diff", "--dir", "e", "f", "--report", "r.txt"]), "r.txt");
    assert_eq!(snapshot(d.path()), before_dirs);
    std::fs::remove_dir(d.path().join("e")).unwrap();
    std::fs::remove_dir(d.path().join("f")).unwrap();
    assert_eq!(snapshot(d.path()), before);
}

#[cfg(unix)]
#[test]
fn a_cube_face_linked_out_of_its_folder_is_refused() {
    let outside = tempfile::tempdir().unwrap();
    let d = tempfile::tempdir().unwrap();
    let faces = d.path().join("faces");
    std::fs::create_dir(&faces).unwrap();
    for f in ["nx", "py", "ny", "pz", "nz"] {
        png(&faces.join(format!("{f}.png")), [10, 10, 10]);
    }
    png(&outside.path().join("secret.png"), [250, 0, 0]);
    std::os::unix::fs::symlink(outside.path().join("secret.png"), faces.join("px.png")).unwrap();
    refused(&ashlar(d.path(), &["cubemap", "faces", "-o", "x.png"]), "px.png");
    assert!(!d.path().join("x.png").exists());
    let o = ashlar(d.path(), &["cubemap", "faces", "-o", "x.png", "--allow-outside-assets"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[cfg(unix)]
#[test]
fn an_mtl_linked_outside_is_refused_by_every_command_that_reads_obj() {
    let outside = tempfile::tempdir().unwrap();
    let d = tempfile::tempdir().unwrap();
    common::quad_obj(d.path(), "m");
    std::fs::write(outside.path().join("q.mtl"), "newmtl m\nKd 1 0 0\n").unwrap();
    std::os::unix::fs::symlink(outside.path().join("q.mtl"), d.path().join("q.mtl")).unwrap();
    for args in [
        vec!["obj2json", "q.obj"],
        vec!["render", "q.obj", "-o", "out.png"],
        vec!["simplify", "q.obj", "-o", "s.obj", "--ratio", "0.5"],
        vec!["bake-normals", "q.obj", "q.obj", "--size", "8", "-o", "n.png"],
    ] {
        refused(&ashlar(d.path(), &args), "q.mtl");
    }
}

/// A texture name that a background thread keeps pointing inside and outside the folder:
/// every render either refuses it or shows the inside texture, never the outside one.
#[cfg(unix)]
#[test]
fn a_link_swapped_during_a_render_never_shows_the_outside_file() {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    let root = tempfile::tempdir().unwrap();
    let (d, outside) = (root.path().join("model"), root.path().join("outside"));
    std::fs::create_dir_all(&d).unwrap();
    std::fs::create_dir_all(&outside).unwrap();
    png(&d.join("inside.png"), [0, 255, 0]);
    png(&outside.join("secret.png"), [255, 0, 0]);
    std::fs::write(d.join("s.toml"), textured_scene("t.png")).unwrap();
    std::os::unix::fs::symlink("inside.png", d.join("t.png")).unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let swapper = {
        let (stop, d) = (stop.clone(), d.clone());
        std::thread::spawn(move || {
            let mut n = 0u64;
            while !stop.load(Ordering::Relaxed) {
                // rename is atomic: t.png always exists, pointing one way or the other.
                let target = if n % 2 == 0 { "../outside/secret.png" } else { "inside.png" };
                let tmp = d.join(format!("t.{n}.tmp"));
                std::os::unix::fs::symlink(target, &tmp).unwrap();
                std::fs::rename(&tmp, d.join("t.png")).unwrap();
                n += 1;
            }
            n
        })
    };
    let (mut shown, mut refusals) = (0, 0);
    for i in 0..16 {
        let out = format!("out{i}.png");
        let o = ashlar(&d, &["render", "s.toml", "-o", &out]);
        match o.status.code() {
            Some(0) => {
                let img = image::open(d.join(&out)).unwrap().to_rgb8();
                let c = img.get_pixel(8, 8);
                assert!(c[0] < 50 && c[1] > 200, "render {i} shows {c:?}, not the inside texture");
                shown += 1;
            }
            Some(2) => refusals += 1,
            code => panic!("render {i}: exit {code:?}: {}", stderr(&o)),
        }
    }
    stop.store(true, Ordering::Relaxed);
    let swaps = swapper.join().unwrap();
    assert!(swaps > 16, "the link was swapped during the renders ({swaps} swaps)");
    eprintln!("{shown} renders showed the inside texture, {refusals} were refused, over {swaps} swaps");
}

/// Runs ashlar, failing if it has not finished within `limit` (a FIFO must not hang it).
#[cfg(unix)]
fn within(dir: &Path, args: &[&str], limit: Duration) -> Output {
    let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    common::ashlar_within(dir, &args, limit).unwrap_or_else(|e| panic!("{e}"))
}

#[cfg(unix)]
#[test]
fn a_fifo_in_a_files_place_is_refused_not_waited_on() {
    let d = tempfile::tempdir().unwrap();
    for name in ["f.toml", "f.png", "f.obj", "h.png"] {
        let st = std::process::Command::new("mkfifo").arg(d.path().join(name)).status().unwrap();
        assert!(st.success());
    }
    std::fs::write(d.path().join("s.toml"), textured_scene("f.png")).unwrap();
    let limit = Duration::from_secs(30);
    for (args, names) in [
        (vec!["render", "f.toml", "-o", "o.png"], "f.toml"),
        (vec!["render", "s.toml", "-o", "o.png"], "f.png"),
        (vec!["render", "f.obj", "-o", "o.png"], "f.obj"),
        (vec!["cubemap", "f.png", "-o", "o.png"], "f.png"),
        (vec!["terrain", "h.png", "--size", "1,1", "--height-scale", "1", "-o", "t.obj"], "h.png"),
        (vec!["obj2json", "f.obj"], "f.obj"),
    ] {
        refused(&within(d.path(), &args, limit), names);
    }
    // A folder where a file is expected is called a folder, not "not found".
    std::fs::create_dir(d.path().join("sky.png")).unwrap();
    std::fs::write(d.path().join("e.toml"), "[environment]\nsource = \"sky.png\"\n").unwrap();
    let o = ashlar(d.path(), &["render", "e.toml", "-o", "o.png"]);
    refused(&o, "folder");
}
