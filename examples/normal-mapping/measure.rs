//! Renders the normal-mapping demo's scenes, the first being the reference (the dense mesh),
//! each warm (median of `FRAMES` draws after one that compiles its shaders), writes each image
//! and prints a table row: triangles, frame time, FLIP against the reference.
//! `cargo run --release --example normal-mapping-measure -- OUT_DIR SCENE.toml...`
use std::path::Path;

use ashlar::{Context, ContextOptions, Renderer, RenderOptions, Scene, Target};

const FRAMES: usize = 5;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (out, scenes) = args.split_first().ok_or("usage: normal-mapping-measure OUT_DIR SCENE.toml...")?;
    let ctx = Context::new(&ContextOptions::default())?;
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let mut reference: Option<image::RgbImage> = None;
    println!("| scene | triangles | frame (ms, median of {FRAMES}) | FLIP vs {} |", scenes[0]);
    println!("|---|---:|---:|---:|");
    for path in scenes {
        let mut scene = Scene::load(Path::new(path))?;
        scene.decode_textures()?;
        let [w, h] = scene.output.size;
        let target = Target::new(ctx.device(), w, h, scene.output.samples)?;
        let prepared = renderer.prepare(&scene, &target)?;
        renderer.draw(&prepared, &target)?;
        let mut times: Vec<_> = (0..FRAMES).map(|_| renderer.draw(&prepared, &target)).collect::<Result<_, _>>()?;
        times.sort();
        let frame = renderer.read(&target)?;
        let rgb: Vec<u8> = frame.rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
        let img = image::RgbImage::from_raw(w, h, rgb).ok_or("frame size")?;
        let stem = Path::new(path).file_stem().and_then(|s| s.to_str()).ok_or("scene name")?;
        img.save(Path::new(out).join(format!("{stem}.png")))?;
        let flip = reference.as_ref().map_or(0.0, |r| ashlar_diff::flip(r, &img, ashlar_diff::defaults::PPD, &[]).0.mean);
        let tris: usize = scene.objects.iter().map(|o| o.mesh.triangle_count()).sum();
        println!("| {stem} | {tris} | {:.1} | {flip:.4} |", times[FRAMES / 2].as_secs_f64() * 1e3);
        reference.get_or_insert(img);
    }
    Ok(())
}
