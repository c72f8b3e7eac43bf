//! Cube maps and environment mapping: the skybox looks the way the spec's face table and the
//! stated equirectangular convention say, reflections and refractions follow the analytic
//! sphere, the GPU conversion agrees with the CPU reference, and the faces meet at their seams.

use crate::common;

use std::path::Path;

use ashlar::model::cubemap::{direction, equirect_direction, face_of, seam_ratio, Face, FACES};
use ashlar::model::Scene;
use ashlar::render::{CubeMade, CubeOptions};
use ashlar::{Frame, RenderOptions, Renderer};
use common::envmaps::write_gradient_exr;
use glam::DVec3;

/// One saturated colour per face, in layer order (+X red, −X cyan, +Y green, −Y magenta,
/// +Z blue, −Z yellow): 0 and 255 read the same in sRGB and linear.
const COLOURS: [[u8; 3]; 6] = [[255, 0, 0], [0, 255, 255], [0, 255, 0], [255, 0, 255], [0, 0, 255], [255, 255, 0]];

fn colour_of(d: DVec3) -> [u8; 3] {
    COLOURS[face_of(d).0.layer()]
}

/// Six solid faces of `n`² in `dir`, named px.png .. nz.png.
fn write_faces(dir: &Path, n: u32) {
    for f in FACES {
        let c = COLOURS[f.layer()];
        image::RgbaImage::from_pixel(n, n, image::Rgba([c[0], c[1], c[2], 255])).save(dir.join(format!("{}.png", f.stem()))).unwrap();
    }
}

/// An equirectangular PNG coloured by the face each texel's direction selects, made from the
/// convention itself (`equirect_direction`), not from ashlar's conversion.
fn write_equirect_faces(path: &Path, w: u32) {
    let h = w / 2;
    let img = image::RgbaImage::from_fn(w, h, |x, y| {
        let c = colour_of(equirect_direction((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64));
        image::Rgba([c[0], c[1], c[2], 255])
    });
    img.save(path).unwrap();
}

fn faces_source() -> &'static str {
    r#"{ faces = ["px.png", "nx.png", "py.png", "ny.png", "pz.png", "nz.png"] }"#
}

/// A scene file looking from the origin along `d` at the skybox of `source`.
fn sky_scene(dir: &Path, source: &str, d: DVec3, extra: &str) -> Scene {
    let up = if d.y.abs() > 0.9 * d.length() { "[0.0, 0.0, -1.0]" } else { "[0.0, 1.0, 0.0]" };
    let text = format!(
        "[output]\nsize = [15, 15]\nsamples = 1\n[camera]\neye = [0.0, 0.0, 0.0]\ntarget = [{}, {}, {}]\nup = {up}\nfov_y = 10.0\n[environment]\nsource = {source}\n{extra}\n",
        d.x, d.y, d.z
    );
    let path = dir.join("sky.toml");
    std::fs::write(&path, text).unwrap();
    Scene::load(&path).unwrap()
}

fn centre(f: &Frame) -> [u8; 3] {
    let i = ((f.height / 2 * f.width + f.width / 2) * 4) as usize;
    [f.rgba[i], f.rgba[i + 1], f.rgba[i + 2]]
}

fn near(a: [u8; 3], b: [u8; 3], tol: u8) -> bool {
    (0..3).all(|c| a[c].abs_diff(b[c]) <= tol)
}

const LOOKS: [[f64; 3]; 9] = [
    [1.0, 0.0, 0.0],
    [-1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, -1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 0.0, -1.0],
    [1.0, 0.5, 0.25],
    [-0.3, 1.0, 0.6],
    [0.2, -0.4, -1.0],
];

