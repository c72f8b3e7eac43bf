//! Displacement and parallax occlusion on the GPU against a CPU ray-cast of the exact height
//! field (the bump grid as hemispheres), the seam welding that keeps displaced meshes closed,
//! and the scene file's limits.

use crate::common;

use ashlar::model::normal_map::{bump_height, bump_normal};
use ashlar::model::{subdivide, BumpMap, BumpMethod, Displacement, Subdivision, TextureSource};
use ashlar::{Frame, RenderOptions, Renderer};
use common::normal_maps::{lin, quad_scene, LIGHT, N};
use glam::{DVec3, Vec3};

/// The quad's cells are 0.35 world units and a bump's top 0.4 cell: 0.14 world units.
const TOP: f32 = 0.14;

/// Where the ray through pixel (x, y) from the camera at (0, 0, 2) first meets the bump grid
/// raised off the quad (z = height), as (u, v); `None` off the quad's inner 96%.
fn ray_cast(x: u32, y: u32) -> Option<(f64, f64)> {
    let t = (19.0f64).to_radians().tan() * 2.0;
    let (px, py) = (((x as f64 + 0.5) / N as f64 * 2.0 - 1.0) * t, (1.0 - (y as f64 + 0.5) / N as f64 * 2.0) * t);
    let eye = DVec3::new(0.0, 0.0, 2.0);
    let d = DVec3::new(px, py, -2.0).normalize();
    let uv = |p: DVec3| ((p.x / 0.7 + 1.0) / 2.0, (p.y / 0.7 + 1.0) / 2.0);
    let below = |s: f64| {
        let p = eye + d * s;
        let (u, v) = uv(p);
        p.z <= bump_height(u, v, 4) * 0.35
    };
    // From the plane z = TOP down, in steps far finer than a bump, then bisected.
    let mut s = (2.0 - TOP as f64 - 1e-3) / -d.z;
    let step = 2e-4;
    while !below(s) {
        s += step;
    }
    let (mut lo, mut hi) = (s - step, s);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if below(mid) { hi = mid } else { lo = mid }
    }
    let (u, v) = uv(eye + d * hi);
    ((0.02..0.98).contains(&u) && (0.02..0.98).contains(&v)).then_some((u, v))
}

/// Mean |shaded − exact| in linear light over the pixels whose ray meets the quad.
fn error(f: &Frame) -> f64 {
    let l = -Vec3::from(LIGHT).normalize().as_dvec3();
    let (mut sum, mut n) = (0.0, 0);
    for y in 0..N {
        for x in 0..N {
            let Some((u, v)) = ray_cast(x, y) else { continue };
            let nn = DVec3::from(bump_normal(u, v, 4));
            let want = (0.1 + nn.dot(l).max(0.0)).min(1.0);
            sum += (lin(f.rgba[((y * N + x) * 4) as usize]) - want).abs();
            n += 1;
        }
    }
    sum / n as f64
}

