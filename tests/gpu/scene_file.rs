//! The TOML scene format: the issue's example parses, and bad files say where and what.

use crate::common;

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

// Environments ([environment] and [object.environment], issue 10).

use ashlar::model::{EnvMode, EnvironmentImage, EnvironmentSource, ObjectEnvironment};

fn png(path: &Path, w: u32, h: u32) {
    image::RgbaImage::from_fn(w, h, |x, y| image::Rgba([x as u8, y as u8, 0, 255])).save(path).unwrap();
}

fn load_in(dir: &Path, toml: &str) -> Result<Scene, String> {
    Scene::load(&write_scene(dir, toml)).map_err(|e| e.to_string())
}

#[test]
fn environment_keys_parse_and_sources_decode() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s = load_in(
        d,
        "[environment]\nsource = { test_pattern = 16 }\nskybox = false\nexposure = -1.5\nrotate_y = 90.0\n\
         [[object]]\nmesh = \"sphere\"\n[object.environment]\nmode = \"fresnel\"\nior = 1.33\nmix = 0.25\nglossy = true\n\
         [[object]]\nmesh = \"cube.obj\"\n",
    )
    .unwrap();
    let env = s.environment.as_ref().unwrap();
    assert_eq!(env.source, EnvironmentSource::TestPattern(16));
    assert_eq!((env.skybox, env.exposure, env.rotate_y, env.face_size()), (false, -1.5, 90.0, Some(16)));
    assert!(matches!(env.image.as_deref(), Some(EnvironmentImage::Faces(ashlar::model::FaceBytes { hdr: false, .. }))), "decoded at load");
    assert_eq!(s.objects[0].environment, Some(ObjectEnvironment { mode: EnvMode::Fresnel, ior: 1.33, mix: 0.25, glossy: true, irradiance: false }));
    assert_eq!(s.objects[1].environment, None);

    png(&d.join("sky.png"), 8, 4);
    let s = load_in(d, "[environment]\nsource = \"sky.png\"\nsize = 32\n[[object]]\nmesh = \"sphere\"\n[object.environment]\n").unwrap();
    let env = s.environment.unwrap();
    assert_eq!((env.source, env.size, env.skybox), (EnvironmentSource::Equirect(d.join("sky.png")), Some(32), true));
    assert_eq!(s.objects[0].environment, Some(ObjectEnvironment::default()));

    let names = ["px", "nx", "py", "ny", "pz", "nz"];
    for n in names {
        png(&d.join(format!("{n}.png")), 4, 4);
    }
    let list = names.map(|n| format!("\"{n}.png\"")).join(", ");
    let s = load_in(d, &format!("[environment]\nsource = {{ faces = [{list}] }}\n")).unwrap();
    assert!(s.objects.is_empty(), "a skybox alone is a scene");
    assert_eq!(s.environment.unwrap().source, EnvironmentSource::Faces(names.map(|n| d.join(format!("{n}.png")))));

    png(&d.join("cross.png"), 16, 12);
    let s = load_in(d, "[environment]\nsource = { cross = \"cross.png\" }\n").unwrap();
    assert_eq!(s.environment.unwrap().face_size(), Some(4));
}

#[test]
fn bad_environments_name_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    png(&d.join("sky.png"), 8, 4);
    let err = |toml: &str| load_in(d, toml).unwrap_err();
    let e = err("[environment]\nsource = { faces = [\"a.png\", \"b.png\", \"c.png\", \"d.png\", \"e.png\"] }\n");
    assert!(e.contains("scene.toml:2") && e.contains("six") && e.contains("got 5"), "{e}");
    let obj = "[environment]\nsource = { test_pattern = 8 }\n[[object]]\nmesh = \"sphere\"\n[object.environment]\n";
    let e = err(&format!("{obj}mode = \"mirror\"\n"));
    assert!(e.contains("scene.toml:6") && e.contains("mirror") && e.contains("reflect, refract, fresnel or position"), "{e}");
    let e = err(&format!("{obj}mix = 2.0\n"));
    assert!(e.contains("scene.toml:6") && e.contains("mix") && e.contains("0..=1"), "{e}");
    let e = err(&format!("{obj}ior = 0.0\n"));
    assert!(e.contains("scene.toml:6") && e.contains("ior"), "{e}");
    let e = err(&format!("{obj}shiny = true\n"));
    assert!(e.contains("scene.toml:6") && e.contains("shiny"), "{e}");
    let e = err("[[object]]\nmesh = \"sphere\"\n[object.environment]\nmode = \"reflect\"\n");
    assert!(e.contains("scene.toml:3") && e.contains("needs the scene's [environment]"), "{e}");
    let e = err("[environment]\nsource = { test_pattern = 8 }\nskybox = false\n");
    assert!(e.contains("scene.toml") && e.contains("[[object]]") && e.contains("skybox"), "{e}");
    let e = err("[environment]\nsource = { test_pattern = 8 }\nblur = 1\n");
    assert!(e.contains("scene.toml:3") && e.contains("blur"), "{e}");
    let e = err("[environment]\nsource = { test_pattern = 0 }\n");
    assert!(e.contains("scene.toml:2") && e.contains("test_pattern"), "{e}");
    let e = err("[environment]\nsource = { test_pattern = 8 }\nsize = 16\n");
    assert!(e.contains("scene.toml:3") && e.contains("equirectangular"), "{e}");
    let e = err("[environment]\nsource = { cross = \"c.png\", test_pattern = 8 }\n");
    assert!(e.contains("scene.toml:2") && e.contains("one of"), "{e}");
    let e = err("[environment]\nsource = \"missing.exr\"\n");
    assert!(e.contains("scene.toml:2") && e.contains("missing.exr") && e.contains("not found"), "{e}");
    let e = err("[environment]\nsource = \"../outside.exr\"\n");
    assert!(e.contains("scene.toml:2") && e.contains(".."), "{e}");
    let e = err("[environment]\nsource = \"sky.png\"\nexposure = nan\n");
    assert!(e.contains("scene.toml:3") && e.contains("exposure"), "{e}");
    // Decoding: an image that is not 2:1 names the image.
    png(&d.join("square.png"), 8, 8);
    let e = err("[environment]\nsource = \"square.png\"\n");
    assert!(e.contains("square.png") && e.contains("2:1"), "{e}");
}

#[test]
fn an_mtl_refl_stands_in_for_the_scenes_environment() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    png(&d.join("sky.png"), 8, 4);
    std::fs::write(d.join("tri.obj"), "mtllib tri.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl chrome\nf 1 2 3\n").unwrap();
    std::fs::write(d.join("tri.mtl"), "newmtl chrome\nKs 0.8 0.9 0.8\nrefl -type sphere sky.png\n").unwrap();
    let s = load_in(d, "[[object]]\nmesh = \"tri.obj\"\n[object.environment]\nmode = \"reflect\"\n").unwrap();
    let m = &s.objects[0].mesh.materials[0];
    let env = m.environment.as_ref().unwrap();
    assert_eq!((env.source.clone(), env.mix), (EnvironmentSource::Equirect(d.join("sky.png")), 0.9));
    assert_eq!(env.face_size(), Some(2), "decoded at load");
    // A refl that does not decode is a warning: the material loses it, the scene still loads.
    std::fs::write(d.join("tri.mtl"), "newmtl chrome\nrefl -type sphere cross.png\n").unwrap();
    png(&d.join("cross.png"), 9, 9);
    let s = load_in(d, "[[object]]\nmesh = \"tri.obj\"\n").unwrap();
    assert_eq!(s.objects[0].mesh.materials[0].environment, None);
}
