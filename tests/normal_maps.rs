//! Normal maps on the GPU against the analytic bump grid: the shading follows the exact
//! perturbed normal, a flat map changes nothing, and rotating the UVs keeps the bumps lit from
//! the light's side (the classic tangent-space orientation test), for both tangent frames.

mod common;

use ashlar::model::normal_map::bump_normal;
use ashlar::model::{primitives, Light, NormalMap, Scene, TangentMethod, TextureSource};
use ashlar::{Frame, RenderOptions, Renderer};
use glam::Vec3;

const N: u32 = 96;
/// The light travels right and into the screen: it comes from the left (−X), in front.
const LIGHT: [f32; 3] = [1.0, 0.0, -1.0];

/// The quad (±0.7 in XY, facing +Z) filling the view, white, with `map`, its UVs turned by
/// `quarter_turns` × 90° about the UV square's centre.
fn quad_scene(map: Option<NormalMap>, quarter_turns: u32) -> Scene {
    let mut mesh = primitives::quad();
    for uv in mesh.texcoords.as_mut().unwrap() {
        for _ in 0..quarter_turns {
            *uv = [1.0 - uv[1], uv[0]];
        }
    }
    mesh.materials[0].normal_map = map;
    mesh.materials[0].specular = [0.0; 3];
    let mut s = Scene::of_mesh("quad".into(), mesh);
    s.output.size = [N, N];
    s.output.samples = 1;
    s.camera = Some(ashlar::model::CameraSpec { eye: Vec3::new(0.0, 0.0, 2.0), target: Vec3::ZERO, up: Vec3::Y, fov_y: 38.0 });
    s.lights = vec![Light { direction: Vec3::from(LIGHT), color: Vec3::ONE }];
    s
}

fn bumps(method: TangentMethod) -> NormalMap {
    let mut n = NormalMap::new(TextureSource::NormalBumps { size: 256, cells: 4 });
    n.tangents = method;
    n
}

fn lin(v: u8) -> f64 {
    ashlar::gpu::mips_cpu::srgb_to_linear(v as f32 / 255.0) as f64
}

/// The quad's (u, v) (unrotated) under pixel (x, y), if the pixel centre is on the quad.
fn quad_uv(x: u32, y: u32) -> Option<(f64, f64)> {
    let t = (19.0f64).to_radians().tan() * 2.0;
    let (px, py) = (((x as f64 + 0.5) / N as f64 * 2.0 - 1.0) * t, (1.0 - (y as f64 + 0.5) / N as f64 * 2.0) * t);
    let (u, v) = ((px / 0.7 + 1.0) / 2.0, (py / 0.7 + 1.0) / 2.0);
    ((0.02..0.98).contains(&u) && (0.02..0.98).contains(&v)).then_some((u, v))
}

fn mean_diff(a: &Frame, b: &Frame) -> f64 {
    a.rgba.iter().zip(&b.rgba).map(|(x, y)| x.abs_diff(*y) as f64).sum::<f64>() / a.rgba.len() as f64
}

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
fn a_flat_map_changes_nothing_and_turned_uvs_keep_the_light_on_its_side() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let (plain, _) = renderer.render(&quad_scene(None, 0)).unwrap();
    for method in [TangentMethod::Seed, TangentMethod::MikkTSpace] {
        // (0.5, 0.5, 1) stored: the unperturbed normal (to within 8-bit rounding).
        let mut flat = NormalMap::new(TextureSource::Solid([0.5, 0.5, 1.0, 1.0]));
        flat.tangents = method;
        let (f, _) = renderer.render(&quad_scene(Some(flat), 0)).unwrap();
        let d = mean_diff(&f, &plain);
        assert!(d < 0.5, "{method:?}: a flat normal map must render like none: mean diff {d}");
        // The bump grid is symmetric under quarter turns of the UV square, so with the
        // tangent frame following the UVs, every turn renders the same image.
        let (base, _) = renderer.render(&quad_scene(Some(bumps(method)), 0)).unwrap();
        for turns in [1, 2, 3] {
            let (f, _) = renderer.render(&quad_scene(Some(bumps(method)), turns)).unwrap();
            let d = mean_diff(&f, &base);
            eprintln!("{method:?}: UVs turned {}°: mean diff {d:.3}", 90 * turns);
            assert!(d < 1.5, "{method:?}, {} degrees: mean diff {d}", 90 * turns);
        }
    }
    drop(renderer);
    common::finish(ctx);
}
