//! The `bake` family: the seed's normal-mapping claim measured. A 4M-triangle mesh is drawn as
//! 500 triangles with a normal map baked from it; how much of its look does that keep, and
//! what does it cost?
//!
//! The dense mesh is the demo's noise-displaced torus ([`DenseTorus`]). It is simplified by
//! meshoptimizer to budgets of 100 to 100k triangles (smooth normals recomputed), and each
//! simplified mesh is drawn plain and with a MikkTSpace normal map baked from the dense mesh.
//! Every draw is compared with the dense mesh's render from three viewpoints: from above, from
//! the side, and grazing, where the silhouette shows what a normal map cannot fix. The y axis
//! is FLIP averaged over the three; the right panel is the grazing view alone. x is the frame
//! time as a ratio to the dense mesh's. Two mismatch points bake in one tangent frame and read
//! in the other at 500 triangles, on the torus's layout and on a shearing grid atlas, which
//! is why the renderer must use the baker's frame.

use std::sync::Arc;

use glam::Vec3;
use serde_json::json;

use super::filters::measure;
use super::loglog::{self, Axes};
use super::{errors, rgb, Family, Point, Progress};
use ashlar::asset::image::{TexelImage, Texels};
use ashlar_tools::bake::unwrap::unwrap;
use ashlar_tools::bake::raycast::Caster;
use ashlar_tools::bake::{bake_onto, BakeOptions};
use ashlar::gpu::Context;
use ashlar_tools::dense_torus::DenseTorus;
use ashlar_tools::simplify::{simplify, uv_foldovers, NormalsOut, SimplifyOptions, Target as Budget};
use ashlar::model::{CameraSpec, Light, Mesh, NormalMap, Scene, TangentMethod, TextureSource};
use ashlar::render::{RenderOptions, Renderer, Target};
use crate::{Error, Result};

fn axes(f: &Family, draw: impl FnOnce(&Axes) -> Result<Vec<u8>>) -> Result<Vec<u8>> {
    let grazing = |p: &Point| p.extra.get("flip_grazing").and_then(|v| v.as_f64()).unwrap_or(0.0);
    let flip = |p: &Point| p.flip;
    draw(&Axes {
        x_desc: format!("frame time, ms (mean of the views; baseline {})", f.baseline),
        left: ("FLIP mean vs dense render, three views", &flip),
        right: ("FLIP mean vs dense render, grazing view", &grazing),
    })
}

/// The chart as SVG text: both panels on log-log axes, as budgets span three decades.
pub fn svg(f: &Family) -> Result<String> {
    let bytes = axes(f, |a| loglog::svg_with(f, a).map(String::into_bytes))?;
    Ok(String::from_utf8(bytes).expect("SVG is text"))
}

/// The chart as PNG bytes.
pub fn png(f: &Family) -> Result<Vec<u8>> {
    axes(f, |a| loglog::png_with(f, a))
}

const BUDGETS: [usize; 7] = [100, 250, 500, 1_000, 5_000, 20_000, 100_000];

/// The triangle budget the mismatch points are made at (the seed's 500).
const MISMATCH_AT: usize = 500;

/// The three viewpoints: (name, eye). All look at the torus's centre.
const VIEWS: [(&str, [f32; 3]); 3] = [("above", [0.0, 2.3, 2.9]), ("side", [3.3, 1.0, 0.8]), ("grazing", [3.4, 0.18, 0.9])];

fn budgets(quick: bool) -> Vec<usize> {
    if quick { vec![100, 500, 5_000] } else { BUDGETS.to_vec() }
}

/// Progress steps: the dense mesh and its renders, then each budget.
pub fn steps(quick: bool) -> u64 {
    1 + budgets(quick).len() as u64
}

fn scene(mesh: Mesh, map: Option<(&TexelImage, TangentMethod)>, side: u32, eye: [f32; 3]) -> Scene {
    let mut scene = Scene::of_mesh("torus".into(), mesh);
    if let Some((img, tangents)) = map {
        let mut nm = NormalMap::new(TextureSource::Image { path: "baked normal map".into(), image: Arc::new(img.clone()) });
        nm.tangents = tangents;
        for m in &mut scene.objects[0].mesh.materials {
            m.normal_map = Some(nm.clone());
        }
    }
    scene.output.size = [side, side];
    scene.output.samples = 1;
    scene.camera = Some(CameraSpec { eye: Vec3::from(eye), target: Vec3::ZERO, up: Vec3::Y, fov_y: 40.0 });
    scene.lights = vec![Light { direction: Vec3::new(0.5, -0.7, -0.5).normalize(), color: Vec3::ONE }];
    scene
}

