//! `ashlar bench render`: how long a render takes and where the time goes, on this device.
//!
//! Three figures, each the median of several runs, measured in one run of the command so they
//! can be read as ratios on a shared, noisy machine:
//! 1. the wall time of `ashlar render` (the built-in cube) from process start to PNG written,
//!    with a cold and a warm pipeline cache, against `ashlar --version` as the process baseline;
//! 2. the in-process split: context, pipeline, upload, draw, readback, PNG encode;
//! 3. draws per second with no readback.

use std::time::{Duration, Instant};

use ashlar::gpu::{Context, ContextOptions};
use ashlar::model::Scene;
use ashlar::render::{encode_png, Prepared};
use super::{median, ms, ratio, scratch, time_process};
use crate::{Error, Result};

#[derive(clap::Args, Debug, Clone)]
pub struct RenderBenchArgs {
    /// Runs per measurement (the median is reported)
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// Frames drawn for the draw-rate figure
    #[arg(long, default_value_t = 200)]
    pub frames: usize,
    /// Image side (square)
    #[arg(long, default_value_t = 512)]
    pub size: u32,
    /// Device, as for `render`
    #[arg(long)]
    pub device: Option<String>,
}


#[derive(Default, Clone, Copy)]
struct Split {
    context: Duration,
    pipeline: Duration,
    upload: Duration,
    draw: Duration,
    readback: Duration,
    encode: Duration,
}

fn split_once(scene: &Scene, device: &Option<String>) -> Result<Split> {
    let t = Instant::now();
    let ctx = Context::new(&ContextOptions { device: device.clone(), pipeline_cache: crate::settings::pipeline_cache_dir(), ..Default::default() })?;
    let context = t.elapsed();
    let mut p = Prepared::new(&ctx, scene)?;
    p.draw()?;
    let frame = p.read()?;
    let t = Instant::now();
    let bytes = encode_png(&frame).map_err(|source| Error::Io { path: "<png>".into(), source })?;
    std::hint::black_box(bytes);
    let tm = p.timings;
    Ok(Split { context, pipeline: tm.pipeline, upload: tm.upload, draw: tm.draw, readback: tm.readback, encode: t.elapsed() })
}

impl Default for RenderBenchArgs {
    fn default() -> Self {
        Self { runs: 5, frames: 200, size: 512, device: None }
    }
}

pub fn run(args: &RenderBenchArgs) -> Result<()> {
    let runs = args.runs.max(1);
    let exe = std::env::current_exe().map_err(|source| Error::Io { path: "ashlar".into(), source })?;
    let dir = scratch()?;
    let out = dir.join("bench.png");
    let size = format!("{0}x{0}", args.size);
    let out_s = out.to_string_lossy().into_owned();
    let mut render_args = vec!["render", "-o", &out_s, "--size", &size];
    if let Some(d) = &args.device {
        render_args.extend(["--device", d]);
    }

    println!("ashlar bench: built-in cube, {size}, 4x MSAA, {runs} runs each (medians)");
    let baseline = median((0..runs).map(|_| time_process(&exe, &["--version"], &dir, &dir)).collect::<Result<_>>()?);
    let cold = median(
        (0..runs)
            .map(|i| {
                let cache = dir.join(format!("cold-{i}"));
                time_process(&exe, &render_args, &cache, &cache)
            })
            .collect::<Result<_>>()?,
    );
    let warm_cache = dir.join("warm");
    time_process(&exe, &render_args, &warm_cache, &warm_cache)?;
    let warm = median((0..runs).map(|_| time_process(&exe, &render_args, &warm_cache, &warm_cache)).collect::<Result<_>>()?);
    // Mesa's cache warm but ashlar's VkPipelineCache empty: what the pipeline cache alone adds.
    let mesa_only = median(
        (0..runs)
            .map(|i| time_process(&exe, &render_args, &dir.join(format!("vk-cold-{i}")), &warm_cache))
            .collect::<Result<_>>()?,
    );
    println!("\n1. `ashlar render` wall time, process start to PNG written");
    println!("   process baseline (`ashlar --version`) {:8.1} ms   1.00x", ms(baseline));
    println!("   cold: both caches empty               {:8.1} ms  {:5.1}x baseline", ms(cold), ratio(cold, baseline));
    for (label, d) in [("warm: VkPipelineCache + Mesa cache", warm), ("Mesa cache only, VkPipelineCache empty", mesa_only)] {
        println!("   {label:<37} {:8.1} ms  {:5.1}x baseline, {:.2}x cold", ms(d), ratio(d, baseline), ratio(d, cold));
    }

    let mut scene = Scene::builtin_default();
    scene.output.size = [args.size, args.size];
    println!("\n2. in-process split (median of {runs}; share of the sum)");
    for (label, cache) in [("cold", None), ("warm", Some(dir.join("split-warm")))] {
        let mut splits = Vec::new();
        for i in 0..runs {
            let c = cache.clone().unwrap_or_else(|| dir.join(format!("split-cold-{i}")));
            // SAFETY of set_var: the bench is single-threaded here; the context reads it at creation.
            std::env::set_var("ASHLAR_CACHE_DIR", &c);
            std::env::set_var("MESA_SHADER_CACHE_DIR", &c);
            if cache.is_some() && i == 0 {
                split_once(&scene, &args.device)?; // prime the warm cache
            }
            splits.push(split_once(&scene, &args.device)?);
        }
        let pick = |f: fn(&Split) -> Duration| median(splits.iter().map(f).collect());
        let parts = [
            ("instance+device", pick(|s| s.context)),
            ("pipeline", pick(|s| s.pipeline)),
            ("upload", pick(|s| s.upload)),
            ("draw", pick(|s| s.draw)),
            ("readback", pick(|s| s.readback)),
            ("png encode", pick(|s| s.encode)),
        ];
        let total: Duration = parts.iter().map(|p| p.1).sum();
        println!("   {label}:");
        for (name, d) in parts {
            println!("     {name:<16} {:8.2} ms  {:5.1}%", ms(d), 100.0 * d.as_secs_f64() / total.as_secs_f64());
        }
    }

    std::env::set_var("ASHLAR_CACHE_DIR", dir.join("split-warm"));
    std::env::set_var("MESA_SHADER_CACHE_DIR", dir.join("split-warm"));
    let ctx = Context::new(&ContextOptions { device: args.device.clone(), pipeline_cache: crate::settings::pipeline_cache_dir(), ..Default::default() })?;
    let mut p = Prepared::new(&ctx, &scene)?;
    p.draw()?; // warm-up
    let t = Instant::now();
    for _ in 0..args.frames.max(1) {
        p.draw()?;
    }
    let elapsed = t.elapsed();
    let fps = args.frames.max(1) as f64 / elapsed.as_secs_f64();
    println!("\n3. repeated draws, no readback: {} frames in {:.1} ms = {fps:.1} frames/s", args.frames, ms(elapsed));
    println!("   device: {} ({})", ctx.adapter().name, ctx.adapter().driver_name);
    drop(p);
    drop(ctx);
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}
