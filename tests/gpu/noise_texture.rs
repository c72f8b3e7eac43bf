//! The `{ noise = {...} }` texture source: made on the GPU at upload (R32_SFLOAT fill, one
//! converting blit to R8, blitted mips), it renders as its CPU twin (`model::noise_texels`,
//! uploaded as ordinary texels) does, it tiles, and bad tables name the parameter.

use crate::common;

use std::path::PathBuf;

use ashlar::model::{noise_texels, ColorSpace, Scene, Texture, TextureSource};
use ashlar::{RenderOptions, Renderer};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ashlar-noise-texture-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn scene(name: &str, source: &str, extra: &str) -> Result<Scene, String> {
    let d = dir(name);
    let text = format!(
        "[output]\nsize = [96, 96]\n[camera]\neye = [0.0, 0.4, 1.9]\ntarget = [0.0, 0.0, 0.0]\n\
         [[object]]\nmesh = \"quad\"\nunlit = true\n[[object.texture]]\nsource = {source}\nuv_scale = [2.0, 2.0]\n{extra}\n"
    );
    let p = d.join("s.toml");
    std::fs::write(&p, text).unwrap();
    Scene::load(&p).map_err(|e| e.to_string())
}

#[test]
fn the_gpu_noise_texture_renders_as_its_cpu_twin_and_tiles() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    for (label, table, filter) in [
        ("2d-trilinear", "{ noise = { dims = 2, size = 64, period = 8, octaves = 4, interp = \"smoothstep\", seed = 1 } }", "LINEAR_MIPMAP_LINEAR"),
        ("2d-nearest", "{ noise = { dims = 2, size = 48, period = 6, octaves = 3, interp = \"quintic\", seed = 5, gain = 0.6 } }", "NEAREST"),
        ("1d", "{ noise = { dims = 1, size = 64, period = 16, octaves = 5, interp = \"cosine\" } }", "LINEAR"),
    ] {
        let filters = format!("min_filter = \"{filter}\"\nmag_filter = \"{}\"", if filter == "NEAREST" { "NEAREST" } else { "LINEAR" });
        let gpu = scene(label, table, &filters).unwrap();
        let TextureSource::Noise { noise, size } = gpu.objects[0].mesh.materials[0].units[0].texture.source.clone() else {
            panic!("{label}: parsed as a noise source")
        };
        let (made, _, report) = renderer.render_reported(&gpu).unwrap();
        assert!(report.iter().any(|l| l == "textures: 1"), "{report:?}");
        // The CPU twin through the same unit, as plain RGBA8 data.
        let mut cpu = gpu.clone();
        let img = noise_texels(&noise, size, 16384).unwrap();
        let ashlar::asset::image::Texels::Rgba8(rgba) = img.texels else { unreachable!() };
        let unit = &mut cpu.objects[0].mesh.materials[0].units[0];
        unit.texture = Texture { color_space: ColorSpace::Linear, flip_y: false, ..Texture::new(TextureSource::Texels { width: img.width, height: img.height, rgba }) };
        let (twin, _) = renderer.render(&cpu).unwrap();
        let worst = made.rgba.iter().zip(&twin.rgba).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
        // The same 8-bit texels but where f32 and f64 round a value either side of a step.
        assert!(worst <= 1, "{label}: {worst} steps from the CPU twin");
        // Values, not colours: an sRGB unit reads the same.
        let mut srgb = gpu.clone();
        srgb.objects[0].mesh.materials[0].units[0].texture.color_space = ColorSpace::Srgb;
        assert_eq!(renderer.render(&srgb).unwrap().0.rgba, made.rgba, "{label}");
        // One period spans the texture, so it tiles: the texel one past the last column (and
        // row) is the first one, exactly.
        let (w, h) = (img.width as usize, img.height as usize);
        let at = |i: usize, j: usize| img_value(&noise, size, i, j);
        for k in 0..w.max(h) {
            assert_eq!(at(w, k % h), at(0, k % h), "{label}: row {} wraps", k % h);
            if h > 1 {
                assert_eq!(at(k % w, h), at(k % w, 0), "{label}: column {} wraps", k % w);
            }
        }
    }
    common::finish(ctx);
}

/// A noise texture larger than one fill band is made band by band, and a renderer with a
/// progress callback reports each band's pass as it completes; the render is the same.
#[test]
fn a_large_noise_texture_reports_its_bands_and_renders_the_same() {
    let ctx = common::context(None);
    let table = "{ noise = { dims = 2, size = 2900, period = 8, octaves = 2, interp = \"smoothstep\", seed = 2 } }";
    let s = scene("bands", table, "min_filter = \"NEAREST\"\nmag_filter = \"NEAREST\"").unwrap();
    let plain = Renderer::new(&ctx, RenderOptions::default()).render(&s).unwrap().0;
    let seen = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let log = seen.clone();
    let mut reporting = Renderer::new(&ctx, RenderOptions::default());
    reporting.set_progress(ashlar::asset::Progress::new(move |what, done, total| log.lock().unwrap().push((what.to_string(), done, total))));
    let (frame, _) = reporting.render(&s).unwrap();
    assert_eq!(frame.rgba, plain.rgba, "one submit or one per pass, the same image");
    let seen = seen.lock().unwrap();
    // 2900² texels in bands of 4M: 3 fill passes, then the conversion.
    let total = seen.last().map(|r| r.2).unwrap_or(0);
    assert!(total >= 4, "{seen:?}");
    assert_eq!(seen.iter().map(|r| r.1).collect::<Vec<_>>(), (1..=total).collect::<Vec<_>>(), "each pass reported once, in order");
    assert!(seen.iter().all(|r| r.0 == "upload passes"));
    common::finish(ctx);
}

fn img_value(noise: &ashlar::model::noise::Noise, size: u32, i: usize, j: usize) -> f64 {
    let step = noise.period as f64 / size as f64;
    noise.fractal([i as f64 * step, j as f64 * step, 0.0])
}

#[test]
fn bad_noise_sources_name_the_parameter() {
    for (table, want) in [
        ("{ noise = { dims = 3 } }", "3D noise belongs in [object.solid]"),
        ("{ noise = { size = 0 } }", "noise `size` must be 1..=16384, got 0"),
        ("{ noise = { period = 0 } }", "`period` must be 1..=65536, got 0"),
        ("{ noise = { octaves = 40 } }", "`octaves` must be 1..=32, got 40"),
        ("{ noise = { interp = \"cubic\" } }", "unknown interpolation `cubic`"),
        ("{ noise = { scale = 2.0 } }", "has no `scale`"),
    ] {
        let err = scene("bad", table, "").unwrap_err();
        assert!(err.contains(want) && err.contains("s.toml:"), "{table}: {err}");
    }
}
