//! Golden-image tests of the offscreen renderer on lavapipe, each asserting zero validation
//! errors and warnings over the context's whole life.

use crate::common;

use ashlar::gpu::ShaderCompiler;
use ashlar::model::Scene;
use ashlar::render::render;
use common::golden;

#[test]
fn builtin_cube_matches_golden() {
    let ctx = common::context(None);
    let (frame, _) = render(&ctx, &Scene::builtin_default()).unwrap();
    assert_eq!((frame.width, frame.height), (512, 512));
    golden::check("builtin-cube", &frame);
    common::finish(ctx);
}

#[test]
fn cube_from_obj_file_matches_golden() {
    let ctx = common::context(None);
    let scene = Scene::load(&common::asset("cube/cube.obj")).unwrap();
    let (frame, _) = render(&ctx, &scene).unwrap();
    golden::check("cube-obj", &frame);
    // The embedded cube is the same file, so the two renders agree exactly.
    let (builtin, _) = render(&ctx, &Scene::builtin_default()).unwrap();
    assert_eq!(frame, builtin);
    common::finish(ctx);
}

#[test]
fn cube_without_msaa_matches_golden() {
    let ctx = common::context(None);
    let mut scene = Scene::builtin_default();
    scene.output.samples = 1;
    scene.output.size = [320, 200];
    let (frame, _) = render(&ctx, &scene).unwrap();
    assert_eq!((frame.width, frame.height), (320, 200));
    golden::check("cube-1x-320x200", &frame);
    common::finish(ctx);
}

#[test]
fn naga_and_glslang_spirv_render_alike() {
    let scene = Scene::builtin_default();
    let glslang = common::context(Some(ShaderCompiler::Glslang));
    let (a, _) = render(&glslang, &scene).unwrap();
    common::finish(glslang);
    let naga = common::context(Some(ShaderCompiler::Naga));
    let (b, _) = render(&naga, &scene).unwrap();
    common::finish(naga);
    if let Err(e) = golden::agree(&a, &b) {
        panic!("naga vs glslang: {e}");
    }
}

#[test]
fn msaa_smooths_edges() {
    // The resolve must actually average: 4x MSAA has intermediate edge values that 1x lacks.
    let ctx = common::context(None);
    let mut scene = Scene::builtin_default();
    scene.output.size = [128, 128];
    let count_levels = |samples| {
        let mut s = scene.clone();
        s.output.samples = samples;
        let (f, _) = render(&ctx, &s).unwrap();
        let mut seen = std::collections::HashSet::new();
        for p in f.rgba.chunks_exact(4) {
            seen.insert([p[0], p[1], p[2]]);
        }
        seen.len()
    };
    let (one, four) = (count_levels(1), count_levels(4));
    assert!(four > one, "4x MSAA should add edge colours: {four} vs {one}");
    common::finish(ctx);
}

#[test]
fn missing_mtl_renders_neutral_grey() {
    let dir = tempfile::tempdir().unwrap();
    let obj = std::fs::read_to_string(common::asset("cube/cube.obj")).unwrap().replace("cube.mtl", "missing.mtl");
    let path = dir.path().join("greycube.obj");
    std::fs::write(&path, obj).unwrap();
    let mut scene = Scene::load(&path).expect("a missing MTL is a warning, not an error");
    scene.output.size = [64, 64];
    let ctx = common::context(None);
    let (frame, _) = render(&ctx, &scene).unwrap();
    let center = &frame.rgba[(32 * 64 + 32) * 4..][..4];
    assert!(center[0] > 40, "lit: {center:?}");
    assert!(center[0] == center[1] && center[1] == center[2], "grey, not the MTL's red: {center:?}");
    common::finish(ctx);
}

#[test]
fn each_material_range_draws_its_own_colour() {
    // The seed cube: five red faces then one orange (x = +1) face, as two draw ranges.
    let scene = Scene::builtin_default();
    let mesh = &scene.objects[0].mesh;
    assert_eq!(mesh.ranges.len(), 2);
    assert_eq!((mesh.ranges[0].count, mesh.ranges[1].count), (30, 6));
    let ctx = common::context(None);
    let (frame, _) = render(&ctx, &scene).unwrap();
    let (mut red, mut orange) = (0, 0);
    for p in frame.rgba.chunks_exact(4) {
        if p[0] > 100 && p[1] < 10 && p[2] < 10 {
            red += 1;
        }
        if p[0] > 100 && p[1] > 40 && p[2] < 10 && p[1] < p[0] {
            orange += 1;
        }
    }
    assert!(red > 10_000 && orange > 10_000, "red {red}, orange {orange}");
    common::finish(ctx);
}
