//! MTL's map_Ka, map_Ks, map_Ns, map_Ke and map_d on the GPU: each scales the value it maps,
//! exactly as the constant would; map_d cuts out or blends, blended draws sorted back to front.

use crate::common;

use ashlar::model::{AlphaMode, Channel, Object, Scene, TextureSource, TextureUnit, UnitRole};
use ashlar::{Frame, RenderOptions, Renderer};
use common::normal_maps::{lin, mean_diff, quad_scene, N};
use glam::{Mat4, Vec3};

fn unit(source: TextureSource, role: UnitRole, linear: bool) -> TextureUnit {
    let mut u = TextureUnit::new(ashlar::model::Texture::new(source));
    u.role = role;
    if linear {
        u.texture.color_space = ashlar::model::ColorSpace::Linear;
    }
    u
}

fn max_diff(a: &Frame, b: &Frame) -> u8 {
    a.rgba.iter().zip(&b.rgba).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0)
}

fn px(f: &Frame, x: u32, y: u32) -> [f64; 3] {
    let at = ((y * N + x) * 4) as usize;
    [lin(f.rgba[at]), lin(f.rgba[at + 1]), lin(f.rgba[at + 2])]
}

#[test]
fn role_maps_scale_what_they_map_as_the_constant_would() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let lit = |edit: &dyn Fn(&mut ashlar::model::Material)| {
        let mut s = quad_scene(None, 0);
        let m = &mut s.objects[0].mesh.materials[0];
        (m.specular, m.shininess, m.ambient, m.diffuse) = ([1.0; 3], 40.0, [1.0; 3], [0.3; 3]);
        edit(m);
        renderer.render(&s).unwrap().0
    };
    // 0.5 stored as an sRGB colour decodes to 0.5029 (texel 188); as data, 128 is 0.50196.
    let (srgb_half, data_half) = (ashlar::color::srgb_to_linear(188.0 / 255.0), 128.0 / 255.0);
    let cases: [(&str, Box<dyn Fn(&mut ashlar::model::Material)>, Box<dyn Fn(&mut ashlar::model::Material)>); 4] = [
        (
            "map_Ks",
            Box::new(move |m| m.specular = [srgb_half; 3]),
            Box::new(|m| m.units.push(unit(TextureSource::Solid([0.5, 0.5, 0.5, 1.0]), UnitRole::Specular, false))),
        ),
        (
            "map_Ns",
            Box::new(move |m| m.shininess = 40.0 * data_half),
            Box::new(|m| m.units.push(unit(TextureSource::Solid([0.5, 0.5, 0.5, 1.0]), UnitRole::Shininess, true))),
        ),
        (
            "map_Ka",
            Box::new(move |m| m.ambient = [srgb_half; 3]),
            Box::new(|m| m.units.push(unit(TextureSource::Solid([0.5, 0.5, 0.5, 1.0]), UnitRole::Ambient, false))),
        ),
        (
            "map_Ke",
            Box::new(|m| m.emission = [0.0, 0.0, 0.2]),
            Box::new(|m| {
                m.emission = [0.0, 0.0, 1.0];
                m.units.push(unit(TextureSource::Solid([1.0, 1.0, 0.2, 1.0]), UnitRole::Emission, false));
            }),
        ),
    ];
    let plain = lit(&|_| {});
    for (name, constant, mapped) in &cases {
        let (a, b) = (lit(constant.as_ref()), lit(mapped.as_ref()));
        let (mean, max, moved) = (mean_diff(&a, &b), max_diff(&a, &b), mean_diff(&a, &plain));
        eprintln!("{name}: mapped vs constant mean {mean:.3}, max {max} (8-bit); the constant moves the image by {moved:.2}");
        assert!(moved > 1.0, "{name}: the constant must change the image for the test to mean anything");
        assert!(mean < 0.25 && max <= 3, "{name}: mean {mean}, max {max}");
    }
    drop(renderer);
    common::finish(ctx);
}

/// The quad at depth `z` (the camera looks from +Z), unlit in `color` with opacity `d`.
fn panel(name: &str, z: f32, color: [f32; 3], d: f32) -> Object {
    let mut o = quad_scene(None, 0).objects.remove(0);
    o.name = name.into();
    o.transform = Mat4::from_translation(Vec3::new(0.0, 0.0, z));
    let m = &mut o.mesh.materials[0];
    (m.diffuse, m.dissolve, m.unlit, m.alpha) = (color, d, true, if d < 1.0 { AlphaMode::Blend } else { AlphaMode::Opaque });
    o
}

fn panels(objects: Vec<Object>) -> Scene {
    let mut s = quad_scene(None, 0);
    s.objects = objects;
    s.output.background = [0.0; 3];
    s
}

