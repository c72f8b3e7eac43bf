//! Texture units, filters, wrap modes and orientation, rendered on lavapipe and checked
//! against the CPU, validation-clean.

use crate::common;

use std::path::Path;

use ashlar::color::{linear_to_srgb, srgb_to_linear};
use ashlar::model::Scene;
use ashlar::render::{render, Frame};
use common::golden;

/// The quad fills the image exactly: ±0.7 at this distance with a 45° field of view.
const FILL: f32 = 0.7 / 0.414_213_56;

fn scene(dir: &Path, body: &str, size: [u32; 2]) -> Scene {
    let text = format!(
        "[output]\nsize = [{}, {}]\nsamples = 1\nbackground = [0.0, 0.0, 0.0]\n[camera]\neye = [0.0, 0.0, {FILL}]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 45.0\n{body}",
        size[0], size[1]
    );
    let p = dir.join("scene.toml");
    std::fs::write(&p, text).unwrap();
    Scene::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn pixel(f: &Frame, x: u32, y: u32) -> [u8; 4] {
    let i = ((y * f.width + x) * 4) as usize;
    [f.rgba[i], f.rgba[i + 1], f.rgba[i + 2], f.rgba[i + 3]]
}

/// A solid texture's stored sRGB byte, decoded: what the shader reads.
fn stored(c: f32) -> f32 {
    srgb_to_linear(((linear_to_srgb(c) * 255.0).round()) / 255.0)
}

fn close(got: [u8; 4], want: [f32; 3], tol: u8, what: &str) {
    for k in 0..3 {
        let w = (linear_to_srgb(want[k].clamp(0.0, 1.0)) * 255.0).round() as u8;
        assert!(got[k].abs_diff(w) <= tol, "{what}: channel {k} is {} but the CPU says {w} ({got:?})", got[k]);
    }
}

#[test]
fn two_units_modulate_like_the_cpu() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = ([0.8, 0.5, 0.25], [0.5, 0.9, 1.0]);
    let s = scene(
        dir.path(),
        &format!(
            "[[object]]\nmesh = \"quad\"\nunlit = true\n[[object.texture]]\nsource = {{ color = [{}, {}, {}, 1.0] }}\n[[object.texture]]\nsource = {{ color = [{}, {}, {}, 1.0] }}\n",
            a[0], a[1], a[2], b[0], b[1], b[2]
        ),
        [32, 32],
    );
    let ctx = common::context(None);
    let (f, _) = render(&ctx, &s).unwrap();
    let want = [0, 1, 2].map(|k| stored(a[k]) * stored(b[k]));
    close(pixel(&f, 16, 16), want, 2, "modulate");
    common::finish(ctx);
}

#[test]
fn eight_units_in_one_material() {
    let dir = tempfile::tempdir().unwrap();
    let values: Vec<f32> = (0..8).map(|i| 0.95 - 0.03 * i as f32).collect();
    let mut body = String::from("[[object]]\nmesh = \"quad\"\nunlit = true\n");
    for v in &values {
        body.push_str(&format!("[[object.texture]]\nsource = {{ color = [{v}, {v}, 1.0, 1.0] }}\n"));
    }
    let s = scene(dir.path(), &body, [16, 16]);
    assert_eq!(s.objects[0].mesh.materials[0].units.len(), 8);
    let ctx = common::context(None);
    let (f, _) = render(&ctx, &s).unwrap();
    let product: f32 = values.iter().map(|&v| stored(v)).product();
    close(pixel(&f, 8, 8), [product, product, 1.0], 2, "8 units");
    common::finish(ctx);
}

#[test]
fn nine_units_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut body = String::from("[[object]]\nmesh = \"quad\"\n");
    for _ in 0..9 {
        body.push_str("[[object.texture]]\nsource = { color = [1.0, 1.0, 1.0, 1.0] }\n");
    }
    // A scene file is refused when it is read, at the ninth unit's line.
    let p = dir.path().join("nine.toml");
    std::fs::write(&p, &body).unwrap();
    let e = Scene::load(&p).expect_err("9 units must fail").to_string();
    assert!(e.contains("nine.toml:19") && e.contains("at most 8 texture units"), "{e}");
    // A scene a host builds in code is refused at render.
    let mut s = scene(dir.path(), &body.replacen("[[object.texture]]\nsource = { color = [1.0, 1.0, 1.0, 1.0] }\n", "", 1), [8, 8]);
    let unit = s.objects[0].mesh.materials[0].units[0].clone();
    s.objects[0].mesh.materials[0].units.push(unit);
    let ctx = common::context(None);
    let e = render(&ctx, &s).expect_err("9 units must fail").to_string();
    assert!(e.contains("9 texture units") && e.contains("at most 8"), "{e}");
    common::finish(ctx);
}