#[test]
fn skybox_looks_where_the_face_table_and_the_equirect_convention_say() {
    let dir = tempfile::tempdir().unwrap();
    write_faces(dir.path(), 16);
    write_equirect_faces(&dir.path().join("equi.png"), 512);
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    for look in LOOKS {
        let d = DVec3::from(look);
        for source in [faces_source(), "\"equi.png\""] {
            let (frame, _) = renderer.render(&sky_scene(dir.path(), source, d, "")).unwrap();
            let got = centre(&frame);
            assert!(near(got, colour_of(d), 2), "looking along {d:?} at {source}: {got:?}, expected {:?}", colour_of(d));
        }
    }
    // rotate_y turns the environment: +90° shows along −X what the map has along −Z.
    let (frame, _) = renderer.render(&sky_scene(dir.path(), faces_source(), DVec3::NEG_X, "rotate_y = 90.0")).unwrap();
    assert!(near(centre(&frame), COLOURS[Face::NegZ.layer()], 2), "rotated: {:?}", centre(&frame));
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn cube_maps_filter_seamlessly_across_faces() {
    // Solid 8² faces, looking exactly at the +X/+Z edge, magnified: with seamless filtering
    // the colour crosses the edge through mixtures of both faces; per-face clamping would
    // jump from pure red to pure blue.
    let dir = tempfile::tempdir().unwrap();
    write_faces(dir.path(), 8);
    let text = format!(
        "[output]\nsize = [64, 8]\nsamples = 1\n[camera]\neye = [0.0, 0.0, 0.0]\ntarget = [1.0, 0.0, 1.0]\nfov_y = 2.0\n[environment]\nsource = {}\n",
        faces_source()
    );
    std::fs::write(dir.path().join("edge.toml"), text).unwrap();
    let scene = Scene::load(&dir.path().join("edge.toml")).unwrap();
    let ctx = common::context(None);
    let (frame, _) = ashlar::render(&ctx, &scene).unwrap();
    let row: Vec<[u8; 3]> = (0..64).map(|x| {
        let i = ((4 * 64 + x) * 4) as usize;
        [frame.rgba[i], frame.rgba[i + 1], frame.rgba[i + 2]]
    }).collect();
    let mixed = row.iter().filter(|p| p[0] > 40 && p[2] > 40 && p[1] < 10).count();
    assert!(mixed >= 16, "expected a band of red-blue mixtures across the edge: {row:?}");
    // Ends: the faces either side (+X on the left looking along (1, 0, 1) with +Y up).
    assert!(row[0][0] > row[0][2] && row[63][2] > row[63][0], "{:?} .. {:?}", row[0], row[63]);
    common::finish(ctx);
}

/// A 64² render of a unit sphere at the origin from (0, 0, 4) with `table`, in a faces skybox.
fn sphere_scene(dir: &Path, source: &str, table: &str, samples: u32) -> Scene {
    let text = format!(
        "[output]\nsize = [64, 64]\nsamples = {samples}\n[camera]\neye = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 30.0\n\
         [environment]\nsource = {source}\n[[object]]\nmesh = \"sphere\"\n{table}\n"
    );
    let path = dir.join("sphere.toml");
    std::fs::write(&path, text).unwrap();
    Scene::load(&path).unwrap()
}

/// The view ray through pixel (x, y) of the sphere scene, and where it meets the unit sphere.
fn ray_hit(x: u32, y: u32) -> (DVec3, Option<DVec3>) {
    let t = (15.0f64).to_radians().tan();
    let (u, v) = ((x as f64 + 0.5) / 32.0 - 1.0, 1.0 - (y as f64 + 0.5) / 32.0);
    let d = DVec3::new(u * t, v * t, -1.0).normalize();
    let o = DVec3::new(0.0, 0.0, 4.0);
    let b = o.dot(d);
    let disc = b * b - (o.length_squared() - 1.0);
    (d, (disc > 0.0).then(|| o + d * (-b - disc.sqrt())))
}

/// Whether a direction's face is unambiguous: its major axis clearly beats the others.
fn clear_face(d: DVec3) -> bool {
    let mut a = [d.x.abs(), d.y.abs(), d.z.abs()];
    a.sort_by(f64::total_cmp);
    a[2] > 1.3 * a[1]
}

#[test]
fn a_mirror_sphere_reflects_what_the_analytic_sphere_would() {
    let dir = tempfile::tempdir().unwrap();
    write_faces(dir.path(), 16);
    let ctx = common::context(None);
    let (frame, _) = ashlar::render(&ctx, &sphere_scene(dir.path(), faces_source(), "[object.environment]\nmode = \"reflect\"", 1)).unwrap();
    let (mut checked, mut wrong) = (0, Vec::new());
    for y in 0..64 {
        for x in 0..64 {
            let (d, Some(p)) = ray_hit(x, y) else { continue };
            let n = p.normalize();
            if d.dot(n).abs() < 0.3 {
                continue; // near the silhouette, tessellation moves the normal most
            }
            let r = d - 2.0 * d.dot(n) * n;
            if !clear_face(r) {
                continue;
            }
            checked += 1;
            let i = ((y * 64 + x) * 4) as usize;
            let got = [frame.rgba[i], frame.rgba[i + 1], frame.rgba[i + 2]];
            if !near(got, colour_of(r), 12) {
                wrong.push((x, y, got, colour_of(r)));
            }
        }
    }
    assert!(checked > 1000, "{checked}");
    assert!(wrong.len() * 100 <= checked, "{} of {checked} pixels reflect the wrong face: {:?}", wrong.len(), &wrong[..wrong.len().min(8)]);
    common::finish(ctx);
}

fn mean_and_worst(a: &Frame, b: &Frame) -> (f64, u8) {
    let diffs: Vec<u8> = a.rgba.iter().zip(&b.rgba).map(|(x, y)| x.abs_diff(*y)).collect();
    (diffs.iter().map(|&d| d as f64).sum::<f64>() / diffs.len() as f64, diffs.iter().copied().max().unwrap_or(0))
}

#[test]
fn refraction_with_ior_1_looks_straight_through_and_fresnel_has_its_limits() {
    let dir = tempfile::tempdir().unwrap();
    write_gradient_exr(&dir.path().join("grad.exr"), 256);
    let src = "\"grad.exr\"";
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let render = |table: &str| renderer.render(&sphere_scene(dir.path(), src, table, 1)).unwrap().0;
    // The sky alone: an object that shows no environment and is pushed out of view.
    let mut sky = sphere_scene(dir.path(), src, "", 1);
    sky.objects[0].transform = glam::Mat4::from_translation(glam::Vec3::new(0.0, 0.0, 100.0));
    let (sky, _) = renderer.render(&sky).unwrap();
    let glass = render("[object.environment]\nmode = \"refract\"\nior = 1.0");
    let (mean, worst) = mean_and_worst(&sky, &glass);
    assert!(mean < 0.3 && worst <= 6, "ior 1 must vanish into the sky: mean {mean:.3}, worst {worst}");

    // Fresnel at ior 1 is all refraction at normal incidence (F0 = 0): the sphere's centre is
    // the sky's; towards grazing angles Schlick's term turns it into the mirror.
    let fresnel = render("[object.environment]\nmode = \"fresnel\"\nior = 1.0");
    let mirror = render("[object.environment]\nmode = \"reflect\"");
    assert!(near(centre(&fresnel), centre(&sky), 2), "{:?} vs {:?}", centre(&fresnel), centre(&sky));
    let (mut grazing, mut close) = (0, 0);
    for y in 0..64 {
        for x in 0..64 {
            let (d, Some(p)) = ray_hit(x, y) else { continue };
            let c = -d.dot(p.normalize());
            if c > 0.12 {
                continue;
            }
            grazing += 1;
            let i = ((y * 64 + x) * 4) as usize;
            let (f, m) = (&fresnel.rgba[i..i + 3], &mirror.rgba[i..i + 3]);
            if (0..3).all(|k| f[k].abs_diff(m[k]) <= 24) {
                close += 1;
            }
        }
    }
    assert!(grazing > 20 && close * 10 >= grazing * 8, "grazing pixels near the mirror: {close} of {grazing}");
    // A huge ior makes F0 about 1: fresnel is the mirror everywhere.
    let metal = render("[object.environment]\nmode = \"fresnel\"\nior = 10000.0");
    let (mean, worst) = mean_and_worst(&metal, &mirror);
    assert!(mean < 0.3 && worst <= 4, "ior 1e4 fresnel vs mirror: mean {mean:.3}, worst {worst}");
    // mix = 0 is Blinn-Phong alone, exactly as without the table.
    let plain = render("");
    let unmixed = render("[object.environment]\nmode = \"reflect\"\nmix = 0.0");
    assert_eq!(plain, unmixed, "mix = 0 must show only the Blinn-Phong terms");
    drop(renderer);
    common::finish(ctx);
}

/// Bakes `source` (a file in tests/assets or a temp file) at `size` with every level.
fn bake(renderer: &Renderer, source: &Path, size: u32, cpu: bool) -> ashlar::render::CubeReadback {
    let mut env = ashlar::model::Environment::new(ashlar::model::EnvironmentSource::Equirect(source.to_path_buf()));
    env.size = Some(size);
    env.decode(16384, 16384).unwrap();
    renderer.read_cube(&env, &CubeOptions { cpu_conversion: cpu, ..CubeOptions::default() }, true).unwrap()
}

#[test]
fn gpu_conversion_agrees_with_the_cpu_reference() {
    let dir = tempfile::tempdir().unwrap();
    let grad = dir.path().join("grad.exr");
    write_gradient_exr(&grad, 512);
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    for (path, tol) in [(grad, 2e-3), (common::asset("hdri/courtyard.exr"), 3e-3)] {
        let gpu = bake(&renderer, &path, 32, false);
        let cpu = bake(&renderer, &path, 32, true);
        assert_eq!((gpu.made, cpu.made), (CubeMade::GpuConverted, CubeMade::CpuConverted));
        let (a, b) = (gpu.levels[0].faces(), cpu.levels[0].faces());
        let (mut sum, mut scale) = (0.0f64, 0.0f64);
        for f in 0..6 {
            for (x, y) in a.faces[f].iter().zip(&b.faces[f]) {
                sum += (x - y).abs() as f64;
                scale += y.abs() as f64;
            }
        }
        let rel = sum / scale.max(1e-9);
        eprintln!("{}: GPU vs CPU conversion, mean relative difference {rel:.2e}", path.display());
        assert!(rel < tol, "{}: {rel}", path.display());
    }
    // A smooth field's faces hold their own directions.
    let cube = bake(&renderer, &dir.path().join("grad.exr"), 16, false).levels[0].faces();
    for face in FACES {
        let d = direction(face, 0.5 / 16.0, 0.5 / 16.0).normalize();
        let got = &cube.faces[face.layer()][0..3];
        for c in 0..3 {
            assert!((got[c] as f64 - (0.5 + 0.5 * d[c])).abs() < 0.01, "{face:?} corner texel {got:?} vs {d:?}");
        }
    }
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn converted_hdris_and_a_gradient_meet_at_their_seams_on_every_level() {
    let dir = tempfile::tempdir().unwrap();
    let grad = dir.path().join("grad.exr");
    write_gradient_exr(&grad, 512);
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    for path in [common::asset("hdri/courtyard.exr"), common::asset("hdri/city.exr"), grad] {
        let cube = bake(&renderer, &path, 128, false);
        let ratios: Vec<f64> = cube.levels.iter().filter(|l| l.size >= 4).map(|l| seam_ratio(&l.faces())).collect();
        eprintln!("{}: seam ratio by level {ratios:.3?}", path.display());
        assert_eq!(ratios.len(), 6, "128 down to 4");
        for (level, r) in ratios.iter().enumerate() {
            assert!((0.5..1.5).contains(r), "{} level {level}: seam ratio {r:.3}", path.display());
        }
    }
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn courtyard_skybox_mirror_and_glass_spheres_match_their_goldens() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    for name in ["courtyard-skybox", "courtyard-mirror", "courtyard-glass"] {
        let scene = Scene::load(&common::asset(&format!("hdri/{name}.toml"))).unwrap();
        let (frame, _) = renderer.render(&scene).unwrap();
        common::golden::check(name, &frame);
    }
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn naga_and_glslang_environment_shaders_render_alike() {
    // The conversion (compute), skybox and fresnel permutation, from each compiler's SPIR-V.
    let scene = Scene::load(&common::asset("hdri/courtyard-glass.toml")).unwrap();
    let frames: Vec<Frame> = [ashlar::ShaderCompiler::Glslang, ashlar::ShaderCompiler::Naga]
        .into_iter()
        .map(|c| {
            let ctx = common::context(Some(c));
            let (f, _) = ashlar::render(&ctx, &scene).unwrap();
            common::finish(ctx);
            f
        })
        .collect();
    if let Err(e) = common::golden::agree(&frames[0], &frames[1]) {
        panic!("naga vs glslang: {e}");
    }
}

fn srgb_to_linear(v: u8) -> f64 {
    ashlar::color::srgb_to_linear(v as f32 / 255.0) as f64
}

#[test]
fn irradiance_from_sh_lights_a_white_sphere_as_the_sky_would() {
    // Sky of radiance 1 above the horizon and 0 below. A white Lambertian surface facing up
    // reflects E/π = 1, one facing the horizon 1/2 (exactly, by symmetry), one facing down 0.
    // Nine coefficients truncate only odd bands above 1, whose cosine-lobe factor is zero,
    // and band 4 onwards, which is small.
    let dir = tempfile::tempdir().unwrap();
    image::Rgba32FImage::from_fn(256, 128, |_, y| if y < 64 { image::Rgba([1.0, 1.0, 1.0, 1.0]) } else { image::Rgba([0.0, 0.0, 0.0, 1.0]) })
        .save(dir.path().join("sky.exr"))
        .unwrap();
    let table = "[object.environment]\nmix = 0.0\nirradiance = true\n[[light]]\ndirection = [0.0, -1.0, 0.0]\ncolor = [0.0, 0.0, 0.0]";
    let ctx = common::context(None);
    let (f, _) = ashlar::render(&ctx, &sphere_scene(dir.path(), "\"sky.exr\"", table, 1)).unwrap();
    // For this sky E(n)/π is (1 + n.y) / 2 exactly: bands 0 and 1 only, which nine
    // coefficients hold. Judge every pixel well inside the analytic sphere.
    let (mut worst, mut checked) = (0.0f64, 0);
    for y in 0..64 {
        for x in 0..64 {
            let (d, Some(p)) = ray_hit(x, y) else { continue };
            let n = p.normalize();
            if -d.dot(n) < 0.3 {
                continue;
            }
            let got = srgb_to_linear(f.rgba[((y * 64 + x) * 4) as usize]);
            worst = worst.max((got - (1.0 + n.y) / 2.0).abs());
            checked += 1;
        }
    }
    eprintln!("E/pi against (1 + n.y) / 2 over {checked} pixels: worst {worst:.4}");
    assert!(checked > 1000 && worst < 0.03, "worst {worst} over {checked}");
    common::finish(ctx);
}

#[test]
fn glossy_levels_blur_with_lower_ns_and_keep_a_uniform_sky_uniform() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let base = Scene::load(&common::asset("hdri/courtyard-mirror.toml")).unwrap();
    let with_ns = |ns: f32, glossy: bool| {
        let mut s = base.clone();
        let o = &mut s.objects[0];
        o.mesh.materials.iter_mut().for_each(|m| m.shininess = ns);
        o.environment.as_mut().unwrap().glossy = glossy;
        s.environment.as_mut().unwrap().skybox = false;
        renderer.render(&s).unwrap().0
    };
    // Contrast inside the sphere (its centre 40x40 pixels): sharper Ns, more contrast.
    let contrast = |f: &Frame| {
        let px: Vec<f64> = (40..80).flat_map(|y| (60..100).map(move |x| (x, y))).map(|(x, y)| f.rgba[((y * 160 + x) * 4 + 1) as usize] as f64).collect();
        let mean = px.iter().sum::<f64>() / px.len() as f64;
        (px.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / px.len() as f64).sqrt()
    };
    let c: Vec<f64> = [1e5, 200.0, 20.0, 1.0].into_iter().map(|ns| contrast(&with_ns(ns, true))).collect();
    let sharp = contrast(&with_ns(1.0, false));
    eprintln!("contrast by Ns 1e5, 200, 20, 1: {c:.1?}; sharp mirror {sharp:.1}");
    assert!(c.windows(2).all(|w| w[0] > w[1]), "lower Ns must blur more: {c:?}");
    assert!(c[0] > 0.6 * sharp, "Ns 1e5 is nearly a mirror: {} vs {sharp}", c[0]);
    assert!(c[3] < 0.3 * sharp, "Ns 1 is broadly blurred: {} vs {sharp}", c[3]);
    // A uniform sky stays uniform at every level: the lobe's weights are normalised.
    let dir = tempfile::tempdir().unwrap();
    image::Rgba32FImage::from_pixel(64, 32, image::Rgba([0.25, 0.25, 0.25, 1.0])).save(dir.path().join("grey.exr")).unwrap();
    let mut s = sphere_scene(dir.path(), "\"grey.exr\"", "[object.environment]\nglossy = true", 1);
    s.objects[0].mesh.materials.iter_mut().for_each(|m| m.shininess = 20.0);
    let (f, _) = renderer.render(&s).unwrap();
    let want = (ashlar::color::linear_to_srgb(0.25) * 255.0).round() as u8;
    for (x, y) in [(32, 32), (25, 28), (40, 38)] {
        let got = f.rgba[((y * 64 + x) * 4) as usize];
        assert!(got.abs_diff(want) <= 2, "({x}, {y}): {got} vs {want}");
    }
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn mtl_refl_cube_faces_make_a_mirror_of_the_material_and_nothing_unused_is_made() {
    // The seed cube OBJ with its material's six refl faces: a mirror with no [environment],
    // its faces mapped cube_right = +X ... cube_front = -Z.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_faces(d, 8);
    let names = [("right", "px"), ("left", "nx"), ("top", "py"), ("bottom", "ny"), ("back", "pz"), ("front", "nz")];
    let refl: String = names.iter().map(|(t, f)| format!("refl -type cube_{t} {f}.png\n")).collect();
    std::fs::write(d.join("m.mtl"), format!("newmtl mirror\nKd 0 0 0\nKs 1 1 1\n{refl}")).unwrap();
    let sphere = std::fs::read_to_string(common::asset("meshes/sphere_smooth.obj")).unwrap();
    let body: String = sphere.lines().filter(|l| !l.starts_with("mtllib") && !l.starts_with("usemtl")).map(|l| format!("{l}\n")).collect();
    std::fs::write(d.join("ball.obj"), format!("mtllib m.mtl\nusemtl mirror\n{body}")).unwrap();
    let scene_text = "[output]\nsize = [64, 64]\nsamples = 1\n[camera]\neye = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 30.0\n[[object]]\nmesh = \"ball.obj\"\n";
    std::fs::write(d.join("s.toml"), scene_text).unwrap();
    let scene = Scene::load(&d.join("s.toml")).unwrap();
    assert!(scene.objects[0].mesh.materials.iter().any(|m| m.environment.is_some()), "the refl lines became an environment");
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let target = ashlar::Target::new(ctx.device(), 64, 64, 1).unwrap();
    let prepared = renderer.prepare(&scene, &target).unwrap();
    assert_eq!((prepared.environment_count(), prepared.has_skybox()), (1, false));
    assert!(prepared.report().iter().any(|l| l.contains("environment of material mirror") && l.contains("no glossy lobes") && l.contains("no irradiance")), "{:?}", prepared.report());
    renderer.draw(&prepared, &target).unwrap();
    let f = renderer.read(&target).unwrap();
    // The sphere's centre reflects straight back at the camera: +Z, cube_back, blue.
    assert!(near(centre(&f), COLOURS[Face::PosZ.layer()], 24), "{:?}", centre(&f));
    drop(prepared);
    // An [environment] nothing draws or reads is not made: no skybox, no object using it.
    std::fs::write(d.join("unused.toml"), format!("{scene_text}[environment]\nsource = {}\nskybox = false\n", faces_source()).replace("ball.obj", "cube")).unwrap();
    let unused = Scene::load(&d.join("unused.toml")).unwrap();
    let prepared = renderer.prepare(&unused, &target).unwrap();
    assert_eq!((prepared.environment_count(), prepared.has_skybox(), prepared.pipeline_count()), (0, false, 1), "{:?}", prepared.report());
    drop(prepared);
    drop(target);
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn uploads_recorded_into_a_callers_command_buffer_run_the_compute_passes_too() {
    // Conversion, glossy chain and SH projection recorded with the draw into one command
    // buffer (as a host's would be) give the image the submitting path gives.
    let mut scene = Scene::load(&common::asset("hdri/courtyard-glass.toml")).unwrap();
    let mut second = scene.objects[0].clone();
    second.transform = glam::Mat4::from_translation(glam::Vec3::new(1.2, 0.0, -1.0));
    let e = second.environment.as_mut().unwrap();
    (e.glossy, e.irradiance, e.mix) = (true, true, 0.5);
    scene.objects.push(second);
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let (direct, _, made) = renderer.render_reported(&scene).unwrap();
    assert!(made.iter().any(|l| l.contains("converted on the GPU") && l.contains("glossy lobes") && l.contains("SH irradiance")), "{made:?}");
    let [w, h] = scene.output.size;
    let target = ashlar::Target::new(ctx.device(), w, h, scene.output.samples).unwrap();
    let (prepared, pending) = ctx
        .device()
        .one_shot(|cmd| {
            // SAFETY: `one_shot` hands a recording primary buffer of ashlar's queue family and
            // waits for it; scene and target outlive it.
            let (prepared, pending) = unsafe { renderer.prepare_recorded(&scene, &target, cmd) }.unwrap();
            unsafe { renderer.record(cmd, &prepared, &target) }.unwrap();
            Ok((prepared, pending))
        })
        .unwrap();
    // SAFETY: the command buffer has completed (one_shot waited for it).
    unsafe { pending.complete() };
    let recorded = renderer.read(&target).unwrap();
    assert_eq!(recorded, direct);
    drop(prepared);
    drop(target);
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn mtl_illum_3_to_7_mirror_the_scene_environment_and_0_to_2_do_not() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_faces(d, 8);
    let sphere = std::fs::read_to_string(common::asset("meshes/sphere_smooth.obj")).unwrap();
    let body: String = sphere.lines().filter(|l| !l.starts_with("mtllib") && !l.starts_with("usemtl")).map(|l| format!("{l}\n")).collect();
    std::fs::write(d.join("ball.obj"), format!("mtllib m.mtl\nusemtl shiny\n{body}")).unwrap();
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let mut centres = Vec::new();
    for illum in [2, 3, 7] {
        std::fs::write(d.join("m.mtl"), format!("newmtl shiny\nKd 0 0 0\nKa 0 0 0\nKs 1 1 1\nillum {illum}\n")).unwrap();
        let text = format!(
            "[output]\nsize = [64, 64]\nsamples = 1\n[camera]\neye = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 30.0\n\
             [environment]\nsource = {}\nskybox = false\n[[object]]\nmesh = \"ball.obj\"\n",
            faces_source()
        );
        std::fs::write(d.join("s.toml"), text).unwrap();
        let (f, _) = renderer.render(&Scene::load(&d.join("s.toml")).unwrap()).unwrap();
        centres.push(centre(&f));
    }
    // Straight back at the camera is +Z: blue, for illum 3 and 7; illum 2 is Blinn-Phong only
    // (black Kd and Ka, and a headlight's highlight is white, not blue).
    assert!(near(centres[1], COLOURS[Face::PosZ.layer()], 24) && near(centres[2], COLOURS[Face::PosZ.layer()], 24), "{centres:?}");
    assert!(!near(centres[0], COLOURS[Face::PosZ.layer()], 60), "{centres:?}");
    drop(renderer);
    common::finish(ctx);
}
