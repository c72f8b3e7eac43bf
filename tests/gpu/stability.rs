//! Where methods are known to break down: each test renders the failure case under validation,
//! into a float target where NaN would show, and bounds the error against an independent
//! reference (not merely that the code runs).
//!
//! The noise cases of issue 12 §4 (the period's wrap-around, far and negative coordinates, 16
//! octaves, aliasing above the Nyquist limit) are in tests/stability_noise.rs, and the solid
//! textures' (flat objects, octaves below the pixel, volumes read at their bounds) in
//! tests/stability_solid.rs: this file is at its size limit.

use crate::common;

use ashlar::color::srgb_to_linear;
use ashlar::gpu::{vk, Image, ImageDesc, Readback};
use ashlar::model::{CameraSpec, MinFilter, Scene, TextureSource, Wrap, MIN_FILTERS};
use ashlar::reference::{plane_reference, plane_scene};
use ashlar::{Context, Frame, HostTarget, RenderOptions, Renderer, Target};
use common::normal_maps as nm;
use glam::{Mat4, Vec3};

const BACKGROUND: [f32; 3] = [0.5, 0.6, 0.8];


/// `scene` drawn into an R16G16B16A16_SFLOAT target (linear colour, where a NaN survives):
/// RGBA per pixel.
fn float_frame(ctx: &Context, renderer: &Renderer, scene: &Scene) -> Vec<[f32; 4]> {
    let [w, h] = scene.output.size;
    let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
    let image = Image::new(ctx.device(), "stability float target", ImageDesc::d2(vk::Format::R16G16B16A16_SFLOAT, w, h, usage)).unwrap();
    let host = HostTarget {
        image: image.raw(),
        view: image.view(),
        format: vk::Format::R16G16B16A16_SFLOAT,
        extent: vk::Extent2D { width: w, height: h },
        samples: vk::SampleCountFlags::TYPE_1,
        entry: ashlar::Access::UNDEFINED,
        exit: ashlar::Access { layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL, stage: vk::PipelineStageFlags2::COPY, access: vk::AccessFlags2::TRANSFER_READ },
        depth: None,
    };
    // SAFETY: the image and view are live, described exactly, and outlive the target.
    let target = unsafe { Target::from_host(ctx.device(), &host) }.unwrap();
    let prepared = renderer.prepare(scene, &target).unwrap();
    renderer.draw(&prepared, &target).unwrap();
    let bytes = Readback::read(ctx.device(), target.output(), 0, 0, 8).unwrap();
    drop(prepared);
    drop(target);
    bytes.chunks_exact(8).map(|p| std::array::from_fn(|c| common::half(u16::from_le_bytes([p[2 * c], p[2 * c + 1]])))).collect()
}

fn assert_finite(pixels: &[[f32; 4]], what: &str) {
    let bad = pixels.iter().filter(|p| p.iter().any(|v| !v.is_finite())).count();
    assert_eq!(bad, 0, "{what}: {bad} pixels are NaN or infinite");
}

fn is_background(p: &[f32; 4]) -> bool {
    (0..3).all(|c| (p[c] - BACKGROUND[c]).abs() < 2e-3)
}


/// The receding plane with `rgba` (w×h) as its texture, sampled with `min`.
fn plane_with(size: [u32; 2], w: u32, h: u32, rgba: Vec<u8>, min: MinFilter) -> Scene {
    let mut s = plane_scene(size, min, 1.0, [0.0; 2]);
    for m in &mut s.objects[0].mesh.materials {
        m.units[0].texture.source = TextureSource::Texels { width: w, height: h, rgba: rgba.clone() };
    }
    s
}