#[test]
fn displaced_bumps_match_a_ray_cast_of_the_height_field_better_than_shading_tricks() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let heights = TextureSource::HeightBumps { size: 256, cells: 4 };
    let mut results = Vec::new();
    for levels in [2u32, 4, 7] {
        let mut s = quad_scene(None, 0);
        let o = &mut s.objects[0];
        o.mesh.materials[0].displacement = Some(Displacement::new(heights.clone(), TOP, 0.0, Subdivision::Levels(levels)));
        o.mesh = subdivide(&o.mesh, levels).unwrap();
        let (f, _, made) = renderer.render_reported(&s).unwrap();
        let e = error(&f);
        eprintln!("displacement, {levels} levels: {e:.4}; {made:?}");
        assert!(made[0].contains("+displacement (subdivided)"), "{made:?}");
        let seam = made.iter().find(|l| l.contains("largest seam gap")).expect("a seam report");
        assert!(seam.contains("gap 0.000e0"), "{seam}");
        results.push(e);
    }
    let mut bump = quad_scene(None, 0);
    bump.objects[0].mesh.materials[0].bump_map = Some(BumpMap::new(heights.clone(), TOP, BumpMethod::Derivatives));
    let bump_err = error(&renderer.render(&bump).unwrap().0);
    let mut pom = quad_scene(None, 0);
    pom.objects[0].mesh.materials[0].bump_map = Some(BumpMap::new(heights, TOP, BumpMethod::ParallaxOcclusion { layers: 64 }));
    // Parallax occlusion takes the polygon as the field's top; lift the quad to TOP to match.
    pom.objects[0].transform = glam::Mat4::from_translation(Vec3::new(0.0, 0.0, TOP));
    let (f, _, made) = renderer.render_reported(&pom).unwrap();
    let pom_err = error(&f);
    let flat_err = error(&renderer.render(&quad_scene(None, 0)).unwrap().0);
    eprintln!("derivative bumps: {bump_err:.4}; parallax occlusion (64 layers): {pom_err:.4}; flat: {flat_err:.4}; {made:?}");
    assert!(made[0].contains("+parallax occlusion"), "{made:?}");
    // Measured: 0.068, 0.061 and 0.044 against 0.089 for derivative bumps on the flat quad.
    assert!(results[2] < 0.05, "{results:?}");
    assert!(results[2] < results[1] && results[1] < results[0], "finer subdivision is closer: {results:?}");
    assert!(results[2] < 0.7 * bump_err, "moving the geometry beats shading alone: {results:?} vs {bump_err}");
    assert!(pom_err < bump_err, "parallax occlusion sees the bumps' sides: {pom_err} vs {bump_err}");
    assert!(flat_err > 1.5 * bump_err, "{flat_err} vs {bump_err}");
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn a_displaced_cube_stays_closed_at_its_hard_edges() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let mut s = quad_scene(None, 0);
    let mut mesh = ashlar::model::primitives::by_name("cube").unwrap();
    mesh.materials[0].displacement = Some(Displacement::new(TextureSource::HeightBumps { size: 64, cells: 2 }, 0.3, 0.1, Subdivision::Levels(3)));
    mesh.materials[0].unlit = true;
    mesh = subdivide(&mesh, 3).unwrap();
    s.objects[0].mesh = mesh;
    s.objects[0].transform = glam::Mat4::from_rotation_y(0.6) * glam::Mat4::from_rotation_x(0.5) * glam::Mat4::from_scale(Vec3::splat(0.5));
    s.output.background = [0.0; 3];
    let (f, _, made) = renderer.render_reported(&s).unwrap();
    let seam = made.iter().find(|l| l.contains("largest seam gap")).expect("a seam report");
    eprintln!("{seam}");
    assert!(seam.contains("gap 0.000e0") && !seam.contains("would be 0.000e0"), "{seam}");
    // A crack shows the black background between lit pixels on both sides.
    let lit = |x: u32, y: u32| f.rgba[((y * N + x) * 4) as usize] > 40;
    let mut holes = 0;
    for y in 1..N - 1 {
        for x in 1..N - 1 {
            if !lit(x, y) && ((lit(x - 1, y) && lit(x + 1, y)) || (lit(x, y - 1) && lit(x, y + 1))) {
                holes += 1;
            }
        }
    }
    assert_eq!(holes, 0, "pinholes in the displaced cube");
    drop(renderer);
    common::finish(ctx);
}

