//! Normal maps on the GPU against the analytic bump grid: the shading follows the exact
//! perturbed normal, for both tangent frames (the flat-map and turned-UV cases are in
//! tests/stability.rs).

use crate::common;

use ashlar::model::normal_map::bump_normal;
use ashlar::model::TangentMethod;
use ashlar::{RenderOptions, Renderer};
use common::normal_maps::{bumps, lin, quad_scene, quad_uv, LIGHT, N};
use glam::Vec3;

#[test]
fn bumps_shade_as_their_exact_normals_with_both_tangent_frames() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let l = -Vec3::from(LIGHT).normalize().as_dvec3();
    for method in [TangentMethod::Seed, TangentMethod::MikkTSpace] {
        let (f, _) = renderer.render(&quad_scene(Some(bumps(method)), 0)).unwrap();
        let (mut sum, mut n, mut lit_left, mut lit_right) = (0.0, 0, 0.0, 0.0);
        for y in 0..N {
            for x in 0..N {
                let Some((u, v)) = quad_uv(x, y) else { continue };
                // The quad's frame is T = +x, B = +y, N = +z: tangent space is world space.
                let nn = bump_normal(u, v, 4);
                let want = 0.1 + (nn[0] * l.x + nn[1] * l.y + nn[2] * l.z).max(0.0);
                let got = lin(f.rgba[((y * N + x) * 4) as usize]);
                sum += (got - want.min(1.0)).abs();
                n += 1;
                // Left and right flanks of each bump (in cell units, x in 0.15..0.35 off centre).
                let cx = (u * 4.0).rem_euclid(1.0) - 0.5;
                let cy = (v * 4.0).rem_euclid(1.0) - 0.5;
                if cy.abs() < 0.1 && (0.15..0.35).contains(&cx.abs()) {
                    if cx < 0.0 { lit_left += got } else { lit_right += got }
                }
            }
        }
        let mean = sum / n as f64;
        eprintln!("{method:?}: mean |shaded - analytic| = {mean:.4} over {n} pixels; left flanks {lit_left:.1}, right {lit_right:.1}");
        assert!(mean < 0.03, "{method:?}: {mean}");
        assert!(lit_left > 1.5 * lit_right, "{method:?}: the light comes from the left");
    }
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn bump_maps_by_derivatives_and_by_a_generated_normal_map_follow_the_exact_normals() {
    // The same grid as heights (stored h / 0.4), on the quad whose cells are 0.35 world units:
    // derivatives need the world height of 1.0 (0.4 × 0.35); the normal-map method the height
    // per texel of 256 (0.4 × 0.35 / (1.4 / 256)).
    use ashlar::model::{BumpMap, BumpMethod, TextureSource};
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let l = -Vec3::from(LIGHT).normalize().as_dvec3();
    for (method, scale, tol) in [(BumpMethod::Derivatives, 0.14f32, 0.08), (BumpMethod::NormalMap, 25.6, 0.04)] {
        let mut s = quad_scene(None, 0);
        s.objects[0].mesh.materials[0].bump_map = Some(BumpMap::new(TextureSource::HeightBumps { size: 256, cells: 4 }, scale, method));
        let (f, _, made) = renderer.render_reported(&s).unwrap();
        // Mean |shaded − analytic| over the quad, in linear light.
        let error = |f: &ashlar::Frame| {
            let (mut sum, mut n) = (0.0, 0);
            for y in 0..N {
                for x in 0..N {
                    let Some((u, v)) = quad_uv(x, y) else { continue };
                    let nn = bump_normal(u, v, 4);
                    let want = 0.1 + (nn[0] * l.x + nn[1] * l.y + nn[2] * l.z).max(0.0);
                    sum += (lin(f.rgba[((y * N + x) * 4) as usize]) - want.min(1.0)).abs();
                    n += 1;
                }
            }
            sum / n as f64
        };
        let mean = error(&f);
        eprintln!("{method:?}: mean |shaded - analytic| = {mean:.4}; made {made:?}");
        assert!(mean < tol, "{method:?}: {mean}");
        // Against no bump at all the error is far larger: the test can fail.
        let (flat, _) = renderer.render(&quad_scene(None, 0)).unwrap();
        let flat_err = error(&flat);
        eprintln!("no bump: {flat_err:.4}");
        assert!(flat_err > 1.5 * mean, "no bump: {flat_err}");
    }
    drop(renderer);
    common::finish(ctx);
}