/// A 2×2 texture with four distinct colours, written as a PNG (top row first).
fn four_colours(dir: &Path) -> [[u8; 3]; 4] {
    let c = [[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 0]];
    let mut img = image::RgbaImage::new(2, 2);
    for (i, px) in c.iter().enumerate() {
        img.put_pixel(i as u32 % 2, i as u32 / 2, image::Rgba([px[0], px[1], px[2], 255]));
    }
    img.save(dir.join("four.png")).unwrap();
    c
}

#[test]
fn wrap_modes_on_uvs_from_minus_one_to_two() {
    let dir = tempfile::tempdir().unwrap();
    let colours = four_colours(dir.path());
    let ctx = common::context(None);
    for mode in ["repeat", "clamp", "mirror"] {
        // uv' = uv * 3 - 1 runs −1..2 across the quad.
        let body = format!(
            "[[object]]\nmesh = \"quad\"\nunlit = true\n[[object.texture]]\nsource = \"four.png\"\nflip_y = false\nmag_filter = \"NEAREST\"\nmin_filter = \"NEAREST\"\nwrap = \"{mode}\"\nuv_scale = [3.0, 3.0]\nuv_offset = [-1.0, -1.0]\n"
        );
        let s = scene(dir.path(), &body, [96, 96]);
        let (f, _) = render(&ctx, &s).unwrap();
        let wrap = |t: f32| -> usize {
            let w = match mode {
                "repeat" => t - t.floor(),
                "clamp" => t.clamp(0.0, 0.999),
                _ => {
                    let m = t.rem_euclid(2.0);
                    if m > 1.0 { 2.0 - m } else { m }
                }
            };
            (w * 2.0).floor().min(1.0) as usize
        };
        for k in 0..6 {
            for m in 0..6 {
                // The centre of each sixth of the quad: uv' = −1 + (k + 0.5) / 2.
                let (u, v) = (-1.0 + (k as f32 + 0.5) / 2.0, -1.0 + (m as f32 + 0.5) / 2.0);
                let (tx, ty) = (wrap(u), wrap(v));
                let want = colours[ty * 2 + tx];
                // Pixel: x grows with u; v = 0 is the bottom of the quad.
                let (x, y) = ((k * 16 + 8) as u32, (95 - (m * 16 + 8)) as u32);
                let got = pixel(&f, x, y);
                assert_eq!(&got[..3], &want, "{mode}: uv' ({u}, {v}) at pixel ({x}, {y})");
            }
        }
    }
    common::finish(ctx);
}

#[test]
fn flip_y_puts_the_image_top_at_the_top() {
    // Top half red, bottom half blue: asymmetric in y.
    let dir = tempfile::tempdir().unwrap();
    let mut img = image::RgbaImage::new(4, 4);
    for (_, y, p) in img.enumerate_pixels_mut() {
        *p = if y < 2 { image::Rgba([255, 0, 0, 255]) } else { image::Rgba([0, 0, 255, 255]) };
    }
    img.save(dir.path().join("updown.png")).unwrap();
    let ctx = common::context(None);
    for (flip, top) in [("true", [255u8, 0, 0]), ("false", [0, 0, 255])] {
        let body = format!("[[object]]\nmesh = \"quad\"\nunlit = true\n[[object.texture]]\nsource = \"updown.png\"\nflip_y = {flip}\nmag_filter = \"NEAREST\"\nmin_filter = \"NEAREST\"\n");
        let (f, _) = render(&ctx, &scene(dir.path(), &body, [32, 32])).unwrap();
        assert_eq!(&pixel(&f, 16, 4)[..3], &top, "flip_y = {flip}: top of the quad");
    }
    // The default for files is flip_y = true: OBJ texture coordinates show images upright.
    let body = "[[object]]\nmesh = \"quad\"\nunlit = true\n[[object.texture]]\nsource = \"updown.png\"\nmin_filter = \"NEAREST\"\nmag_filter = \"NEAREST\"\n";
    let (f, _) = render(&ctx, &scene(dir.path(), body, [32, 32])).unwrap();
    assert_eq!(&pixel(&f, 16, 4)[..3], &[255, 0, 0]);
    common::finish(ctx);
}