fn scene_error(displacement: &str) -> (i32, String, bool) {
    let dir = common::target_dir().join(format!("displacement-{}", displacement.len()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = format!("[[object]]\nmesh = \"sphere\"\n[object.displacement]\nsource = {{ height_bumps = {{ size = 16, cells = 2 }} }}\n{displacement}\n");
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let _ = std::fs::remove_file(dir.join("out.png"));
    let o = common::ashlar(&dir, &["render", "s.toml", "-o", "out.png"]);
    (o.status.code().unwrap_or(-1), String::from_utf8_lossy(&o.stderr).into_owned(), dir.join("out.png").exists())
}

#[test]
fn absurd_subdivision_and_nan_scales_exit_2_naming_the_count() {
    let (code, err, out) = scene_error("subdivide = 9");
    assert_eq!((code, out), (2, false), "{err}");
    assert!(err.contains("s.toml:5") && err.contains("subdivide = 9") && err.contains("limit of 8"), "{err}");
    let (code, err, out) = scene_error("subdivide = 8");
    assert_eq!((code, out), (2, false), "{err}");
    assert!(err.contains("16000000") && err.contains("would make"), "{err}");
    let (code, err, out) = scene_error("scale = nan");
    assert_eq!((code, out), (2, false), "{err}");
    assert!(err.contains("scale") && err.contains("finite"), "{err}");
}

#[test]
fn adaptive_displacement_tessellates_with_glslang_and_falls_back_with_naga() {
    use ashlar::gpu::ShaderCompiler;
    let heights = TextureSource::HeightBumps { size: 256, cells: 4 };
    let mut s = quad_scene(None, 0);
    s.objects[0].mesh.materials[0].displacement = Some(Displacement::new(heights, TOP, 0.0, Subdivision::Adaptive));
    let mut errors = Vec::new();
    for compiler in [ShaderCompiler::Glslang, ShaderCompiler::Naga] {
        let ctx = common::context(Some(compiler));
        assert!(ctx.device().supports_tessellation(), "lavapipe offers tessellationShader");
        let renderer = Renderer::new(&ctx, RenderOptions::default());
        let (f, _, made) = renderer.render_reported(&s).unwrap();
        let e = error(&f);
        eprintln!("{compiler:?}: {e:.4}; {made:?}");
        let want = if compiler == ShaderCompiler::Glslang { "+displacement (tessellated, edges of 8 px)" } else { "+displacement (subdivided)" };
        assert!(made[0].contains(want), "{compiler:?}: {made:?}");
        errors.push(e);
        drop(renderer);
        common::finish(ctx);
    }
    // Both are close to the exact field (subdivision measured 0.044 at 7 levels).
    assert!(errors.iter().all(|&e| e < 0.06), "{errors:?}");
}

#[test]
fn a_tessellated_cube_stays_closed_and_matches_the_subdivided_one() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let cube = |subdivide: Subdivision| {
        let mut s = quad_scene(None, 0);
        let mut mesh = ashlar::model::primitives::by_name("cube").unwrap();
        // Bumps a fifth of the cube's size: spikes would notch the silhouette like cracks.
        mesh.materials[0].displacement = Some(Displacement::new(TextureSource::HeightBumps { size: 64, cells: 2 }, 0.08, 0.03, subdivide));
        if let Subdivision::Levels(n) = subdivide {
            mesh = ashlar::model::subdivide(&mesh, n).unwrap();
        }
        s.objects[0].mesh = mesh;
        // Small enough that the whole silhouette is in view: a crack shows against the sky.
        s.objects[0].transform = glam::Mat4::from_rotation_y(0.6) * glam::Mat4::from_rotation_x(0.5) * glam::Mat4::from_scale(Vec3::splat(0.35));
        s.output.background = [0.0; 3];
        s
    };
    let (f, _, made) = renderer.render_reported(&cube(Subdivision::Adaptive)).unwrap();
    assert!(made[0].contains("tessellated"), "{made:?}");

    let lit = |x: u32, y: u32| f.rgba[((y * N + x) * 4) as usize] > 10;
    let mut holes = 0;
    for y in 1..N - 1 {
        for x in 1..N - 1 {
            if !lit(x, y) && ((lit(x - 1, y) && lit(x + 1, y)) || (lit(x, y - 1) && lit(x, y + 1))) {
                holes += 1;
            }
        }
    }
    assert_eq!(holes, 0, "pinholes in the tessellated cube");
    let (g, _) = renderer.render(&cube(Subdivision::Levels(5))).unwrap();
    let d = common::normal_maps::mean_diff(&f, &g);
    // Against the cube undisplaced, for scale: the two displacements are far closer.
    let mut flat = cube(Subdivision::Levels(0));
    flat.objects[0].mesh.materials[0].displacement = None;
    let (h, _) = renderer.render(&flat).unwrap();
    let far = common::normal_maps::mean_diff(&f, &h);
    eprintln!("tessellated vs 5 levels of subdivision: mean diff {d:.3} (8-bit); vs undisplaced {far:.3}");
    // Measured 3.5 (level 0 against the spacing's level, and directions interpolated along
    // seams rather than welded per vertex) against 9+ undisplaced.
    assert!(d < 5.0 && far > 2.0 * d, "{d} vs {far}");
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn a_corrupt_disp_file_is_a_warning_naming_it_and_the_material_and_is_dropped() {
    let dir = common::target_dir().join("displacement-corrupt");
    std::fs::create_dir_all(&dir).unwrap();
    common::quad_obj(&dir, "rock");
    std::fs::write(dir.join("q.mtl"), "newmtl rock\nKd 0.8 0.8 0.8\ndisp -mm 0 0.2 heights.png\n").unwrap();
    std::fs::write(dir.join("heights.png"), b"\x89PNG\r\n\x1a\nnot really").unwrap();
    let _ = std::fs::remove_file(dir.join("out.png"));
    let o = common::ashlar(&dir, &["render", "q.obj", "-o", "out.png", "--report"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("heights.png") && err.contains("displacement map of material `rock` is ignored"), "{err}");
    assert!(dir.join("out.png").exists());
}

#[test]
fn tessellated_and_plain_draws_and_a_skybox_share_one_frame_under_validation() {
    // Each pipeline's set 0 names the stages that read it; a set made for one layout and
    // bound with another is invalid, so the three must each get their own.
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let mut s = quad_scene(None, 0);
    let mut plain = s.objects[0].clone();
    plain.transform = glam::Mat4::from_translation(Vec3::new(0.0, 0.0, -0.5));
    s.objects[0].mesh.materials[0].displacement = Some(Displacement::new(TextureSource::HeightBumps { size: 64, cells: 2 }, 0.1, 0.0, Subdivision::Adaptive));
    s.objects[0].transform = glam::Mat4::from_scale(Vec3::splat(0.5));
    s.objects.push(plain);
    let mut env = ashlar::model::Environment::new(ashlar::model::EnvironmentSource::TestPattern(8));
    env.skybox = true;
    s.environment = Some(env);
    s.decode_textures().unwrap();
    let (f, _, made) = renderer.render_reported(&s).unwrap();
    assert!(made[0].contains("tessellated") && made[0].contains("units0,") && made[0].contains("skybox"), "{made:?}");
    // The tessellated quad (white, lit) covers the centre.
    assert!(f.rgba[((N / 2 * N + N / 2) * 4) as usize] > 100, "the tessellated draw is missing");
    drop(renderer);
    common::finish(ctx);
}