#[test]
fn zero_area_triangles_in_uv_and_in_position() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let texture = [[255u8, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255], [255, 255, 255, 255]].concat();
    let mut scene = plane_with([64, 64], 2, 2, texture, MinFilter::LinearMipmapLinear);
    scene.camera = Some(CameraSpec { eye: Vec3::new(0.0, 30.0, 0.01), target: Vec3::ZERO, up: Vec3::NEG_Z, fov_y: 45.0 });
    let mesh = &mut scene.objects[0].mesh;
    // Every corner at the centre of texel (0, 0): zero area in UV space, zero derivatives.
    let uv = mesh.texcoords.as_mut().unwrap();
    uv.iter_mut().for_each(|t| *t = [0.25 / 16.0, 0.25 / 16.0]);
    // And a triangle with zero area in position, which must draw nothing and break nothing.
    mesh.indices.extend_from_slice(&[0, 0, 1]);
    mesh.ranges[0].count += 3;
    let pixels = float_frame(&ctx, &renderer, &scene);
    assert_finite(&pixels, "zero-area triangles");
    let covered: Vec<&[f32; 4]> = pixels.iter().filter(|p| !is_background(p)).collect();
    assert!(covered.len() > 64 * 64 / 2, "the plane fills the view");
    // Texel (0, 0) is red: with no UV change across the triangle, every pixel is exactly it.
    let worst = covered.iter().map(|p| (p[0] - 1.0).abs().max(p[1].abs()).max(p[2].abs())).fold(0.0f32, f32::max);
    assert!(worst < 2e-3, "zero UV area must read one texel; worst channel error {worst}");
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn tiny_odd_and_npot_textures_under_every_filter_stay_in_their_range() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    for (w, h) in [(1u32, 1u32), (1, 9), (9, 1), (5, 3), (37, 23)] {
        let rgba = common::noise(w, h, w * 31 + h);
        // A filter blends texels (in linear light), so it can never leave their range.
        let lin: Vec<[f32; 3]> = rgba.chunks_exact(4).map(|p| std::array::from_fn(|c| srgb_to_linear(p[c] as f32 / 255.0))).collect();
        let lo: [f32; 3] = std::array::from_fn(|c| lin.iter().map(|p| p[c]).fold(1.0, f32::min));
        let hi: [f32; 3] = std::array::from_fn(|c| lin.iter().map(|p| p[c]).fold(0.0, f32::max));
        for min in MIN_FILTERS {
            let pixels = float_frame(&ctx, &renderer, &plane_with([96, 64], w, h, rgba.clone(), min));
            let what = format!("{w}x{h} under {}", min.name());
            assert_finite(&pixels, &what);
            let plane: Vec<&[f32; 4]> = pixels.iter().filter(|p| !is_background(p)).collect();
            assert!(plane.len() > 96 * 64 / 4, "{what}: the plane is drawn");
            for p in plane {
                for c in 0..3 {
                    assert!(p[c] >= lo[c] - 3e-3 && p[c] <= hi[c] + 3e-3, "{what}: channel {c} = {} outside {}..{}", p[c], lo[c], hi[c]);
                }
            }
        }
    }
    drop(renderer);
    common::finish(ctx);
}

/// The receding plane seen at `degrees` from its normal, with `aniso`.
fn grazing(degrees: f64, aniso: f32) -> Scene {
    let mut s = plane_scene([128, 80], MinFilter::LinearMipmapLinear, aniso, [0.0; 2]);
    let elevation = (90.0 - degrees).to_radians();
    let eye = Vec3::new(0.0, (15.0 * elevation.tan()) as f32, 9.5);
    s.camera = Some(CameraSpec { eye, target: Vec3::new(0.0, 0.0, -5.5), up: Vec3::Y, fov_y: 45.0 });
    s
}

