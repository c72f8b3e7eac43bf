//! Solid (3D) textures: the GPU's wood, marble and noise against the f64 reference at every
//! pixel's object-space position, procedural and stored; only what a material uses is made;
//! bad `[object.solid]` tables exit 2 naming the parameter.

use crate::common;

use std::path::{Path, PathBuf};

use ashlar::model::{Scene, SolidPattern, SolidStorage, SolidTexture};
use ashlar::{Frame, RenderOptions, Renderer};
use glam::{Vec3, Vec4};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ashlar-solid-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A flat quad (±0.7 in x and y, no extent in z: the degenerate axis) seen nearly face on,
/// unlit, so each pixel is the solid colour itself; `solid` is the table's body.
fn quad_scene(name: &str, size: u32, transform: &str, solid: &str) -> Scene {
    let d = dir(name);
    let text = format!(
        "[output]\nsize = [{size}, {size}]\nsamples = 1\n[camera]\neye = [0.15, 0.1, 2.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 40.0\n\
         [[object]]\nmesh = \"quad\"\nunlit = true\n{transform}\n[object.solid]\n{solid}\n"
    );
    Scene::load(&write(&d, "s.toml", &text)).unwrap_or_else(|e| panic!("{e}"))
}

fn srgb(c: f64) -> f64 {
    let c = c.clamp(0.0, 1.0);
    255.0 * if c <= 0.0031308 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 }
}

/// Per pixel whose centre sees the object at least `margin` (object units) inside its bounds:
/// |rendered − reference| in 8-bit steps, the reference being `SolidTexture::value` at the
/// object-space point the pixel centre's ray hits (unfaded: the scenes keep every term far
/// above the pixel footprint). Returns (max, mean, max within 2 px of the bounds).
fn compare(scene: &Scene, frame: &Frame, margin: f32) -> (f64, f64, f64) {
    let o = &scene.objects[0];
    let s = o.mesh.materials[0].solid.clone().unwrap();
    let b = o.mesh.bounds().unwrap();
    let frame_of = ashlar::model::SolidFrame::new(b.min.to_array(), b.max.to_array());
    let (w, h) = (frame.width, frame.height);
    let camera = scene.camera_for(w as f32 / h as f32);
    let inv = camera.view_proj(w as f32 / h as f32).inverse();
    let to_object = o.transform.inverse();
    let (mut worst, mut sum, mut n, mut edge) = (0.0f64, 0.0f64, 0usize, 0.0f64);
    let pixel = (b.max.x - b.min.x) / w as f32 * 3.0;
    for y in 0..h {
        for x in 0..w {
            let ndc = [2.0 * (x as f32 + 0.5) / w as f32 - 1.0, 2.0 * (y as f32 + 0.5) / h as f32 - 1.0];
            let near = inv * Vec4::new(ndc[0], ndc[1], 0.0, 1.0);
            let far = inv * Vec4::new(ndc[0], ndc[1], 1.0, 1.0);
            let (a, c) = (to_object.transform_point3(near.truncate() / near.w), to_object.transform_point3(far.truncate() / far.w));
            // The quad is the object-space plane z = 0.
            let t = a.z / (a.z - c.z);
            let p: Vec3 = a + (c - a) * t;
            if p.x.abs() > 0.7 - margin || p.y.abs() > 0.7 - margin {
                continue;
            }
            let q = frame_of.pattern(p.as_dvec3().to_array());
            let want = s.color(s.value(q, 0.0));
            let at = ((y * w + x) * 4) as usize;
            let d = (0..3).map(|k| (frame.rgba[at + k] as f64 - srgb(want[k])).abs()).fold(0.0, f64::max);
            worst = worst.max(d);
            sum += d;
            n += 1;
            if p.x.abs() > 0.7 - pixel || p.y.abs() > 0.7 - pixel {
                edge = edge.max(d);
            }
        }
    }
    assert!(n > (w * h / 4) as usize, "the quad covers {n} pixels");
    (worst, sum / n as f64, edge)
}

