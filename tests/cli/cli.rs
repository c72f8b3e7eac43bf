//! The `ashlar` binary as a person or script uses it: exit codes, messages, output files.

use crate::common;

use std::path::Path;
use std::process::{Command, Output};

use common::ashlar;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn assert_ok(o: &Output) {
    assert!(o.status.success(), "{}", stderr(o));
}

/// Files in `dir`, to prove a failed run left nothing behind (not even a temp file).
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

#[test]
fn render_with_no_arguments_writes_ashlar_png() {
    let dir = tempfile::tempdir().unwrap();
    let o = ashlar(dir.path(), &["render"]);
    assert_ok(&o);
    let img = image::open(dir.path().join("ashlar.png")).unwrap();
    assert_eq!((img.width(), img.height()), (512, 512));
    assert_eq!(listing(dir.path()), ["ashlar.png"]);
}

#[test]
fn render_obj_with_size_and_samples() {
    let dir = tempfile::tempdir().unwrap();
    let obj = common::asset("cube/cube.obj");
    let out = dir.path().join("cube.png");
    let o = ashlar(dir.path(), &["render", obj.to_str().unwrap(), "-o", out.to_str().unwrap(), "--size", "64x48", "--samples", "1"]);
    assert_ok(&o);
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (64, 48));
}