#[test]
fn grazing_views_at_89_5_and_89_9_degrees_stay_close_to_the_reference() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    for degrees in [89.5, 89.9] {
        for aniso in [1.0, 16.0] {
            let scene = grazing(degrees, aniso);
            let what = format!("{degrees} degrees, anisotropy {aniso}");
            assert_finite(&float_frame(&ctx, &renderer, &scene), &what);
            let (frame, _) = renderer.render(&scene).unwrap();
            let (reference, _) = plane_reference(&scene, [0.0; 2]);
            let (flip, _) = ashlar_diff::flip(&rgb(&reference), &rgb(&frame), ashlar_diff::defaults::PPD, &[]);
            eprintln!("{what}: FLIP {:.4} against the area-average reference", flip.mean);
            // The filters chart puts trilinear at FLIP 0.06 on the whole receding plane; grazing
            // views are mostly far field, where every filter averages to grey.
            assert!(flip.mean < 0.1, "{what}: FLIP {} against the reference", flip.mean);
        }
    }
    drop(renderer);
    common::finish(ctx);
}

fn rgb(f: &Frame) -> image::RgbImage {
    image::RgbImage::from_raw(f.width, f.height, f.rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect()).unwrap()
}

#[test]
fn anisotropy_never_turns_a_point_or_level_0_filter_into_trilinear() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let frame = |min, aniso| renderer.render(&plane_scene([128, 80], min, aniso, [0.0; 2])).unwrap().0;
    for min in [MinFilter::Nearest, MinFilter::Linear, MinFilter::NearestMipmapNearest, MinFilter::NearestMipmapLinear] {
        assert_eq!(frame(min, 16.0), frame(min, 1.0), "{}: anisotropy 16 must leave the filter as it is", min.name());
    }
    if ctx.device().enabled_features().sampler_anisotropy && ctx.device().limits().max_sampler_anisotropy > 1.0 {
        assert_ne!(frame(MinFilter::LinearMipmapLinear, 16.0), frame(MinFilter::LinearMipmapLinear, 1.0), "trilinear takes anisotropy");
    }
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn uv_offsets_far_from_the_origin_render_the_board_at_offset_0() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let with = |offset: f32, wrap: Wrap| {
        let mut s = plane_scene([128, 80], MinFilter::LinearMipmapLinear, 1.0, [offset, offset]);
        s.objects[0].mesh.materials[0].units[0].sampler.wrap = [wrap; 3];
        renderer.render(&s).unwrap().0
    };
    let zero = with(0.0, Wrap::Repeat);
    for offset in [1e2, 1e4, 1e5, 1e6] {
        assert_eq!(with(offset, Wrap::Repeat), zero, "repeat at offset {offset}");
    }
    // Mirrored repeat has period 2: an even offset is offset 0, an odd one offset 1.
    assert_eq!(with(1e6, Wrap::Mirror), with(0.0, Wrap::Mirror));
    assert_eq!(with(1e6 + 1.0, Wrap::Mirror), with(1.0, Wrap::Mirror));
    // Clamped far away, level 0 only: every UV reads corner texel (63, 63), which is black.
    let mut s = plane_scene([64, 40], MinFilter::Linear, 1.0, [1e6, 1e6]);
    s.objects[0].mesh.materials[0].units[0].sampler.wrap = [Wrap::Clamp; 3];
    let pixels = float_frame(&ctx, &renderer, &s);
    assert_finite(&pixels, "clamp at 1e6");
    let plane: Vec<&[f32; 4]> = pixels.iter().filter(|p| !is_background(p)).collect();
    assert!(!plane.is_empty() && plane.iter().all(|p| p[0] < 1e-3 && p[1] < 1e-3 && p[2] < 1e-3), "clamped far off, the plane is the corner texel");
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn scene_scales_from_1e_minus_4_to_1e4_frame_and_depth_test_alike() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let cube = |scale: f32| {
        let mut s = Scene::builtin_default();
        s.output.size = [128, 128];
        s.objects[0].transform = Mat4::from_scale(Vec3::splat(scale));
        renderer.render(&s).unwrap().0
    };
    let unit = cube(1.0);
    for scale in [1e-4, 1e-2, 1e2, 1e4] {
        let (flip, _) = ashlar_diff::flip(&rgb(&unit), &rgb(&cube(scale)), ashlar_diff::defaults::PPD, &[]);
        assert!(flip.mean < 0.01, "scale {scale}: the auto camera and depth range must make the same picture (FLIP {})", flip.mean);
    }
    // Z-fighting: two planes 1/1000 of the scene's size apart, the upper one green, seen from
    // above at an angle; count pixels where the lower (red) one shows through.
    let fighting = |scale: f32| {
        let base = plane_scene([160, 100], MinFilter::LinearMipmapLinear, 1.0, [0.0; 2]);
        let mut s = base.clone();
        s.camera = Some(CameraSpec { eye: Vec3::new(0.0, 6.0, 12.0) * scale, target: Vec3::ZERO, up: Vec3::Y, fov_y: 45.0 });
        let mut lower = base.objects[0].clone();
        let mut upper = lower.clone();
        for (o, colour, y) in [(&mut lower, [1.0, 0.0, 0.0, 1.0], 0.0), (&mut upper, [0.0, 1.0, 0.0, 1.0], 0.02)] {
            o.transform = Mat4::from_translation(Vec3::new(0.0, y * scale, 0.0)) * Mat4::from_scale(Vec3::splat(scale));
            o.mesh.materials[0].units[0].texture.source = TextureSource::Solid(colour);
        }
        s.objects = vec![lower, upper];
        let (f, _) = renderer.render(&s).unwrap();
        let px: Vec<&[u8]> = f.rgba.chunks_exact(4).collect();
        let red = px.iter().filter(|p| p[0] > 128 && p[1] < 64).count();
        let green = px.iter().filter(|p| p[1] > 128 && p[0] < 64).count();
        (red, green)
    };
    for scale in [1.0, 1e4] {
        let (red, green) = fighting(scale);
        eprintln!("scale {scale}: {red} pixels of the lower plane show through {green} of the upper");
        assert!(green > 1000, "scale {scale}: the upper plane is drawn");
        assert!(red * 1000 <= green, "scale {scale}: z-fighting on {red} of {} pixels", red + green);
    }
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn nearly_collinear_convex_polygons_are_fanned_and_self_intersecting_ones_warned() {
    // Vertex 1 of a convex 72-gon 100 units out sits on its neighbours' chord; in f32 it lands
    // one ulp inside (a turn of sine -3.5e-4 made by rounding alone): fanned in the seed's order.
    let sagitta = 1.0 - (std::f64::consts::PI / 36.0).cos();
    let p: Vec<[f32; 3]> = (0..72)
        .map(|k| {
            let a = -(k as f64) / 72.0 * std::f64::consts::TAU;
            let r = if k == 1 { 0.5 * (1.0 - sagitta * 1.003) } else { 0.5 };
            [(100.0 + r * a.cos()) as f32, 0.0, (50.0 + r * a.sin()) as f32]
        })
        .collect();
    let idx: Vec<u32> = (0..72).collect();
    let t = ashlar::model::triangulate(&p, [&idx[..]].into_iter());
    assert_eq!(t.triangles, (1..71).map(|k| [0, k, k + 1]).collect::<Vec<_>>());
    assert!(t.fanned_fallbacks.is_empty());
    // An uneven bow-tie crosses itself: ear-clipping cannot split it, so it is fanned and
    // reported. (An even one has no area by Newell's normal and is fanned silently.)
    let bow = [[0.0, 0.0, 0.0], [2.0, 0.0, 2.0], [2.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
    let t = ashlar::model::triangulate(&bow, [&[0u32, 1, 2, 3][..]].into_iter());
    assert_eq!(t.triangles.len(), 2, "still two triangles");
    assert_eq!(t.fanned_fallbacks, [0], "reported, so the loader warns with the line");
}

// ---- Cube maps -------------------------------------------------------------------------

/// A 9² skybox-only scene looking from the origin along `d`, narrow, into `dir`.
fn sky(dir: &std::path::Path, source: &str, d: [f64; 3], extra: &str) -> Scene {
    let up = if d[1].abs() > 0.9 * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() { "[0.0, 0.0, -1.0]" } else { "[0.0, 1.0, 0.0]" };
    let text = format!(
        "[output]\nsize = [9, 9]\nsamples = 1\n[camera]\neye = [0.0, 0.0, 0.0]\ntarget = [{}, {}, {}]\nup = {up}\nfov_y = 4.0\n[environment]\nsource = {source}\n{extra}\n",
        d[0], d[1], d[2]
    );
    std::fs::write(dir.join("sky.toml"), text).unwrap();
    Scene::load(&dir.join("sky.toml")).unwrap()
}

fn centre_of(p: &[[f32; 4]], w: usize) -> [f32; 4] {
    p[(w / 2) * w + w / 2]
}

#[test]
fn cube_edges_corners_poles_and_the_longitude_seam_sample_the_field_continuously() {
    // Exactly on face edges and corners the face chosen is only a "should" in the spec, so
    // this judges the colour: seamless filtering makes it the field's own value there. The
    // poles and the ±180° seam (+Z) are where an equirectangular conversion pinches or tears.
    let dir = tempfile::tempdir().unwrap();
    common::envmaps::write_gradient_exr(&dir.path().join("g.exr"), 1024);
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let looks: [[f64; 3]; 10] = [
        [1.0, 0.0, 1.0],
        [-1.0, 1.0, 0.0],
        [0.0, -1.0, -1.0],
        [1.0, 1.0, 1.0],
        [-1.0, -1.0, 1.0],
        [1.0, -1.0, -1.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1e-7, 0.3, 1.0],
    ];
    for d in looks {
        for size in ["size = 64", "size = 7"] {
            let p = float_frame(&ctx, &renderer, &sky(dir.path(), "\"g.exr\"", d, size));
            assert_finite(&p, "skybox");
            let n = glam::DVec3::from(d).normalize();
            let got = centre_of(&p, 9);
            for c in 0..3 {
                let want = 0.5 + 0.5 * n[c];
                assert!((got[c] as f64 - want).abs() < 0.02, "{size}, looking along {d:?}: channel {c} is {} not {want:.3}", got[c]);
            }
            // No tear around the centre: neighbours differ by a small step only.
            let w = 9;
            for y in 1..w - 1 {
                for x in 1..w - 1 {
                    let (a, b) = (p[y * w + x], p[y * w + x + 1]);
                    assert!((0..3).all(|c| (a[c] - b[c]).abs() < 0.02), "{size}, {d:?}: step at ({x}, {y}) {a:?} {b:?}");
                }
            }
        }
    }
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn faces_of_size_1_and_a_rotation_of_360_degrees() {
    let dir = tempfile::tempdir().unwrap();
    let colours = [[255u8, 0, 0], [0, 255, 255], [0, 255, 0], [255, 0, 255], [0, 0, 255], [255, 255, 0]];
    for (stem, c) in ["px", "nx", "py", "ny", "pz", "nz"].iter().zip(colours) {
        image::RgbaImage::from_pixel(1, 1, image::Rgba([c[0], c[1], c[2], 255])).save(dir.path().join(format!("{stem}.png"))).unwrap();
    }
    let faces = r#"{ faces = ["px.png", "nx.png", "py.png", "ny.png", "pz.png", "nz.png"] }"#;
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    // A 1² face's only texel centre is the face's centre direction: the axis sees its colour.
    for (d, c) in [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]].into_iter().zip([colours[0], colours[5], colours[2]]) {
        let p = float_frame(&ctx, &renderer, &sky(dir.path(), faces, d, ""));
        assert_finite(&p, "1x1 faces");
        let got = centre_of(&p, 9);
        for k in 0..3 {
            assert!((got[k] - c[k] as f32 / 255.0).abs() < 0.01, "1x1 faces along {d:?}: {got:?}");
        }
    }
    // The converted cube at size 1 too.
    common::envmaps::write_gradient_exr(&dir.path().join("g.exr"), 64);
    let p = float_frame(&ctx, &renderer, &sky(dir.path(), "\"g.exr\"", [0.0, 0.0, -1.0], "size = 1"));
    assert_finite(&p, "size-1 conversion");
    // rotate_y = 360 (and 720, -360) is exactly no rotation.
    let base = float_frame(&ctx, &renderer, &sky(dir.path(), "\"g.exr\"", [0.3, 0.2, -1.0], ""));
    for r in ["rotate_y = 360.0", "rotate_y = 720.0", "rotate_y = -360.0"] {
        assert_eq!(float_frame(&ctx, &renderer, &sky(dir.path(), "\"g.exr\"", [0.3, 0.2, -1.0], r)), base, "{r}");
    }
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn hdr_above_1_keeps_its_value_and_nan_or_infinity_in_an_exr_is_clamped() {
    // Texels of 10 (bright sky), NaN and +inf in one EXR: 10 survives the f16 cube and an
    // exposure of -4 stops shows it at 10/16; NaN becomes 0, infinity the f16 maximum.
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (64u32, 32u32);
    let img = image::Rgba32FImage::from_fn(w, h, |x, _| match x * 4 / w {
        0 => image::Rgba([10.0, 10.0, 10.0, 1.0]),
        1 => image::Rgba([f32::NAN, 0.5, 0.5, 1.0]),
        2 => image::Rgba([f32::INFINITY, 0.25, 0.25, 1.0]),
        _ => image::Rgba([0.5, 0.5, 0.5, 1.0]),
    });
    img.save(dir.path().join("hot.exr")).unwrap();
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    // u = 0.125 (x quarter 0) looks along atan2(x, -z) = -0.75π: d = (-sin 0.75π, 0, -cos 0.75π).
    let along = |u: f64| {
        let lon = (u - 0.5) * std::f64::consts::TAU;
        [lon.sin(), 0.0, -lon.cos()]
    };
    let exp = "exposure = -4.0\nsize = 32";
    let p = float_frame(&ctx, &renderer, &sky(dir.path(), "\"hot.exr\"", along(0.125), exp));
    assert!((centre_of(&p, 9)[0] - 10.0 / 16.0).abs() < 0.01, "HDR 10 at -4 stops: {:?}", centre_of(&p, 9));
    let p = float_frame(&ctx, &renderer, &sky(dir.path(), "\"hot.exr\"", along(0.375), exp));
    assert_finite(&p, "NaN texels");
    assert!(centre_of(&p, 9)[0].abs() < 1e-3, "NaN clamps to 0: {:?}", centre_of(&p, 9));
    let p = float_frame(&ctx, &renderer, &sky(dir.path(), "\"hot.exr\"", along(0.625), exp));
    assert_finite(&p, "infinite texels");
    assert!((centre_of(&p, 9)[0] - 65504.0 / 16.0).abs() < 8.0, "inf clamps to the f16 maximum: {:?}", centre_of(&p, 9));
    drop(renderer);
    common::finish(ctx);
}

// ---- Normal maps ---------------------------------------------------------------------

#[test]
fn a_flat_normal_map_changes_nothing_and_turned_uvs_keep_the_light_on_its_side() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let (plain, _) = renderer.render(&nm::quad_scene(None, 0)).unwrap();
    for method in [ashlar::model::TangentMethod::Seed, ashlar::model::TangentMethod::MikkTSpace] {
        // (0.5, 0.5, 1) stored: the unperturbed normal (to within 8-bit rounding).
        let mut flat = ashlar::model::NormalMap::new(TextureSource::Solid([0.5, 0.5, 1.0, 1.0]));
        flat.tangents = method;
        let (f, _) = renderer.render(&nm::quad_scene(Some(flat), 0)).unwrap();
        let d = nm::mean_diff(&f, &plain);
        assert!(d < 0.5, "{method:?}: a flat normal map must render like none: mean diff {d}");
        // The bump grid is symmetric under quarter turns of the UV square, so with the
        // tangent frame following the UVs, every turn renders the same image.
        let (base, _) = renderer.render(&nm::quad_scene(Some(nm::bumps(method)), 0)).unwrap();
        for turns in [1, 2, 3] {
            let (f, _) = renderer.render(&nm::quad_scene(Some(nm::bumps(method)), turns)).unwrap();
            let d = nm::mean_diff(&f, &base);
            eprintln!("{method:?}: UVs turned {}°: mean diff {d:.3}", 90 * turns);
            assert!(d < 1.5, "{method:?}, {} degrees: mean diff {d}", 90 * turns);
        }
    }
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn mirrored_uvs_inside_one_mesh_keep_each_half_lit_from_the_light_side() {
    // The quad as two halves meeting at x = 0, the right half's u mirrored (0.5 back to 0): a
    // handedness flip inside one mesh. The bump grid is symmetric, so with the frame's
    // handedness right the image equals the unmirrored one; ignoring it would light the right
    // half's bumps from the wrong side.
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    for method in [ashlar::model::TangentMethod::Seed, ashlar::model::TangentMethod::MikkTSpace] {
        let (base, _) = renderer.render(&nm::quad_scene(Some(nm::bumps(method)), 0)).unwrap();
        let mut s = nm::quad_scene(Some(nm::bumps(method)), 0);
        let m = &mut s.objects[0].mesh;
        let s7 = 0.7f32;
        m.positions = vec![[-s7, -s7, 0.0], [0.0, -s7, 0.0], [0.0, s7, 0.0], [-s7, s7, 0.0], [0.0, -s7, 0.0], [s7, -s7, 0.0], [s7, s7, 0.0], [0.0, s7, 0.0]];
        m.normals = vec![[0.0, 0.0, 1.0]; 8];
        m.texcoords = Some(vec![[0.0, 0.0], [0.5, 0.0], [0.5, 1.0], [0.0, 1.0], [0.5, 0.0], [0.0, 0.0], [0.0, 1.0], [0.5, 1.0]]);
        m.indices = vec![0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7];
        m.ranges[0].count = 12;
        m.groups[0].count = 4;
        let p = float_frame(&ctx, &renderer, &s);
        assert_finite(&p, "mirrored UVs");
        let (mirrored, _) = renderer.render(&s).unwrap();
        let d = nm::mean_diff(&mirrored, &base);
        assert!(d < 1.5, "{method:?}: the mirrored half must shade like the unmirrored quad: mean diff {d}");
    }
    drop(renderer);
    common::finish(ctx);
}

// ---- Parallax occlusion and displacement ----------------------------------------------

/// The bump-grid quad with its heights as `method` (scale: a bump's top), seen from `degrees`
/// off its normal.
fn bumped_quad(method: ashlar::model::BumpMethod, degrees: f32) -> Scene {
    let mut s = nm::quad_scene(None, 0);
    let heights = TextureSource::HeightBumps { size: 128, cells: 4 };
    s.objects[0].mesh.materials[0].bump_map = Some(ashlar::model::BumpMap::new(heights, 0.14, method));
    let a = degrees.to_radians();
    s.camera = Some(CameraSpec { eye: Vec3::new(0.0, -2.0 * a.sin(), 2.0 * a.cos()), target: Vec3::ZERO, up: Vec3::Y, fov_y: 38.0 });
    s
}

#[test]
fn parallax_at_grazing_angles_and_on_zero_area_uvs_stays_finite_and_near_displacement() {
    use ashlar::model::BumpMethod::ParallaxOcclusion;
    use ashlar::model::{subdivide, Displacement, Subdivision};
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    // Measured 0.011, 0.025, 0.079 and 0.22: parallax occlusion has no silhouette, so near
    // grazing it parts from the true surface; the bounds say how far, and that it stays finite.
    for (degrees, bound) in [(0.0, 0.03), (60.0, 0.05), (80.0, 0.12), (88.0, 0.35)] {
        let mut s = bumped_quad(ParallaxOcclusion { layers: 64 }, degrees);
        s.output.background = BACKGROUND;
        let pom = float_frame(&ctx, &renderer, &s);
        assert_finite(&pom, &format!("parallax at {degrees}°"));
        // The reference: the same field as geometry, hanging below the plane as parallax
        // occlusion reads it (the polygon is the top).
        let m = &mut s.objects[0].mesh;
        m.materials[0].bump_map = None;
        let heights = TextureSource::HeightBumps { size: 128, cells: 4 };
        m.materials[0].displacement = Some(Displacement::new(heights, 0.14, -0.14, Subdivision::Levels(6)));
        *m = subdivide(m, 6).unwrap();
        let disp = float_frame(&ctx, &renderer, &s);
        let covered: Vec<usize> = (0..pom.len()).filter(|&i| !is_background(&disp[i]) && !is_background(&pom[i])).collect();
        let d = covered.iter().map(|&i| (0..3).map(|c| (pom[i][c] - disp[i][c]).abs()).sum::<f32>() / 3.0).sum::<f32>() / covered.len().max(1) as f32;
        eprintln!("parallax vs displacement at {degrees}°: mean {d:.4} over {} pixels", covered.len());
        assert!(!covered.is_empty() && d < bound, "{degrees}°: {d}");
    }
    // Every UV the same: no frame to march in; the normal stays the surface's.
    let mut s = bumped_quad(ParallaxOcclusion { layers: 32 }, 30.0);
    s.objects[0].mesh.texcoords = Some(vec![[0.3, 0.3]; 4]);
    let p = float_frame(&ctx, &renderer, &s);
    assert_finite(&p, "parallax on zero-area UVs");
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn a_uniform_1x1_displacement_moves_the_plane_like_a_translation_and_degenerate_uvs_stay_finite() {
    use ashlar::model::{subdivide, Displacement, Subdivision};
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    // A 1×1 height of 1.0 and bias 0.1: every vertex moves 0.4 along +Z.
    let mut s = nm::quad_scene(None, 0);
    s.objects[0].mesh.materials[0].displacement = Some(Displacement::new(TextureSource::Solid([1.0; 4]), 0.3, 0.1, Subdivision::Levels(2)));
    s.objects[0].mesh = subdivide(&s.objects[0].mesh, 2).unwrap();
    s.output.background = BACKGROUND;
    let moved = float_frame(&ctx, &renderer, &s);
    assert_finite(&moved, "uniform displacement");
    let mut t = nm::quad_scene(None, 0);
    t.objects[0].transform = Mat4::from_translation(Vec3::new(0.0, 0.0, 0.4));
    t.output.background = BACKGROUND;
    let translated = float_frame(&ctx, &renderer, &t);
    let differ = moved.iter().zip(&translated).filter(|(a, b)| (0..3).any(|c| (a[c] - b[c]).abs() > 2e-3)).count();
    // Rasterisation of the two meshes' shared edge may differ by a pixel at most.
    assert!(differ <= (nm::N as usize), "{differ} pixels differ from the translated quad");
    // Degenerate UVs: every vertex at one UV; the frame is singular and the normal unchanged.
    s.objects[0].mesh.texcoords = Some(vec![[0.5, 0.5]; s.objects[0].mesh.positions.len()]);
    let p = float_frame(&ctx, &renderer, &s);
    assert_finite(&p, "displacement on zero-area UVs");
    drop(renderer);
    common::finish(ctx);
}
