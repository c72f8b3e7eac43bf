//! The `compilers` family: naga-built against glslang-built SPIR-V on every example scene:
//! pipeline creation time, first and repeated frame time, and the difference of the images.
//! Here the y value is each image's FLIP against the other compiler's image of the same scene:
//! the two compilers are each other's only independent reference.


use serde_json::json;

use super::{errors, median_ms, rgb, ChartArgs, Family, Point, Progress};
use ashlar::gpu::{Context, ContextOptions, ShaderCompiler, Validation};
use ashlar::model::Scene;
use ashlar::render::{RenderOptions, Renderer, Target};
use crate::{Error, Result};

const SCENES: [&str; 3] = ["seed-square", "two-units", "receding-plane"];

/// Progress steps.
pub fn steps() -> u64 {
    2 * (SCENES.len() as u64 + 1)
}

fn scenes(quick: bool) -> Result<Vec<(String, Scene)>> {
    let mut out = vec![("builtin-cube".to_string(), Scene::builtin_default())];
    for name in SCENES {
        let s = Scene::load(&crate::fixtures::path(&format!("{name}.toml"))?).map_err(|e| Error::Usage(format!("the compilers chart draws the examples: {e}")))?;
        out.push((name.to_string(), s));
    }
    if quick {
        for (_, s) in &mut out {
            let [w, h] = s.output.size;
            s.output.size = [(w / 4).max(16), (h / 4).max(16)];
        }
    }
    Ok(out)
}

/// Runs the family; it makes one context per compiler (no pipeline cache, so each compiles).
pub fn run(args: &ChartArgs, quick: bool, progress: &Progress) -> Result<Family> {
    let frames = if quick { 3 } else { 9 };
    let scenes = scenes(quick)?;
    let mut results = Vec::new();
    let mut device = String::new();
    for compiler in [ShaderCompiler::Glslang, ShaderCompiler::Naga] {
        let options = ContextOptions { device: args.device.clone(), validation: Validation::Off, shader_compiler: compiler, pipeline_cache: None };
        let ctx = Context::new(&options)?;
        device = ctx.adapter().name.clone();
        let renderer = Renderer::new(&ctx, RenderOptions::default());
        for (name, scene) in &scenes {
            let [w, h] = scene.output.size;
            let target = Target::new(ctx.device(), w, h, scene.output.samples)?;
            let prepared = renderer.prepare(scene, &target)?;
            let first = renderer.draw(&prepared, &target)?;
            let times = (0..frames).map(|_| renderer.draw(&prepared, &target)).collect::<ashlar::Result<Vec<_>>>()?;
            let frame = renderer.read(&target)?;
            results.push((compiler, name.clone(), prepared.timings.pipeline, first, median_ms(times), frame));
            progress.step("compilers", &format!("{compiler} {name}"));
        }
    }
    let mut points = Vec::new();
    for (compiler, name, pipeline, first, ms, frame) in &results {
        let other = results.iter().find(|r| r.1 == *name && r.0 != *compiler).expect("both compilers ran");
        let glslang_ms = results.iter().find(|r| r.1 == *name && r.0 == ShaderCompiler::Glslang).map_or(*ms, |r| r.4);
        let (flip, rmse) = errors(&rgb(&other.5), &rgb(frame));
        let identical = other.5 == *frame;
        points.push(Point {
            spread: Default::default(),
            method: compiler.to_string(),
            params: json!({ "scene": name, "label": format!("{compiler} {name}") }),
            time_ms: *ms,
            ratio: ms / glslang_ms.max(1e-6),
            flip,
            rmse,
            extra: json!({
                "pipeline_ms": pipeline.as_secs_f64() * 1e3,
                "first_frame_ms": first.as_secs_f64() * 1e3,
                "identical_to_other_compiler": identical,
            }),
        });
    }
    Ok(Family {
        name: "compilers".into(),
        title: "naga against glslang SPIR-V".into(),
        note: format!(
            "Every example scene and the built-in cube{}, drawn once with glslang's SPIR-V and once with naga's, each in a fresh \
             context without a pipeline cache. Time is the median of {frames} repeated frames, as a ratio to glslang on the \
             same scene; pipeline creation and first-frame times (where lavapipe JIT-compiles) are in the JSON. The y value \
             is the FLIP of each image against the other compiler's: there is no third compiler to judge by.",
            if quick { " at a quarter size" } else { "" }
        ),
        reference: "the other compiler's image of the same scene".into(),
        baseline: "glslang on the same scene".into(),
        device,
        quick,
        points,
        measurements: json!({}),
        conclusions: Vec::new(),
    })
}