#[test]
fn user_mip_levels_are_sampled_by_minification() {
    // Level l is a solid colour; NEAREST_MIPMAP_NEAREST at minification 2^l must show it.
    let dir = tempfile::tempdir().unwrap();
    let colours: [[u8; 3]; 7] = [[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 0], [255, 0, 255], [0, 255, 255], [255, 255, 255]];
    for (l, c) in colours.iter().enumerate() {
        let side = 64u32 >> l;
        image::RgbaImage::from_pixel(side, side, image::Rgba([c[0], c[1], c[2], 255])).save(dir.path().join(format!("l{l}.png"))).unwrap();
    }
    let levels: Vec<String> = (1..7).map(|l| format!("\"l{l}.png\"")).collect();
    let body = format!(
        "[[object]]\nmesh = \"quad\"\nunlit = true\n[[object.texture]]\nsource = \"l0.png\"\nlevels = [{}]\nmin_filter = \"NEAREST_MIPMAP_NEAREST\"\nmag_filter = \"NEAREST\"\n",
        levels.join(", ")
    );
    let ctx = common::context(None);
    for l in 0..4u32 {
        // The quad covers 64 >> l pixels: minification 2^l, so LOD l.
        let px = 64 >> l;
        let mut s = scene(dir.path(), &body, [px, px]);
        s.output.size = [px, px];
        let (f, _) = render(&ctx, &s).unwrap();
        assert_eq!(&pixel(&f, px / 2, px / 2)[..3], &colours[l as usize], "minification {}", 1 << l);
    }
    common::finish(ctx);
}

/// A receding checkered ground plane seen at grazing angles: where filters differ.
pub fn receding_plane(dir: &Path, min: &str, mag: &str) -> Scene {
    let text = format!(
        "[output]\nsize = [256, 160]\nsamples = 1\nbackground = [0.5, 0.6, 0.8]\n[camera]\neye = [0.0, 0.6, 9.5]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 45.0\n\
         [[object]]\nmesh = \"plane\"\nunlit = true\n[[object.texture]]\nsource = {{ checkerboard = {{ size = 64, rows = 8, cols = 8 }} }}\n\
         min_filter = \"{min}\"\nmag_filter = \"{mag}\"\nuv_scale = [16.0, 16.0]\n"
    );
    let p = dir.join(format!("plane-{min}-{mag}.toml"));
    std::fs::write(&p, text).unwrap();
    Scene::load(&p).unwrap()
}

#[test]
fn receding_plane_goldens_for_every_filter() {
    let dir = tempfile::tempdir().unwrap();
    let ctx = common::context(None);
    let mut frames = Vec::new();
    for min in ashlar::model::MIN_FILTERS.map(|f| f.name()) {
        let (f, _) = render(&ctx, &receding_plane(dir.path(), min, "LINEAR")).unwrap();
        golden::check(&format!("plane-min-{}", min.to_lowercase()), &f);
        frames.push(f);
    }
    let (f, _) = render(&ctx, &receding_plane(dir.path(), "LINEAR_MIPMAP_LINEAR", "NEAREST")).unwrap();
    golden::check("plane-mag-nearest", &f);
    // The far field just below the horizon (rows 78..88): without mips the checks alias
    // into full-contrast noise; with trilinear filtering they blur towards grey.
    let spread = |f: &Frame| {
        let v: Vec<i32> = (78..88).flat_map(|y| (0..256).map(move |x| (x, y))).map(|(x, y)| pixel(f, x, y)[0] as i32).collect();
        v.iter().max().unwrap() - v.iter().min().unwrap()
    };
    // Every min filter is in effect: no two of the six images are the same (maxLod = 0 would
    // make NEAREST and LINEAR both read as the mag filter).
    for i in 0..frames.len() {
        for j in i + 1..frames.len() {
            assert_ne!(frames[i].rgba, frames[j].rgba, "min filters {i} and {j} render the same");
        }
    }
    assert!(spread(&frames[0]) > 2 * spread(&frames[5]), "NEAREST ({}) should alias more than LINEAR_MIPMAP_LINEAR ({})", spread(&frames[0]), spread(&frames[5]));
    common::finish(ctx);
}

