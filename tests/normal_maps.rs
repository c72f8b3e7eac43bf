//! Normal maps on the GPU against the analytic bump grid: the shading follows the exact
//! perturbed normal, for both tangent frames (the flat-map and turned-UV cases are in
//! tests/stability.rs).

mod common;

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