const PATTERNS: [(&str, &str); 3] = [
    ("wood", "pattern = \"wood\"\nring_scale = 1.5\nturbulence = 0.4\nnoise = { octaves = 3 }"),
    ("marble", "pattern = \"marble\"\nring_scale = 1.0\nturbulence = 0.5\nnoise = { octaves = 3, interp = \"quintic\", seed = 9 }"),
    ("noise", "pattern = \"noise\"\ncolors = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]\nnoise = { octaves = 3, interp = \"cosine\", period = 8 }"),
];

#[test]
fn procedural_patterns_match_the_f64_reference_and_follow_the_object() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    for (name, body) in PATTERNS {
        for (label, transform) in [("", ""), ("moved", "translate = [0.1, -0.05, 0.0]\nrotate = [0.0, 0.0, 30.0]\nscale = 0.9")] {
            let scene = quad_scene(&format!("{name}{label}"), 96, transform, body);
            let (frame, _) = renderer.render(&scene).unwrap();
            let (worst, mean, _) = compare(&scene, &frame, 0.01);
            eprintln!("procedural {name} {label}: max {worst:.2}, mean {mean:.3} (8-bit steps)");
            // Measured 0.65 and 0.40: 8-bit rounding alone (f32 against f64 stays below it).
            assert!(worst <= 1.0 && mean <= 0.5, "{name} {label}: max {worst}, mean {mean}");
        }
    }
    common::finish(ctx);
}

#[test]
fn a_stored_volume_matches_the_reference_up_to_the_bounds_of_a_flat_object() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    for (name, body) in PATTERNS {
        // 180 px over 128 voxels: magnified, so level 0 is what is read.
        let scene = quad_scene(&format!("stored-{name}"), 180, "", &format!("{body}\nstorage = \"3d\"\nresolution = 128"));
        let (frame, _, report) = renderer.render_reported(&scene).unwrap();
        assert!(report.iter().any(|l| l.contains("3D image 128x128x1 ")), "the flat axis holds one voxel: {report:?}");
        let (worst, mean, edge) = compare(&scene, &frame, 0.0);
        eprintln!("stored {name}: max {worst:.2}, mean {mean:.3}, at the bounds {edge:.2} (8-bit steps)");
        // Trilinear interpolation of a smooth field, and 8-bit v: measured 1.3 to 1.6 steps.
        // At the bounds no worse: the outermost voxel centres lie on them. Texel-centre
        // mapping would read half a voxel inside there, ~5 steps off for this marble.
        assert!(worst <= 3.0 && mean <= 0.8, "{name}: max {worst}, mean {mean}");
        assert!(edge <= 2.5, "{name}: {edge} at the bounds");
    }
    common::finish(ctx);
}

#[test]
fn only_what_a_material_uses_is_made_and_reported_with_its_bytes() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let procedural = quad_scene("made-procedural", 32, "", "pattern = \"marble\"");
    let (_, _, report) = renderer.render_reported(&procedural).unwrap();
    assert!(report.iter().any(|l| l.contains("procedural, per fragment; no image, 0 bytes")), "{report:?}");
    assert!(!report.iter().any(|l| l.contains("3D image")), "{report:?}");
    assert!(report.iter().any(|l| l.contains("textures: 0")), "{report:?}");
    let stored = quad_scene("made-stored", 32, "", "pattern = \"marble\"\nstorage = \"3d\"\nresolution = 64");
    let (_, _, report) = renderer.render_reported(&stored).unwrap();
    // 64x64x1 R8, full chain: 4096 + 1024 + 256 + 64 + 16 + 4 + 1 bytes.
    assert!(report.iter().any(|l| l.contains("3D image 64x64x1 R8_UNORM, 7 levels, 5461 bytes")), "{report:?}");
    // Noise code is in the solid variant alone.
    let has_noise = |file: &str, variant: &str| {
        let words = ashlar::render::embedded_spirv(file, variant, ashlar::gpu::ShaderCompiler::Glslang).unwrap();
        let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
        bytes.windows(10).any(|w| w == b"noise_hash")
    };
    assert!(has_noise("solid.frag", "procedural") && has_noise("solid.frag", "procedural_env"));
    assert!(!has_noise("mesh.frag", "units0") && !has_noise("solid.frag", "stored") && !has_noise("mesh.frag", "units_env"));
    common::finish(ctx);
}