#[test]
fn texture_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let write = |body: &str| {
        let p = dir.path().join("s.toml");
        std::fs::write(&p, format!("[[object]]\nmesh = \"quad\"\n{body}")).unwrap();
        p
    };
    // A missing file: at load, with the line.
    let e = Scene::load(&write("[[object.texture]]\nsource = \"nope.png\"\n")).unwrap_err().to_string();
    assert!(e.contains("s.toml:3") && e.contains("nope.png") && e.contains("not found"), "{e}");
    // An unknown filter name: at load, with the line and the choices.
    let e = Scene::load(&write("[[object.texture]]\nsource = { color = [1.0, 1.0, 1.0, 1.0] }\nmin_filter = \"TRILINEAR\"\n")).unwrap_err().to_string();
    assert!(e.contains("s.toml:3") && e.contains("TRILINEAR") && e.contains("NEAREST_MIPMAP_LINEAR"), "{e}");

    // A truncated PNG: at load (textures are decoded with the scene), naming the file.
    let mut png = Vec::new();
    image::RgbaImage::from_pixel(64, 64, image::Rgba([9, 9, 9, 255]))
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    std::fs::write(dir.path().join("cut.png"), &png[..png.len() / 2]).unwrap();
    let e = Scene::load(&write("[[object.texture]]\nsource = \"cut.png\"\n")).expect_err("a truncated PNG must fail").to_string();
    assert!(e.contains("cut.png") && e.contains("decode"), "{e}");
    // A 20000×20000 header: refused before decoding, naming the size.
    std::fs::write(dir.path().join("huge.png"), png_header(20000, 20000)).unwrap();
    let e = Scene::load(&write("[[object.texture]]\nsource = \"huge.png\"\n")).expect_err("a 20000² PNG must fail").to_string();
    assert!(e.contains("huge.png") && e.contains("20000x20000"), "{e}");
    // A file source built by hand (not through Scene::load) is decoded at upload instead,
    // with the same message.
    let ctx = common::context(None);
    let mut s = Scene::load(&write("[[object.texture]]\nsource = { color = [1.0, 1.0, 1.0, 1.0] }\n")).unwrap();
    s.objects[0].mesh.materials[0].units[0].texture.source = ashlar::model::TextureSource::File(dir.path().join("cut.png"));
    let e = render(&ctx, &s).expect_err("a truncated PNG must fail at upload too").to_string();
    assert!(e.contains("cut.png") && e.contains("decode"), "{e}");
    common::finish(ctx);
}

/// A PNG signature and IHDR chunk claiming `w`×`h` RGBA8, and no image data.
fn png_header(w: u32, h: u32) -> Vec<u8> {
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend_from_slice(&w.to_be_bytes());
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[8, 6, 0, 0, 0]);
    let crc = crc32(&ihdr);
    let mut out = vec![0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
    out.extend_from_slice(&13u32.to_be_bytes());
    out.extend_from_slice(&ihdr);
    out.extend_from_slice(&crc.to_be_bytes());
    // An empty IDAT, so a decoder reads the header and stops at the data.
    out.extend_from_slice(&0u32.to_be_bytes());
    out.extend_from_slice(b"IDAT");
    out.extend_from_slice(&crc32(b"IDAT").to_be_bytes());
    out
}

fn crc32(data: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in data {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 { 0xedb8_8320 ^ (c >> 1) } else { c >> 1 };
        }
    }
    !c
}

#[test]
fn identical_samplers_are_shared_and_anisotropy_is_clamped() {
    use ashlar::gpu::{SamplerCache, SamplerInfo as SamplerDesc};
    let ctx = common::context(None);
    let cache = SamplerCache::new(ctx.device());
    let a = SamplerDesc { anisotropy: 8.0, ..Default::default() };
    let s1 = cache.get(&a, "a").unwrap();
    let s2 = cache.get(&a.clone(), "a").unwrap();
    assert_eq!(s1, s2);
    let _ = cache.get(&SamplerDesc { anisotropy: 1000.0, ..Default::default() }, "b").unwrap();
    assert_eq!(cache.len(), 2);
    drop(cache);
    common::finish(ctx);
}

#[test]
fn only_the_permutations_a_scene_uses_are_compiled() {
    let ctx = common::context(None);
    let cube = Scene::builtin_default();
    assert_eq!(ashlar::render::Prepared::new(&ctx, &cube).unwrap().pipeline_count(), 1);
    let dir = tempfile::tempdir().unwrap();
    let body = "[[object]]\nmesh = \"cube\"\n[[object]]\nmesh = \"quad\"\n[[object.texture]]\nsource = { color = [1.0, 0.0, 0.0, 1.0] }\n";
    let s = scene(dir.path(), body, [16, 16]);
    assert_eq!(ashlar::render::used_unit_counts(&s), [0, 1]);
    assert_eq!(ashlar::render::Prepared::new(&ctx, &s).unwrap().pipeline_count(), 2);
    common::finish(ctx);
}

