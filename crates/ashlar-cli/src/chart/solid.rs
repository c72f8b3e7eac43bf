//! The `solid` family: the seed's claim about solid textures measured. "Storing the texture in
//! a file limits resolution and requires more space, but is faster. Procedural generation is
//! slower but requires less storage space and has potentially unlimited resolution."
//!
//! The wood cylinder, drawn with its wood evaluated per fragment and baked into 3D images of
//! 32³ to 512³ voxels along the longest axis (those the device's `maxImageDimension3D` allows),
//! against the procedural render at 4× the size, box-averaged in linear light. Each stored
//! point is labelled with its memory, the whole mip chain.

use serde_json::json;

use super::filters::measure;
use ashlar::reference::downsample;
use super::{errors, rgb, Family, Point, Progress};
use ashlar::gpu::Context;
use ashlar::model::{primitives, CameraSpec, Scene, SolidPattern, SolidStorage, SolidTexture};
use ashlar::render::{RenderOptions, Renderer, Target};
use crate::Result;

const FACTOR: u32 = 4;
const RESOLUTIONS: [u32; 5] = [32, 64, 128, 256, 512];

/// Progress steps: the reference, procedural, and each resolution.
pub fn steps(quick: bool) -> u64 {
    2 + resolutions(quick).len() as u64
}

fn resolutions(quick: bool) -> &'static [u32] {
    if quick { &RESOLUTIONS[..2] } else { &RESOLUTIONS }
}

/// The chart's wood: finer than the defaults (8 rings, 6 octaves), so that what a volume
/// cannot hold shows.
fn wood(storage: SolidStorage) -> SolidTexture {
    let mut s = SolidTexture::new(SolidPattern::Wood);
    s.ring_scale = 8.0;
    s.turbulence = 0.5;
    s.noise.octaves = 6;
    s.storage = storage;
    s
}

fn scene(side: u32, storage: SolidStorage) -> Scene {
    let mut scene = Scene::of_mesh("cylinder".into(), primitives::cylinder(96, 8));
    scene.objects[0].mesh.materials[0].solid = Some(wood(storage));
    scene.output.size = [side, side];
    scene.output.samples = 1;
    scene.camera = Some(CameraSpec { eye: glam::Vec3::new(0.0, 2.2, 2.6), target: glam::Vec3::new(0.0, 0.2, 0.0), up: glam::Vec3::Y, fov_y: 45.0 });
    scene
}

/// Bytes of a full 3D mip chain of one-byte voxels.
fn chain_bytes(mut v: [u32; 3]) -> u64 {
    let mut total = 0;
    loop {
        total += v.iter().map(|&s| s as u64).product::<u64>();
        if v == [1, 1, 1] {
            return total;
        }
        v = v.map(|s| (s / 2).max(1));
    }
}

fn human(bytes: u64) -> String {
    match bytes {
        b if b >= 1 << 20 => format!("{:.1} MiB", b as f64 / (1 << 20) as f64),
        b if b >= 1 << 10 => format!("{:.0} KiB", b as f64 / 1024.0),
        b => format!("{b} B"),
    }
}

/// Runs the family.
pub fn run(ctx: &Context, quick: bool, progress: &Progress) -> Result<Family> {
    let side = if quick { 96 } else { 384 };
    let frames = if quick { 3 } else { 9 };
    let renderer = Renderer::new(ctx, RenderOptions::default());
    let (big, _) = renderer.render(&scene(side * FACTOR, SolidStorage::Procedural))?;
    let reference = rgb(&downsample(&big, FACTOR).0);
    progress.step("solid", "4x procedural reference");
    let target = Target::new(ctx.device(), side, side, 1)?;
    let (frame, base) = measure(&renderer, &target, &scene(side, SolidStorage::Procedural), frames)?;
    let (flip, rmse) = errors(&reference, &rgb(&frame));
    let base = base.max(1e-6);
    let mut points = vec![Point {
        spread: Default::default(),
        method: "procedural".into(),
        params: json!({ "label": "procedural, 0 B" }),
        time_ms: base,
        ratio: 1.0,
        flip,
        rmse,
        extra: json!({ "bytes": 0 }),
    }];
    progress.step("solid", "procedural");
    let max = ctx.device().limits().max_image_dimension3_d;
    let mut skipped = Vec::new();
    let frame_of = ashlar::render::solid_frame_of(&scene(side, SolidStorage::Procedural).objects[0].mesh);
    for &r in resolutions(quick) {
        if r > max {
            skipped.push(r);
            progress.step("solid", &format!("{r}³ skipped"));
            continue;
        }
        let voxels = frame_of.voxels(r);
        let bytes = chain_bytes(voxels);
        let (frame, ms) = measure(&renderer, &target, &scene(side, SolidStorage::Voxels { resolution: r }), frames)?;
        let (flip, rmse) = errors(&reference, &rgb(&frame));
        points.push(Point {
            spread: Default::default(),
            method: "stored 3D".into(),
            params: json!({ "label": format!("{r}³, {}", human(bytes)), "resolution": r }),
            time_ms: ms,
            ratio: ms / base,
            flip,
            rmse,
            extra: json!({ "bytes": bytes, "voxels": voxels }),
        });
        progress.step("solid", &format!("{r}³"));
    }
    Ok(Family {
        name: "solid".into(),
        title: "Solid wood: stored in a 3D image against procedural".into(),
        note: format!(
            "The seed's wood cylinder at {side}x{side}, one sample, its wood (8 rings, 6 octaves of noise) evaluated per \
             fragment and baked on the GPU into R8 3D images of 32 to 512 voxels along the longest axis (full mip chains, \
             trilinear), against the procedural render at {FACTOR}x the size box-averaged in linear light. Each stored point \
             is labelled with its memory. Time is the median of {frames} draws, as a ratio to procedural.{}",
            if skipped.is_empty() { String::new() } else { format!(" Skipped, above this device's maxImageDimension3D of {max}: {skipped:?}.") }
        ),
        reference: format!("procedural render at {FACTOR}x the size, box-averaged"),
        baseline: "procedural, per fragment".into(),
        device: ctx.adapter().name.clone(),
        quick,
        points,
        measurements: json!({ "max_image_dimension_3d": max, "skipped": skipped }),
        conclusions: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn chain_bytes_sum_every_level() {
        assert_eq!(super::chain_bytes([64, 64, 1]), 5461);
        assert_eq!(super::chain_bytes([2, 2, 2]), 9);
    }
}
