//! The `filters` family: the receding checkerboard plane under the six WebGL min filters, each
//! with anisotropy 1, 2, 4, 8 and 16, against the CPU area-average reference; and the error of
//! far-off UV offsets against the same board at offset 0.

use std::time::Instant;

use serde_json::json;

use super::{errors, median_ms, rgb, rows, Family, Point, Progress};
use ashlar::gpu::Context;
use ashlar::model::{MinFilter, Scene, MIN_FILTERS};
use ashlar::render::{Frame, RenderOptions, Renderer, Target};
use crate::Result;

const ANISOTROPY: [f32; 5] = [1.0, 2.0, 4.0, 8.0, 16.0];
const OFFSETS: [f32; 5] = [0.0, 1e2, 1e4, 1e5, 1e6];

fn size(quick: bool) -> [u32; 2] {
    if quick { [192, 120] } else { [768, 480] }
}

/// Progress steps.
pub fn steps(_quick: bool) -> u64 {
    (MIN_FILTERS.len() * ANISOTROPY.len() + OFFSETS.len() + 1) as u64
}

pub use ashlar::reference::{plane_reference, plane_scene};

/// Renders `scene` once for the image and `frames` more times for the median frame time.
pub(crate) fn measure(renderer: &Renderer, target: &Target, scene: &Scene, frames: usize) -> Result<(Frame, f64)> {
    let prepared = renderer.prepare(scene, target)?;
    renderer.draw(&prepared, target)?; // the first draw JITs the shaders on lavapipe
    let times = (0..frames).map(|_| renderer.draw(&prepared, target)).collect::<ashlar::Result<Vec<_>>>()?;
    Ok((renderer.read(target)?, median_ms(times)))
}

/// Runs the family.
pub fn run(ctx: &Context, quick: bool, progress: &Progress) -> Result<Family> {
    let size = size(quick);
    let frames = if quick { 3 } else { 9 };
    let t = Instant::now();
    let (reference, view) = plane_reference(&plane_scene(size, MinFilter::Nearest, 1.0, [0.0; 2]), [0.0; 2]);
    let reference_ms = t.elapsed().as_secs_f64() * 1e3;
    progress.step("filters", "CPU reference");
    let reference = rgb(&reference);
    // The far field: from the plane's far edge down a quarter of the way to the bottom.
    let y0 = view.far_edge_row();
    let y1 = y0 + (size[1] - y0) / 4;
    let far_reference = rows(&reference, y0, y1);

    let renderer = Renderer::new(ctx, RenderOptions::default());
    let target = Target::new(ctx.device(), size[0], size[1], 1)?;
    let mut raw = Vec::new();
    for min in MIN_FILTERS {
        for aniso in ANISOTROPY {
            let (frame, ms) = measure(&renderer, &target, &plane_scene(size, min, aniso, [0.0; 2]), frames)?;
            let img = rgb(&frame);
            let (flip, rmse) = errors(&reference, &img);
            let (far_flip, far_rmse) = errors(&far_reference, &rows(&img, y0, y1));
            raw.push((min, aniso, ms, flip, rmse, far_flip, far_rmse));
            progress.step("filters", &format!("{} x{aniso}", min.name()));
        }
    }
    // The baseline is measured again last, and the faster of the two kept: the first
    // configuration alone would carry whatever the machine was doing when the sweep began.
    let (_, again) = measure(&renderer, &target, &plane_scene(size, MinFilter::Nearest, 1.0, [0.0; 2]), frames)?;
    let first = raw.iter().find(|r| r.0 == MinFilter::Nearest && r.1 == 1.0).map_or(again, |r| r.2);
    let baseline = first.min(again).max(1e-6);
    if let Some(r) = raw.iter_mut().find(|r| r.0 == MinFilter::Nearest && r.1 == 1.0) {
        r.2 = baseline;
    }
    let points = raw
        .iter()
        .map(|&(min, aniso, ms, flip, rmse, far_flip, far_rmse)| Point {
            spread: Default::default(),
            method: min.name().into(),
            params: json!({ "anisotropy": aniso }),
            time_ms: ms,
            ratio: ms / baseline,
            flip,
            rmse,
            extra: json!({ "far_flip": far_flip, "far_rmse": far_rmse }),
        })
        .collect();

    // Far-off UV offsets: the same board, shifted by whole repeats, against offset 0.
    let mut offsets = Vec::new();
    let mut at_zero: Option<image::RgbImage> = None;
    for off in OFFSETS {
        let scene = plane_scene(size, MinFilter::LinearMipmapLinear, 1.0, [off, off]);
        let (frame, _) = measure(&renderer, &target, &scene, 0)?;
        let img = rgb(&frame);
        let base = at_zero.get_or_insert_with(|| img.clone());
        let (flip, rmse) = errors(base, &img);
        offsets.push(json!({ "uv_offset": off, "flip_vs_offset_0": flip, "rmse_vs_offset_0": rmse }));
        progress.step("filters", &format!("uv offset {off}"));
    }
    Ok(Family {
        name: "filters".into(),
        title: "Min filters and anisotropy on the receding plane".into(),
        note: format!(
            "The receding checkerboard plane of examples/receding-plane.toml ({}x{}, no MSAA) under each of the six WebGL \
             min filters with anisotropy 1, 2, 4, 8 and 16. The reference is a CPU render whose every pixel is the average \
             of 32x32 jittered stratified samples of the exact checks (f64 ray-plane intersection, exact texel lookup), \
             made in {reference_ms:.0} ms. Time is the median of {frames} draws of the whole frame, as a ratio to NEAREST \
             without anisotropy. Anisotropy is applied only to the LINEAR-within-level mipmapped filters (see the README), \
             so the other filters' points at higher anisotropy repeat their anisotropy-1 image.",
            size[0], size[1]
        ),
        reference: "CPU area average, 32x32 jittered samples per pixel, exact texel lookup".into(),
        baseline: "NEAREST, anisotropy 1".into(),
        device: ctx.adapter().name.clone(),
        quick,
        points,
        measurements: json!({ "far_field_rows": [y0, y1], "uv_offsets": offsets }),
        conclusions: Vec::new(),
    })
}