#[test]
fn the_default_solid_is_the_documented_one() {
    let s = SolidTexture::new(SolidPattern::Wood);
    assert_eq!((s.storage.clone(), s.noise.dims, s.noise.octaves, s.ring_scale), (SolidStorage::Procedural, 3, 4, 4.0));
}

#[test]
fn bad_solid_tables_name_the_parameter_and_line() {
    let d = dir("bad");
    std::fs::write(d.join("short.bin"), [0u8; 100]).unwrap();
    let cases = [
        ("pattern = \"oak\"", "unknown solid `pattern` `oak`"),
        ("pattern = \"wood\"\nstorage = \"3d\"\nresolution = 16", "`resolution` must be 32..=512, got 16"),
        ("pattern = \"wood\"\nstorage = \"3d\"\nresolution = 1024", "`resolution` must be 32..=512, got 1024"),
        ("pattern = \"wood\"\nresolution = 64", "`resolution` is for `storage = \"3d\"`"),
        ("pattern = \"wood\"\nnoise = { period = 0 }", "`period` must be 1..=65536, got 0"),
        ("pattern = \"wood\"\nnoise = { octaves = 0 }", "`octaves` must be 1..=32, got 0"),
        ("pattern = \"wood\"\nnoise = { octaves = 33 }", "`octaves` must be 1..=32, got 33"),
        ("pattern = \"wood\"\nnoise = { dims = 2 }", "noise is 3D"),
        ("pattern = \"wood\"\nsource = { raw = \"short.bin\", size = [8, 8, 8], format = \"r8\" }", "is 100 bytes; size [8, 8, 8] in r8 needs 512"),
        ("pattern = \"wood\"\nsource = { raw = \"short.bin\", size = [5000, 5000, 5000], format = \"r8\" }", "above the limit of 4096³"),
        ("pattern = \"wood\"\nsource = { raw = \"short.bin\", size = [10, 10, 1], format = \"rgb8\" }", "unknown raw `format` `rgb8`"),
        ("pattern = \"wood\"\nturbulence = nan", "`turbulence` must be a finite number"),
    ];
    for (body, want) in cases {
        let text = format!("[[object]]\nmesh = \"cube\"\n[object.solid]\n{body}\n");
        let err = Scene::load(&write(&d, "s.toml", &text)).unwrap_err().to_string();
        assert!(err.contains(want), "{body}: {err}");
        assert!(err.contains("s.toml") || err.contains("short.bin"), "names the file: {err}");
    }
    // The CLI: exit 2, the message, and no partial output file.
    write(&d, "bad.toml", "[[object]]\nmesh = \"cube\"\n[object.solid]\npattern = \"wood\"\nnoise = { period = 0 }\n");
    let o = common::ashlar(&d, &["render", "bad.toml", "-o", "out.png"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.toml:5"), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!d.join("out.png").exists());
}

#[test]
fn a_volume_above_the_device_limit_is_refused_naming_it() {
    let ctx = common::context(None);
    let max = ctx.device().limits().max_image_dimension3_d;
    let d = dir("limit");
    let n = max + 1;
    std::fs::write(d.join("long.bin"), vec![128u8; n as usize]).unwrap();
    let text = format!("[[object]]\nmesh = \"cube\"\n[object.solid]\npattern = \"wood\"\nsource = {{ raw = \"long.bin\", size = [{n}, 1, 1], format = \"r8\" }}\n");
    let scene = Scene::load(&write(&d, "s.toml", &text)).unwrap();
    let err = ashlar::render(&ctx, &scene).expect_err("refused").to_string();
    assert!(err.contains(&format!("maxImageDimension3D of {max}")), "{err}");
    let o = common::ashlar(&d, &["render", "s.toml", "-o", "out.png"]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!d.join("out.png").exists());
    common::finish(ctx);
}