#[test]
fn mtl_map_kd_becomes_unit_0_with_its_options() {
    let dir = tempfile::tempdir().unwrap();
    four_colours(dir.path());
    std::fs::write(dir.path().join("m.mtl"), "newmtl t\nKd 1 1 1\nmap_Kd -s 2 2 -o 0.5 0 -clamp on four.png\n").unwrap();
    std::fs::write(
        dir.path().join("m.obj"),
        "mtllib m.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl t\nf 1/1 2/2 3/3 4/4\n",
    )
    .unwrap();
    let s = Scene::load(&dir.path().join("m.obj")).unwrap();
    let m = &s.objects[0].mesh.materials[0];
    assert_eq!(m.units.len(), 1);
    let u = &m.units[0];
    assert_eq!((u.uv_scale, u.uv_offset), ([2.0, 2.0], [0.5, 0.0]));
    assert_eq!(u.sampler.wrap, [ashlar::model::Wrap::Clamp; 3]);
    assert!(u.texture.flip_y, "image files flip by default, matching OBJ's v-up texture coordinates");
    let ctx = common::context(None);
    let (f, _) = render(&ctx, &s).unwrap();
    // uv * 2 + (0.5, 0), clamped: u' >= 0.5 everywhere, so the right column fills the quad:
    // green (top row, after the flip) over most of it.
    let green = f.rgba.chunks_exact(4).filter(|p| p[1] > 2 * p[0].max(p[2]).max(10)).count();
    assert!(green > (f.width * f.height / 20) as usize, "the green texel fills the clamped region: {green} px");
    common::finish(ctx);
}

#[test]
fn raw_texel_arrays_from_the_library_api() {
    use ashlar::model::{Texture, TextureSource, TextureUnit};
    // The seed's Uint8Array route: 2x1 texels, red then blue, rows from v = 0.
    let mut s = Scene::of_mesh("quad".into(), ashlar::model::primitives::quad());
    s.output.size = [32, 32];
    s.output.samples = 1;
    s.camera = Some(ashlar::model::CameraSpec {
        eye: glam::Vec3::new(0.0, 0.0, FILL),
        target: glam::Vec3::ZERO,
        up: glam::Vec3::Y,
        fov_y: 45.0,
    });
    let mut unit = TextureUnit::new(Texture::new(TextureSource::Texels { width: 2, height: 1, rgba: vec![255, 0, 0, 255, 0, 0, 255, 255] }));
    unit.sampler.mag = ashlar::model::MagFilter::Nearest;
    unit.sampler.min = ashlar::model::MinFilter::Nearest;
    let m = &mut s.objects[0].mesh.materials[0];
    m.units = vec![unit];
    m.unlit = true;
    let ctx = common::context(None);
    let (f, _) = render(&ctx, &s).unwrap();
    assert_eq!(&pixel(&f, 8, 16)[..3], &[255, 0, 0]);
    assert_eq!(&pixel(&f, 24, 16)[..3], &[0, 0, 255]);
    common::finish(ctx);
}

#[test]
fn decal_and_add_combine_like_the_cpu() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = ([0.6, 0.2, 0.1], [0.1, 0.3, 0.5]);
    let ctx = common::context(None);
    for (op, alpha) in [("decal", 0.5f32), ("add", 1.0)] {
        let body = format!(
            "[[object]]\nmesh = \"quad\"\nunlit = true\n[[object.texture]]\nsource = {{ color = [{}, {}, {}, 1.0] }}\n[[object.texture]]\nsource = {{ color = [{}, {}, {}, {alpha}] }}\ncombine = \"{op}\"\n",
            a[0], a[1], a[2], b[0], b[1], b[2]
        );
        let (f, _) = render(&ctx, &scene(dir.path(), &body, [16, 16])).unwrap();
        let t_alpha = (alpha * 255.0).round() / 255.0;
        let want = [0, 1, 2].map(|k| match op {
            "decal" => stored(a[k]) * (1.0 - t_alpha) + stored(b[k]) * t_alpha,
            _ => stored(a[k]) + stored(b[k]),
        });
        close(pixel(&f, 8, 8), want, 2, op);
    }
    common::finish(ctx);
}