#[test]
fn missing_input_exits_2_and_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let o = ashlar(dir.path(), &["render", "no-such-model.obj", "-o", "out.png"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("no-such-model.obj"), "{}", stderr(&o));
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn unknown_scene_key_exits_2_naming_key_and_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(common::asset("cube/cube.obj"), dir.path().join("cube.obj")).unwrap();
    std::fs::copy(common::asset("cube/cube.mtl"), dir.path().join("cube.mtl")).unwrap();
    std::fs::write(dir.path().join("scene.toml"), "[output]\nsize = [64, 64]\nsampels = 4\n[[object]]\nmesh = \"cube.obj\"\n").unwrap();
    let before = listing(dir.path());
    let o = ashlar(dir.path(), &["render", "scene.toml", "-o", "out.png"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("scene.toml:3") && err.contains("sampels"), "{err}");
    assert_eq!(listing(dir.path()), before, "a failed render must leave no file");
}

#[test]
fn unsupported_sample_count_leaves_no_output() {
    // Fails after the scene loads, on the device: still no file and exit 2.
    let dir = tempfile::tempdir().unwrap();
    let o = ashlar(dir.path(), &["render", "-o", "out.png", "--samples", "8", "--size", "16x16"]);
    let lavapipe_lacks_8x = o.status.code() == Some(2);
    if lavapipe_lacks_8x {
        assert!(stderr(&o).contains("MSAA"), "{}", stderr(&o));
        assert!(listing(dir.path()).is_empty());
    } else {
        // A device with 8x MSAA renders it.
        assert!(o.status.success(), "{}", stderr(&o));
    }
}

#[test]
fn bad_size_is_a_usage_error() {
    let dir = tempfile::tempdir().unwrap();
    let o = ashlar(dir.path(), &["render", "--size", "0x10"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("WxH"), "{}", stderr(&o));
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn no_vulkan_driver_exits_3_and_names_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    common::setup();
    let o = Command::new(env!("CARGO_BIN_EXE_ashlar"))
        .args(["render", "-o", "out.png"])
        .current_dir(dir.path())
        // Point the loader at a driver list that does not exist: the same as no driver installed.
        .env("VK_ICD_FILENAMES", dir.path().join("none.json"))
        .env("VK_DRIVER_FILES", dir.path().join("none.json"))
        .env_remove("ASHLAR_VALIDATION")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("mesa-vulkan-drivers"), "{}", stderr(&o));
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn info_lists_lavapipe_limits() {
    let dir = tempfile::tempdir().unwrap();
    let o = ashlar(dir.path(), &["info"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    for needle in ["api version", "max image dim", "anisotropy", "MSAA samples", "R8G8B8A8_SRGB", "blit src"] {
        assert!(out.contains(needle), "missing {needle}:\n{out}");
    }
}

#[test]
fn unknown_device_exits_3_listing_devices() {
    let dir = tempfile::tempdir().unwrap();
    let o = ashlar(dir.path(), &["render", "--device", "no-such-gpu", "-o", "x.png"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("no-such-gpu"), "{}", stderr(&o));
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn obj2json_writes_seed_output_and_refuses_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let cube = common::asset("cube/cube.obj");
    let o = ashlar(dir.path(), &["obj2json", cube.to_str().unwrap()]);
    assert_ok(&o);
    let got: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let want: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(common::asset("cube/expected.json")).unwrap()).unwrap();
    assert_eq!(got, want);

    let o = ashlar(dir.path(), &["obj2json", cube.to_str().unwrap(), "--js", "-o", "cube.js"]);
    assert_ok(&o);
    let js = std::fs::read_to_string(dir.path().join("cube.js")).unwrap();
    assert!(js.starts_with("var obj = {\n    positions : [\n        [ 1, -1, -1 ],"), "{js}");

    std::fs::write(dir.path().join("bad.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n").unwrap();
    let before = listing(dir.path());
    let o = ashlar(dir.path(), &["obj2json", "bad.obj", "-o", "bad.json"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("bad.obj:4:") && stderr(&o).contains("index 0"), "{}", stderr(&o));
    assert_eq!(listing(dir.path()), before, "no partial output");
}

#[test]
fn scene_mesh_outside_its_folder_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("scenes");
    std::fs::create_dir(&sub).unwrap();
    std::fs::copy(common::asset("cube/cube.obj"), dir.path().join("cube.obj")).unwrap();
    std::fs::write(sub.join("s.toml"), "[[object]]\nmesh = \"../cube.obj\"\n").unwrap();
    let o = ashlar(&sub, &["render", "s.toml", "-o", "out.png"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("s.toml:2") && stderr(&o).contains("--allow-outside-assets"), "{}", stderr(&o));
    let o = ashlar(&sub, &["render", "s.toml", "-o", "out.png", "--size", "32x32", "--allow-outside-assets"]);
    assert_ok(&o);
}

#[cfg(unix)]
#[test]
fn a_texture_linked_outside_the_folder_is_refused() {
    let outside = tempfile::tempdir().unwrap();
    let dir = tempfile::tempdir().unwrap();
    image::RgbaImage::from_pixel(2, 2, image::Rgba([200, 10, 10, 255])).save(outside.path().join("secret.png")).unwrap();
    std::os::unix::fs::symlink(outside.path().join("secret.png"), dir.path().join("link.png")).unwrap();
    std::fs::write(dir.path().join("s.toml"), "[output]\nsize = [8, 8]\n[[object]]\nmesh = \"quad\"\n[[object.texture]]\nsource = \"link.png\"\n").unwrap();
    let o = ashlar(dir.path(), &["render", "s.toml", "-o", "out.png"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("s.toml:5") && err.contains("symbolic link") && err.contains("secret.png"), "{err}");
    assert_eq!(listing(dir.path()), ["link.png", "s.toml"], "no output file");
    // Allowed on purpose, the same scene renders.
    let o = ashlar(dir.path(), &["render", "s.toml", "-o", "out.png", "--allow-outside-assets"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// A Z-up model framed with `--up +Z` and with `[camera] up = [0, 0, 1]` (no eye, no target)
/// gives the same image; framed Y-up, a Z-up ground is seen edge-on and looks different.
#[test]
fn z_up_models_frame_alike_from_the_flag_and_the_scene_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A wide ground in XY (Z-up) with a post along +Z.
    let obj = "v -5 -5 0\nv 5 -5 0\nv 5 5 0\nv -5 5 0\nv -0.2 -0.2 0\nv 0.2 -0.2 0\nv 0.2 -0.2 3\nv -0.2 -0.2 3\nf 1 2 3 4\nf 5 6 7 8\n";
    std::fs::write(d.join("z.obj"), obj).unwrap();
    std::fs::write(d.join("z.toml"), "[output]\nsize = [48, 32]\nsamples = 1\n[camera]\nup = [0.0, 0.0, 1.0]\n[[object]]\nmesh = \"z.obj\"\n").unwrap();
    for (args, out) in [(&["render", "z.obj", "--up", "+Z"][..], "flag.png"), (&["render", "z.toml"][..], "scene.png"), (&["render", "z.obj"][..], "y.png")] {
        let mut a = args.to_vec();
        a.extend_from_slice(&["-o", out, "--size", "48x32", "--samples", "1"]);
        assert_ok(&ashlar(d, &a));
    }
    let img = |n: &str| image::open(d.join(n)).unwrap().to_rgb8();
    assert_eq!(img("flag.png"), img("scene.png"));
    assert_ne!(img("flag.png"), img("y.png"));
    // eye without target is refused by line.
    std::fs::write(d.join("bad.toml"), "[camera]\neye = [1.0, 1.0, 1.0]\n[[object]]\nmesh = \"z.obj\"\n").unwrap();
    let o = ashlar(d, &["render", "bad.toml", "-o", "b.png"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("bad.toml:2") && stderr(&o).contains("`target` together"), "{}", stderr(&o));
}