fn image_of(b: &ashlar_tools::bake::Baked) -> TexelImage {
    let rgba = b.rgb8().chunks_exact(3).flat_map(|c| [c[0], c[1], c[2], 255]).collect();
    TexelImage { width: b.size, height: b.size, texels: Texels::Rgba8(rgba) }
}

/// Draws `mesh` (with `map`) from every view: (mean FLIP, grazing FLIP, mean RMSE, mean ms).
fn views(renderer: &Renderer, target: &Target, refs: &[image::RgbImage], mesh: &Mesh, map: Option<(&TexelImage, TangentMethod)>, side: u32, frames: usize) -> Result<([f64; 4], Vec<f64>)> {
    let mut per = Vec::new();
    let (mut flip, mut rmse, mut ms) = (0.0, 0.0, 0.0);
    for (k, (_, eye)) in VIEWS.iter().enumerate() {
        let (frame, t) = measure(renderer, target, &scene(mesh.clone(), map, side, *eye), frames)?;
        let (f, r) = errors(&refs[k], &rgb(&frame));
        per.push(f);
        flip += f / 3.0;
        rmse += r / 3.0;
        ms += t / 3.0;
    }
    Ok(([flip, per[2], rmse, ms], per))
}

/// Runs the family.
pub fn run(ctx: &Context, quick: bool, progress: &Progress) -> Result<Family> {
    let dense_triangles = if quick { 200_000 } else { 4_000_000 };
    let (side, frames, map_size, samples) = if quick { (128, 1, 256, 1) } else { (512, 5, 1024, 4) };
    let renderer = Renderer::new(ctx, RenderOptions::default());
    let target = Target::new(ctx.device(), side, side, 1)?;
    let dense = DenseTorus::with_triangles(dense_triangles).mesh();
    let mut refs = Vec::new();
    let mut dense_ms = 0.0;
    for (_, eye) in VIEWS {
        let (frame, ms) = measure(&renderer, &target, &scene(dense.clone(), None, side, eye), frames)?;
        refs.push(rgb(&frame));
        dense_ms += ms / 3.0;
    }
    let base = dense_ms.max(1e-6);
    progress.step("bake", &format!("dense {} triangles", dense.triangle_count()));
    // meshoptimizer leaves a few slivers folded over in UV at the larger budgets; the chart
    // bakes through them and records the overlap.
    let bake_options = |tangents| BakeOptions { size: map_size, samples, tangents, allow_overlap: true, ..BakeOptions::default() };
    // One BVH over the dense mesh serves every bake (a 4M-triangle build is seconds).
    let caster = Caster::new(&dense);
    let bake = |low: &Mesh, o: &BakeOptions| bake_onto(&caster, &dense, low, o, &|_| {}).map_err(|e| Error::Usage(format!("chart bake: {e}")));
    let mut points = Vec::new();
    let mut simplified = Vec::new();
    for b in budgets(quick) {
        let opts = SimplifyOptions { target: Some(Budget::Triangles(b)), max_error: None, lock_border: false, normals: NormalsOut::Recompute };
        let low = simplify(&dense, &opts).map_err(|e| Error::Usage(format!("chart bake: simplify to {b}: {e}")))?;
        let tris = low.mesh.triangle_count();
        simplified.push(json!({ "budget": b, "triangles": tris, "relative_error": low.relative_error, "absolute_error": low.absolute_error }));
        let mut point = |method: &str, m: [f64; 4], per: Vec<f64>, extra: serde_json::Value| {
            points.push(Point {
                spread: Default::default(),
                method: method.into(),
                params: json!({ "label": human(tris), "triangles": tris }),
                time_ms: m[3],
                ratio: m[3] / base,
                flip: m[0],
                rmse: m[2],
                extra: json!({ "flip_grazing": m[1], "flip_views": per, "views": VIEWS.map(|v| v.0), "detail": extra }),
            });
        };
        let (m, per) = views(&renderer, &target, &refs, &low.mesh, None, side, frames)?;
        point("simplified", m, per, json!({}));
        let baked = bake(&low.mesh, &bake_options(TangentMethod::MikkTSpace))?;
        let img = image_of(&baked);
        let (m, per) = views(&renderer, &target, &refs, &low.mesh, Some((&img, TangentMethod::MikkTSpace)), side, frames)?;
        point("simplified + normal map", m, per, json!({ "no_hit": baked.no_hit, "overlapping_texels": baked.overlapping, "uv_foldovers": uv_foldovers(&low.mesh), "bake_ms": baked.times.cast.as_secs_f64() * 1e3 }));
        if b == MISMATCH_AT {
            // On the torus's own layout the two frames barely differ (u and v run along
            // orthogonal directions); on the grid atlas of `--unwrap`, every triangle is sheared
            // onto a right triangle, and reading in the other frame turns each normal.
            let (m, per) = views(&renderer, &target, &refs, &low.mesh, Some((&img, TangentMethod::Seed)), side, frames)?;
            point("mismatch: MikkTSpace bake, seed render", m, per, json!({ "layout": "torus" }));
            let atlas = unwrap(&low.mesh, map_size).map_err(|e| Error::Usage(format!("chart bake: {e}")))?;
            for (baked_in, read_in, method) in [
                (TangentMethod::MikkTSpace, TangentMethod::MikkTSpace, "grid atlas: MikkTSpace bake and render"),
                (TangentMethod::Seed, TangentMethod::Seed, "grid atlas: seed bake and render"),
                (TangentMethod::Seed, TangentMethod::MikkTSpace, "mismatch: grid atlas, seed bake, MikkTSpace render"),
                (TangentMethod::MikkTSpace, TangentMethod::Seed, "mismatch: grid atlas, MikkTSpace bake, seed render"),
            ] {
                let map = bake(&atlas, &bake_options(baked_in))?;
                let (m, per) = views(&renderer, &target, &refs, &atlas, Some((&image_of(&map), read_in)), side, frames)?;
                point(method, m, per, json!({ "layout": "grid atlas", "baked_in": baked_in.name(), "read_in": read_in.name() }));
            }
        }
        progress.step("bake", &format!("{b} triangles"));
    }
    Ok(Family {
        name: "bake".into(),
        title: "Normal mapping: simplified meshes with and without a baked map".into(),
        note: format!(
            "The demo's noise-displaced torus at {} triangles, simplified by meshoptimizer to budgets of {} triangles \
             (smooth normals recomputed) and drawn plain and with a {map_size}² MikkTSpace normal map baked from the dense mesh \
             ({samples} sample(s) a texel). Each draw is compared with the dense mesh's render at {side}x{side} from three views \
             (above, side, grazing): y is FLIP averaged over them, the right panel the grazing view alone, where the silhouette \
             shows what a normal map cannot fix. x is the frame time (median of {frames}, mean over the views) as a ratio to the \
             dense mesh's. At {MISMATCH_AT} triangles the map is also read in the other tangent frame than it was baked in \
             (the mismatch points). meshoptimizer folds a few slivers over in UV at the larger budgets; the bake \
             goes through them (each point's `overlapping_texels`). The mismatch points: on the torus's own layout, whose u and v run along orthogonal directions, and on the \
             grid atlas of `--unwrap`, which shears every triangle, so that the frames differ.",
            dense.triangle_count(),
            budgets(quick).iter().map(|b| human(*b)).collect::<Vec<_>>().join(", "),
        ),
        reference: format!("the dense mesh ({} triangles) rendered from the same views", dense.triangle_count()),
        baseline: format!("dense mesh, {} triangles", human(dense.triangle_count())),
        device: ctx.adapter().name.clone(),
        quick,
        points,
        measurements: json!({ "dense_triangles": dense.triangle_count(), "dense_ms": dense_ms, "simplified": simplified, "views": VIEWS.map(|v| json!({ "name": v.0, "eye": v.1 })) }),
        conclusions: Vec::new(),
    })
}

fn human(n: usize) -> String {
    match n {
        n if n >= 1_000_000 && n % 100_000 == 0 => format!("{}M", n as f64 / 1e6),
        n if n >= 1_000 && n % 1000 == 0 => format!("{}k", n / 1000),
        n => n.to_string(),
    }
}
