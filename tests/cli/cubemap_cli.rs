//! `ashlar cubemap` and environment sources as a person or script meets them: what is written,
//! and bad input that exits 2 naming the file, leaving no output behind.

use crate::common;

use std::path::Path;
use std::process::Output;

use common::ashlar;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn solid(path: &Path, w: u32, h: u32) {
    image::RgbaImage::from_pixel(w, h, image::Rgba([200, 100, 50, 255])).save(path).unwrap();
}

fn write_faces(dir: &Path, sizes: [(u32, u32); 6]) {
    for (stem, (w, h)) in ["px", "nx", "py", "ny", "pz", "nz"].iter().zip(sizes) {
        solid(&dir.join(format!("{stem}.png")), w, h);
    }
}

/// Renders a skybox scene of `source` in `dir` to out.png; returns the run.
fn render_sky(dir: &Path, source: &str, extra: &str) -> Output {
    let text = format!("[output]\nsize = [16, 16]\n[environment]\nsource = {source}\n{extra}\n");
    std::fs::write(dir.join("sky.toml"), text).unwrap();
    ashlar(dir, &["render", "sky.toml", "-o", "out.png"])
}

fn assert_bad(o: &Output, names: &str, says: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(names), "the message must name {names}: {err}");
    assert!(err.contains(says), "the message must say `{says}`: {err}");
}

const FACES: &str = r#"{ faces = ["px.png", "nx.png", "py.png", "ny.png", "pz.png", "nz.png"] }"#;

#[test]
fn bad_environment_sources_exit_2_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut sizes = [(8, 8); 6];
    sizes[3] = (4, 4);
    write_faces(d, sizes);
    assert_bad(&render_sky(d, FACES, ""), "ny.png", "8");
    sizes[3] = (8, 6);
    write_faces(d, sizes);
    assert_bad(&render_sky(d, FACES, ""), "ny.png", "square");
    assert_bad(&render_sky(d, r#"{ faces = ["px.png", "nx.png", "py.png", "ny.png", "pz.png"] }"#, ""), "sky.toml", "six");
    solid(&d.join("cross.png"), 50, 30);
    assert_bad(&render_sky(d, r#"{ cross = "cross.png" }"#, ""), "cross.png", "4:3");
    solid(&d.join("wide.png"), 300, 100);
    assert_bad(&render_sky(d, "\"wide.png\"", ""), "wide.png", "2:1");
    solid(&d.join("equi.png"), 64, 32);
    assert_bad(&render_sky(d, "\"equi.png\"", "size = 40000"), "sky.toml:5", "40000");
    assert!(!d.join("out.png").exists(), "no output after a failed render");
    // Within 1% of 2:1 is a warning, and the render goes on.
    solid(&d.join("nearly.png"), 201, 100);
    let o = render_sky(d, "\"nearly.png\"", "");
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("nearly.png"), "the warning names the file: {}", stderr(&o));
}

#[test]
fn cubemap_writes_a_cross_faces_and_levels() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let hdri = common::asset("hdri/courtyard.exr");
    let hdri = hdri.to_str().unwrap();
    let o = ashlar(d, &["cubemap", hdri, "-o", "cross.exr", "--size", "32", "--levels"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let cross = image::open(d.join("cross.exr")).unwrap();
    assert_eq!((cross.width(), cross.height()), (128, 96));
    assert!(matches!(cross, image::DynamicImage::ImageRgba32F(_)), "HDR is written as float EXR");
    for (level, side) in [(1, 16), (5, 1)] {
        let l = image::open(d.join(format!("cross-{level}.exr"))).unwrap();
        assert_eq!((l.width(), l.height()), (4 * side, 3 * side), "level {level}");
    }
    assert!(!d.join("cross-6.exr").exists(), "32 has six levels, 0..=5");
    let o = ashlar(d, &["cubemap", "test-pattern:16", "-o", "faces", "--format", "faces"]);
    assert!(o.status.success(), "{}", stderr(&o));
    for stem in ["px", "nx", "py", "ny", "pz", "nz"] {
        let f = image::open(d.join("faces").join(format!("{stem}.png"))).unwrap();
        assert_eq!((f.width(), f.height()), (16, 16));
        assert!(matches!(f, image::DynamicImage::ImageRgba8(_)), "8-bit is written as 8-bit PNG");
    }
    // The faces read back as a source make the same cube: px.png round-trips exactly.
    let o = ashlar(d, &["cubemap", "faces", "-o", "again.png"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let again = image::open(d.join("again.png")).unwrap().to_rgba8();
    let px = image::open(d.join("faces/px.png")).unwrap().to_rgba8();
    for y in 0..16 {
        for x in 0..16 {
            assert_eq!(again.get_pixel(32 + x, 16 + y), px.get_pixel(x, y), "px at ({x}, {y}) in the cross");
        }
    }
    // An 8-bit source is not written as EXR, nor HDR as PNG: exit 2, nothing written.
    let o = ashlar(d, &["cubemap", hdri, "-o", "x.png"]);
    assert_bad(&o, "x.png", "EXR");
    assert!(!d.join("x.png").exists());
    let o = ashlar(d, &["cubemap", hdri, "-o", "big.exr", "--size", "40000"]);
    assert_bad(&o, "courtyard.exr", "40000");
}