/// `[object.materials."a"] normal_map = { y = "-y" }` reads one material's own MTL `norm` map
/// as DirectX-style and leaves the other as it was: the same image as flipping that map's
/// green channel on disk and reading it +y.
#[test]
fn one_materials_normal_map_convention_can_be_set_apart() {
    let d = tempfile::tempdir().unwrap();
    let map = |g: fn(u32, u32) -> u8| image::RgbImage::from_fn(16, 16, |x, y| image::Rgb([128, g(x, y), 220]));
    map(|_, y| (40 + y * 10) as u8).save(d.path().join("n.png")).unwrap();
    map(|_, y| 255 - (40 + y * 10) as u8).save(d.path().join("flipped.png")).unwrap();
    let obj = "mtllib m.mtl\nv -2 -1 0\nv 0 -1 0\nv 0 1 0\nv -2 1 0\nv 2 -1 0\nv 2 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n\
               usemtl a\nf 1/1/1 2/2/1 3/3/1 4/4/1\nusemtl b\nf 2/1/1 5/2/1 6/3/1 3/4/1\n";
    std::fs::write(d.path().join("m.obj"), obj).unwrap();
    std::fs::write(d.path().join("m.mtl"), "newmtl a\nKd 0.8 0.8 0.8\nnorm n.png\nnewmtl b\nKd 0.8 0.8 0.8\nnorm n.png\n").unwrap();
    std::fs::write(d.path().join("f.mtl"), "newmtl a\nKd 0.8 0.8 0.8\nnorm flipped.png\nnewmtl b\nKd 0.8 0.8 0.8\nnorm n.png\n").unwrap();
    std::fs::write(d.path().join("f.obj"), obj.replace("mtllib m.mtl", "mtllib f.mtl")).unwrap();
    let scene = |mesh: &str, extra: &str| {
        format!("[output]\nsize = [64, 32]\nsamples = 1\n[camera]\neye = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n[[light]]\ndirection = [0.0, -0.7, -0.7]\n[[object]]\nmesh = \"{mesh}\"\n{extra}")
    };
    std::fs::write(d.path().join("set.toml"), scene("m.obj", "[object.materials.\"a\"]\nnormal_map = { y = \"-y\" }\n")).unwrap();
    std::fs::write(d.path().join("disk.toml"), scene("f.obj", "")).unwrap();
    std::fs::write(d.path().join("plain.toml"), scene("m.obj", "")).unwrap();
    for s in ["set", "disk", "plain"] {
        let o = common::ashlar(d.path(), &["render", &format!("{s}.toml"), "-o", &format!("{s}.png")]);
        assert!(o.status.success(), "{s}: {}", String::from_utf8_lossy(&o.stderr));
    }
    let img = |s: &str| image::open(d.path().join(format!("{s}.png"))).unwrap().to_rgb8();
    let (set, disk, plain) = (img("set"), img("disk"), img("plain"));
    let max_diff = |a: &image::RgbImage, b: &image::RgbImage, x0: u32, x1: u32| {
        (x0..x1).flat_map(|x| (0..32).map(move |y| (x, y))).map(|(x, y)| (0..3).map(|c| a.get_pixel(x, y)[c].abs_diff(b.get_pixel(x, y)[c])).max().unwrap()).max().unwrap()
    };
    assert!(max_diff(&set, &disk, 0, 64) <= 1, "set apart = flipped on disk");
    assert!(max_diff(&set, &plain, 0, 32) > 8, "material a changed");
    assert_eq!(max_diff(&set, &plain, 40, 64), 0, "material b did not");
    // A material that does not exist, or has no map to change, is named with the line.
    std::fs::write(d.path().join("bad.toml"), scene("m.obj", "[object.materials.\"stone\"]\nnormal_map = { y = \"-y\" }\n")).unwrap();
    let o = common::ashlar(d.path(), &["render", "bad.toml", "-o", "bad.png"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.code() == Some(2) && err.contains("bad.toml:11") && err.contains("stone") && err.contains("a, b"), "{err}");
}

/// A normal map beside a height map (MTL `norm` and `bump`) whose green runs against the
/// heights' slope gets a warning that names the map and the convention it looks like; the
/// same map read with that convention, and a map that agrees, get none.
#[test]
fn a_normal_map_against_its_height_map_is_named_as_the_other_convention() {
    let d = tempfile::tempdir().unwrap();
    let save = |img: ashlar::asset::image::TexelImage, name: &str, flip_green: bool| {
        let ashlar::asset::image::Texels::Rgba8(mut t) = img.texels else { panic!() };
        if flip_green {
            t.chunks_exact_mut(4).for_each(|p| p[1] = 255 - p[1]);
        }
        image::RgbaImage::from_raw(img.width, img.height, t).unwrap().save(d.path().join(name)).unwrap();
    };
    save(ashlar::model::normal_map::bump_map(64, 4), "gl.png", false);
    save(ashlar::model::normal_map::bump_map(64, 4), "dx.png", true);
    save(ashlar::model::bump_map::height_bumps(64, 4), "h.png", false);
    let obj = |mtl: &str| format!("mtllib {mtl}\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nusemtl a\nf 1/1/1 2/2/1 3/3/1 4/4/1\n");
    for (name, map) in [("gl", "gl.png"), ("dx", "dx.png")] {
        std::fs::write(d.path().join(format!("{name}.mtl")), format!("newmtl a\nKd 0.8 0.8 0.8\nnorm {map}\nbump h.png\n")).unwrap();
        std::fs::write(d.path().join(format!("{name}.obj")), obj(&format!("{name}.mtl"))).unwrap();
    }
    let scene = |mesh: &str, extra: &str| format!("[output]\nsize = [16, 16]\n[[object]]\nmesh = \"{mesh}\"\n{extra}");
    std::fs::write(d.path().join("gl.toml"), scene("gl.obj", "")).unwrap();
    std::fs::write(d.path().join("dx.toml"), scene("dx.obj", "")).unwrap();
    std::fs::write(d.path().join("dx-set.toml"), scene("dx.obj", "[object.materials.\"a\"]\nnormal_map = { y = \"-y\" }\n")).unwrap();
    let warned = |s: &str| {
        let o = common::ashlar(d.path(), &["render", &format!("{s}.toml"), "-o", &format!("{s}-render.png")]);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(o.status.success(), "{s}: {err}");
        err.lines().find(|l| l.contains("looks")).map(str::to_owned)
    };
    let dx = warned("dx").expect("a DirectX-style map read +y is named");
    assert!(dx.starts_with("warning: ") && dx.contains("dx.png") && dx.contains("`a`") && dx.contains("DirectX-style") && dx.contains("y = \"-y\""), "{dx}");
    assert_eq!(warned("gl"), None, "an OpenGL-style map read +y agrees");
    assert_eq!(warned("dx-set"), None, "the DirectX-style map read -y agrees");
}