#[test]
fn blended_draws_go_back_to_front_whatever_the_scene_order() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    // Near first in the scene: drawing in scene order would put green over blue.
    let near = panel("near", 0.2, [0.0, 0.0, 1.0], 0.5);
    let far = panel("far", -0.2, [0.0, 1.0, 0.0], 0.5);
    for (order, objects) in [("near first", vec![near.clone(), far.clone()]), ("far first", vec![far.clone(), near.clone()])] {
        let (f, _, made) = renderer.render_reported(&panels(objects)).unwrap();
        let c = px(&f, N / 2, N / 2);
        eprintln!("{order}: centre {c:?}; {made:?}");
        assert!(made.iter().any(|l| l.contains("blended draws: 2")), "{made:?}");
        // Blue (0.5) over green-over-black (0.25).
        assert!((c[1] - 0.25).abs() < 0.01 && (c[2] - 0.5).abs() < 0.01 && c[0] < 0.01, "{order}: {c:?}");
    }
    // An opaque panel in front hides a blended one behind it: depth is tested.
    let (f, _) = renderer.render(&panels(vec![panel("front", 0.2, [1.0, 0.0, 0.0], 1.0), far])).unwrap();
    let c = px(&f, N / 2, N / 2);
    assert!(c[0] > 0.99 && c[1] < 0.01, "{c:?}");
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn map_d_cuts_out_hard_masks_and_the_hole_shows_what_is_behind() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let mut front = panel("front", 0.2, [0.0, 0.0, 1.0], 1.0);
    // 2x1 texels: left alpha 0, right 255, read from the alpha channel; nearest so the edge is
    // exact.
    let mut mask = unit(TextureSource::Texels { width: 2, height: 1, rgba: vec![255, 255, 255, 0, 255, 255, 255, 255] }, UnitRole::Alpha, true);
    mask.channel = Some(Channel::A);
    mask.sampler.mag = ashlar::model::MagFilter::Nearest;
    mask.sampler.min = ashlar::model::MinFilter::Nearest;
    front.mesh.materials[0].units.push(mask);
    front.mesh.materials[0].alpha = AlphaMode::Cutout;
    let back = panel("back", -0.2, [1.0, 0.0, 0.0], 1.0);
    let (f, _, made) = renderer.render_reported(&panels(vec![front, back])).unwrap();
    eprintln!("{made:?}");
    assert!(made[0].contains("units1-8+cutout") && made[0].contains("units0"), "{made:?}");
    let (left, right) = (px(&f, N / 2 - 10, N / 2), px(&f, N / 2 + 10, N / 2));
    assert!(left[0] > 0.99 && left[2] < 0.01, "the hole shows the red panel behind: {left:?}");
    assert!(right[2] > 0.99 && right[0] < 0.01, "the rest is the blue panel: {right:?}");
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn scene_units_with_a_role_replace_the_mtl_units_of_that_role_only() {
    let dir = common::target_dir().join("material-maps-scene");
    std::fs::create_dir_all(&dir).unwrap();
    common::quad_obj(&dir, "m");
    std::fs::write(dir.join("q.mtl"), "newmtl m\nKs 1 1 1\nmap_Kd kd.png\nmap_Ks ks.png\n").unwrap();
    for f in ["kd.png", "ks.png"] {
        image::RgbaImage::from_pixel(2, 2, image::Rgba([200, 200, 200, 255])).save(dir.join(f)).unwrap();
    }
    let scene = "[[object]]\nmesh = \"q.obj\"\n[[object.texture]]\nsource = { color = [0.2, 0.2, 0.2, 1.0] }\nrole = \"shininess\"\nchannel = \"r\"\n";
    std::fs::write(dir.join("s.toml"), scene).unwrap();
    let s = Scene::load(&dir.join("s.toml")).unwrap();
    let m = &s.objects[0].mesh.materials[0];
    let roles: Vec<_> = m.units.iter().map(|u| (u.role, u.channel)).collect();
    assert_eq!(roles, [(UnitRole::Color, None), (UnitRole::Shininess, Some(Channel::R)), (UnitRole::Specular, None)]);
    assert_eq!(m.units[1].texture.color_space, ashlar::model::ColorSpace::Linear, "shininess is data");
    let bad = "[[object]]\nmesh = \"q.obj\"\n[[object.texture]]\nsource = \"kd.png\"\nrole = \"gloss\"\n";
    std::fs::write(dir.join("bad.toml"), bad).unwrap();
    let e = Scene::load(&dir.join("bad.toml")).unwrap_err().to_string();
    assert!(e.contains("bad.toml:3") && e.contains("gloss") && e.contains("specular"), "{e}");
}
