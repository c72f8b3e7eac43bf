//! Many scenes in one process (`render a.toml b.toml --out-dir DIR`), and what a batch refuses.

use crate::common;

use std::path::Path;
use std::process::Output;

use common::ashlar;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

fn scene(dir: &Path, name: &str, colour: [f32; 3]) {
    let body = format!(
        "[output]\nsize = [32, 24]\nsamples = 1\n[[object]]\nmesh = \"quad\"\nunlit = true\n[[object.texture]]\nsource = {{ color = [{}, {}, {}, 1.0] }}\n",
        colour[0], colour[1], colour[2]
    );
    std::fs::write(dir.join(name), body).unwrap();
}

#[test]
fn each_scene_goes_to_its_stem_in_the_out_dir() {
    let dir = tempfile::tempdir().unwrap();
    scene(dir.path(), "red.toml", [1.0, 0.0, 0.0]);
    scene(dir.path(), "green.toml", [0.0, 1.0, 0.0]);
    let o = ashlar(dir.path(), &["render", "red.toml", "green.toml", "--out-dir", "out/nested"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.path().join("out/nested");
    assert_eq!(listing(&out), ["green.png", "red.png"]);
    // Each scene is its own: the centre pixel has its own colour, at its own size.
    for (name, channel) in [("red.png", 0), ("green.png", 1)] {
        let img = image::open(out.join(name)).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (32, 24));
        let centre = img.get_pixel(16, 12).0;
        assert!(centre[channel] > 200 && centre.iter().enumerate().all(|(c, &v)| c == channel || v < 40), "{name}: {centre:?}");
    }
    assert!(stderr(&o).contains("rendered 2 of 2 scenes with 1 pipelines"), "one pipeline shared: {}", stderr(&o));
}

#[test]
fn a_failing_scene_reports_itself_and_the_rest_still_render() {
    let dir = tempfile::tempdir().unwrap();
    scene(dir.path(), "good.toml", [1.0, 1.0, 1.0]);
    std::fs::write(dir.path().join("bad.toml"), "[[object]]\nmesh = \"quad\"\nscale = 0.0\n").unwrap();
    let o = ashlar(dir.path(), &["render", "bad.toml", "good.toml", "--out-dir", "out"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("bad.toml:3") && err.contains("scale"), "{err}");
    assert_eq!(listing(&dir.path().join("out")), ["good.png"], "no partial file for the failed scene");
}

#[test]
fn duplicate_stems_and_one_output_for_many_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("a")).unwrap();
    std::fs::create_dir(dir.path().join("b")).unwrap();
    scene(&dir.path().join("a"), "s.toml", [1.0, 0.0, 0.0]);
    scene(&dir.path().join("b"), "s.toml", [0.0, 1.0, 0.0]);
    let o = ashlar(dir.path(), &["render", "a/s.toml", "b/s.toml", "--out-dir", "out"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("stems are the same"), "{}", stderr(&o));
    assert!(!dir.path().join("out").exists(), "nothing is made before the batch is checked");
    let o = ashlar(dir.path(), &["render", "a/s.toml", "b/s.toml", "-o", "one.png"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--out-dir"), "{}", stderr(&o));
    assert_eq!(listing(dir.path()), ["a", "b"]);
}

#[test]
fn an_out_dir_that_cannot_be_made_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    scene(dir.path(), "s.toml", [1.0, 0.0, 0.0]);
    std::fs::write(dir.path().join("file"), "not a folder").unwrap();
    let o = ashlar(dir.path(), &["render", "s.toml", "--out-dir", "file/out"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("file/out"), "{}", stderr(&o));
}
