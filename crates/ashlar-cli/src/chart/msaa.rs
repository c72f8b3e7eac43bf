//! The `msaa` family: every sample count the device offers, on the seed cube and the bunny's
//! silhouette, against a 16× supersampled render of the same geometry (4× the size, one
//! sample, box-downsampled in linear light). The edge error is the RMSE over the pixels whose
//! 16 samples disagree.

use serde_json::json;

use super::filters::measure;
use ashlar::reference::downsample;
use super::{errors, rgb, Family, Point, Progress};
use ashlar::gpu::Context;
use ashlar::model::Scene;
use ashlar::render::{RenderOptions, Renderer, Target};
use crate::{Error, Result};

const FACTOR: u32 = 4;

/// Progress steps: per scene, the reference and each sample count.
pub fn steps(ctx: &Context) -> u64 {
    2 * (1 + counts(ctx).len() as u64)
}

/// The sample counts to chart: those of 1, 2, 4, 8 that colour and depth both support.
fn counts(ctx: &Context) -> Vec<u32> {
    let l = ctx.device().limits();
    let supported = l.framebuffer_color_sample_counts & l.framebuffer_depth_sample_counts;
    [1u32, 2, 4, 8].into_iter().filter(|&n| supported.contains(ash::vk::SampleCountFlags::from_raw(n))).collect()
}

fn scenes() -> Result<Vec<(&'static str, Scene)>> {
    let bunny = crate::fixtures::path("bunny.obj")?;
    let bunny = Scene::load(&bunny).map_err(|e| Error::Usage(format!("the msaa chart draws the bunny: {e}")))?;
    Ok(vec![("cube", Scene::builtin_default()), ("bunny", bunny)])
}

/// RMSE over the masked pixels, 0..1.
fn masked_rmse(a: &image::RgbImage, b: &image::RgbImage, mask: &[bool]) -> f64 {
    let (mut sum, mut n) = (0.0f64, 0usize);
    for ((pa, pb), &m) in a.pixels().zip(b.pixels()).zip(mask) {
        if m {
            for c in 0..3 {
                let d = (pa[c] as f64 - pb[c] as f64) / 255.0;
                sum += d * d;
            }
            n += 3;
        }
    }
    if n == 0 { 0.0 } else { (sum / n as f64).sqrt() }
}

/// Runs the family.
pub fn run(ctx: &Context, quick: bool, progress: &Progress) -> Result<Family> {
    let side = if quick { 96 } else { 256 };
    let frames = if quick { 3 } else { 9 };
    let renderer = Renderer::new(ctx, RenderOptions::default());
    let mut points = Vec::new();
    let mut edge_counts = Vec::new();
    for (name, mut scene) in scenes()? {
        scene.output.size = [side, side];
        // The reference: the same camera (framed for the same aspect) at 4x the size.
        let mut big = scene.clone();
        big.output.size = [side * FACTOR, side * FACTOR];
        big.output.samples = 1;
        let (super_frame, _) = renderer.render(&big)?;
        let (reference, edges) = downsample(&super_frame, FACTOR);
        let reference = rgb(&reference);
        edge_counts.push(json!({ "scene": name, "edge_pixels": edges.iter().filter(|&&e| e).count() }));
        progress.step("msaa", &format!("{name} 16x reference"));
        let mut baseline = None;
        for n in counts(ctx) {
            scene.output.samples = n;
            let target = Target::new(ctx.device(), side, side, n)?;
            let (frame, ms) = measure(&renderer, &target, &scene, frames)?;
            let img = rgb(&frame);
            let (flip, rmse) = errors(&reference, &img);
            let base = *baseline.get_or_insert(ms.max(1e-6));
            points.push(Point {
                spread: Default::default(),
                method: format!("{n}x"),
                params: json!({ "scene": name, "label": format!("{n}x {name}") }),
                time_ms: ms,
                ratio: ms / base,
                flip,
                rmse,
                extra: json!({ "edge_rmse": masked_rmse(&reference, &img, &edges) }),
            });
            progress.step("msaa", &format!("{name} {n}x"));
        }
    }
    Ok(Family {
        name: "msaa".into(),
        title: "MSAA sample counts against a 16x supersampled render".into(),
        note: format!(
            "The seed cube and the pybullet bunny at {side}x{side}, drawn with every sample count the device supports, against \
             the same view rendered at {0}x the size with one sample and box-averaged in linear light (16 samples a pixel). \
             The JSON's edge_rmse is the RMSE over the pixels whose 16 samples are not all equal, where MSAA acts. Time is the \
             median of {frames} draws, as a ratio to 1x on the same scene.",
            FACTOR
        ),
        reference: "16x supersampled render (4x4 box in linear light)".into(),
        baseline: "1x on the same scene".into(),
        device: ctx.adapter().name.clone(),
        quick,
        points,
        measurements: json!({ "edges": edge_counts }),
        conclusions: Vec::new(),
    })
}
