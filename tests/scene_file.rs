//! The TOML scene format: the issue's example parses, and bad files say where and what.

mod common;

use std::path::Path;

use ashlar::model::Scene;

fn write_scene(dir: &Path, toml: &str) -> std::path::PathBuf {
    for f in ["cube.obj", "cube.mtl"] {
        std::fs::copy(common::asset(&format!("cube/{f}")), dir.join(f)).unwrap();
    }
    let p = dir.join("scene.toml");
    std::fs::write(&p, toml).unwrap();
    p
}

const EXAMPLE: &str = r#"[output]
size = [512, 512]
samples = 4
background = [0.05, 0.05, 0.08]
[camera]
eye = [3.0, 2.5, 4.0]
target = [0.0, 0.0, 0.0]
fov_y = 45.0
[[light]]
direction = [-0.4, -1.0, -0.6]
color = [1.0, 1.0, 1.0]
[[object]]
mesh = "cube.obj"     # relative to the scene file
"#;

#[test]
fn the_first_scene_format_parses() {
    let dir = tempfile::tempdir().unwrap();
    let s = Scene::load(&write_scene(dir.path(), EXAMPLE)).unwrap();
    assert_eq!(s.output.size, [512, 512]);
    assert_eq!(s.output.samples, 4);
    let cam = s.camera.unwrap();
    assert_eq!(cam.eye.to_array(), [3.0, 2.5, 4.0]);
    assert_eq!(s.lights.len(), 1);
    assert_eq!(s.objects.len(), 1);
    assert_eq!(s.objects[0].mesh.ranges.len(), 2, "two materials, two draw ranges");
}

#[test]
fn the_example_scene_renders_to_golden() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = Scene::load(&write_scene(dir.path(), EXAMPLE)).unwrap();
    s.output.size = [256, 256];
    let ctx = common::context(None);
    let (frame, _) = ashlar::render::render(&ctx, &s).unwrap();
    common::golden::check("scene-example-256", &frame);
    common::finish(ctx);
}

fn error_of(toml: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    Scene::load(&write_scene(dir.path(), toml)).unwrap_err().to_string()
}

#[test]
fn unknown_keys_name_key_and_line() {
    let e = error_of("[output]\nsize = [8, 8]\n\n[camera]\neye = [1.0, 1.0, 1.0]\ntarget = [0.0, 0.0, 0.0]\nfov = 45.0\n");
    assert!(e.contains("scene.toml:7") && e.contains("fov"), "{e}");
    let e = error_of("colour = 1\n[[object]]\nmesh = \"cube.obj\"\n");
    assert!(e.contains("scene.toml:1") && e.contains("colour"), "{e}");
}

#[test]
fn bad_values_name_key_and_line() {
    let e = error_of("[output]\nsamples = 3\n[[object]]\nmesh = \"cube.obj\"\n");
    assert!(e.contains(":2") && e.contains("samples"), "{e}");
    let e = error_of("[output]\nsize = [0, 100]\n[[object]]\nmesh = \"cube.obj\"\n");
    assert!(e.contains(":2") && e.contains("size"), "{e}");
    let e = error_of("[[light]]\ndirection = [nan, 1.0, 0.0]\n[[object]]\nmesh = \"cube.obj\"\n");
    assert!(e.contains(":2") && e.contains("direction") && e.contains("finite"), "{e}");
    let e = error_of("[[object]]\nmesh = \"missing.obj\"\n");
    assert!(e.contains(":2") && e.contains("missing.obj"), "{e}");
    let e = error_of("[output]\nsize = [8, 8]\n");
    assert!(e.contains("[[object]]"), "{e}");
}

#[test]
fn wrong_extension_is_refused() {
    let e = Scene::load(Path::new("model.fbx")).unwrap_err().to_string();
    assert!(e.contains("model.fbx") && e.contains(".toml"), "{e}");
}
