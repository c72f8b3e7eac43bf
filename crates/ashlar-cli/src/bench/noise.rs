//! `ashlar bench noise`: the seed's fractal value noise over one grid, in millions of samples a
//! second, each path as a ratio against a plain loop that only writes the same buffer, measured
//! in the same run:
//! - CPU: `Noise::fractal` in a loop on one thread, and `noise_on_cpu` on every core, against a
//!   single-threaded loop writing a trivial value per sample into a `Vec<f32>` (allocation
//!   included, as the noise paths allocate theirs);
//! - GPU: `noise_on_gpu` against `shaders/noise_fill.comp` (`render::noise::fill_on_gpu`), which
//!   has the same buffer, dispatch shape, submit and readback and writes a trivial value per
//!   sample. Both GPU times include the pipeline lookup (from the pipeline cache), the buffer's
//!   allocation, the submit and wait, and the readback into a `Vec<f32>`; their difference is
//!   an estimate of the noise shader's own time.
//!
//! On lavapipe the "GPU" is llvmpipe's threads on the same CPU; the run says which device.

use std::hint::black_box;
use std::time::{Duration, Instant};

use super::{median, ms, ratio};
use ashlar::gpu::Context;
use ashlar::model::noise::{Interp, Noise};
use ashlar::render::fill_on_gpu;
use ashlar::render::{noise_on_cpu, noise_on_gpu};
use crate::{Error, Result};

/// Options of `ashlar bench noise`.
#[derive(clap::Args, Debug, Clone)]
pub struct NoiseBenchArgs {
    /// Grid size, W[xH[xD]] (its axis count is the dimension unless `--dims` says otherwise)
    #[arg(long, value_name = "W[xH[xD]]", default_value = "512x512")]
    pub size: String,
    /// 1, 2 or 3 (default: the axis count of `--size`)
    #[arg(long, value_name = "1|2|3")]
    pub dims: Option<u32>,
    /// Terms of the fractal sum
    #[arg(long, default_value_t = 8)]
    pub octaves: u32,
    /// linear, cosine, smoothstep or quintic
    #[arg(long, default_value = "smoothstep")]
    pub interp: String,
    /// Lattice period
    #[arg(long, default_value_t = 16)]
    pub period: u32,
    /// Timed runs per row (the median is reported), after one untimed warm-up run
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
    /// Device, as for `render`
    #[arg(long)]
    pub device: Option<String>,
}

/// `W[xH[xD]]` with exactly `dims` axes, padded with 1s.
fn parse_size(s: &str, dims: Option<u32>) -> Result<([u32; 3], u32)> {
    let axes: Vec<u32> = s
        .split('x')
        .map(|a| a.trim().parse::<u32>().map_err(|_| Error::Usage(format!("`--size` must be W[xH[xD]] of whole numbers, got `{s}`"))))
        .collect::<Result<_>>()?;
    if axes.is_empty() || axes.len() > 3 {
        return Err(Error::Usage(format!("`--size` must have 1 to 3 axes, got `{s}`")));
    }
    let dims = dims.unwrap_or(axes.len() as u32);
    if dims as usize != axes.len() {
        return Err(Error::Usage(format!("`--size` {s} has {} axes but `--dims` is {dims}", axes.len())));
    }
    let mut size = [1u32; 3];
    size[..axes.len()].copy_from_slice(&axes);
    Ok((size, dims))
}

/// The CPU baseline: allocate the buffer and write a trivial value per sample, on one thread.
fn plain_fill(total: usize) -> Vec<f32> {
    let mut out: Vec<f32> = Vec::with_capacity(total);
    out.extend((0..total).map(|i| (i & 255) as f32 / 255.0));
    out
}

/// `Noise::fractal` per sample on one thread, at exactly the positions `noise_on_cpu` uses.
fn single_threaded(noise: &Noise, size: [u32; 3], scale: f64) -> Vec<f32> {
    let mut out = Vec::with_capacity(size.iter().map(|&s| s as usize).product());
    for k in 0..size[2] {
        for j in 0..size[1] {
            for i in 0..size[0] {
                out.push(noise.fractal([i as f64 * scale, j as f64 * scale, k as f64 * scale]) as f32);
            }
        }
    }
    out
}

/// `v` with four significant digits (a tiny grid's baseline takes well under 0.01 ms).
fn significant(v: f64) -> String {
    let digits = if v > 0.0 { (3 - v.log10().floor() as i32).clamp(0, 9) as usize } else { 2 };
    format!("{v:.digits$}")
}

/// Runs the benchmark and prints its table.
pub fn run(args: &NoiseBenchArgs) -> Result<()> {
    let (size, dims) = parse_size(&args.size, args.dims)?;
    let interp: Interp = args.interp.parse().map_err(|e: String| Error::Usage(format!("`--interp`: {e}")))?;
    let noise = Noise { octaves: args.octaves, seed: 1, ..Noise::new(dims, args.period, interp) };
    noise.check().map_err(Error::Usage)?;
    let total = size.iter().map(|&s| s as u64).product::<u64>();
    if size.contains(&0) || total > 1 << 27 {
        return Err(Error::Usage(format!("`--size` {} must have no 0 axis and at most 2^27 samples", args.size)));
    }
    let total = total as usize;
    let repeats = args.repeats.max(1);
    // One period across the width, as `ashlar noise` does by default.
    let scale = args.period as f64 / size[0] as f64;
    let mut options = crate::settings::context_options()?;
    if let Some(d) = &args.device {
        options.device = Some(d.clone());
    }
    let ctx = Context::new(&options)?;
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get());
    println!(
        "ashlar bench noise: {dims}D {} ({total} samples), period {}, {} octaves, {}, {repeats} runs each after a warm-up (medians), \
         {threads} CPU threads, on {}{}",
        args.size,
        args.period,
        args.octaves,
        args.interp,
        ctx.adapter().name,
        if ctx.validation().layer_enabled() { " (validation on: times distorted)" } else { "" }
    );

    type Path<'a> = Box<dyn Fn() -> ashlar::Result<Vec<f32>> + 'a>;
    let rows: [(&str, Path); 5] = [
        ("CPU baseline: one thread writes i mod 256 / 255", Box::new(|| Ok(plain_fill(total)))),
        ("CPU, one thread: Noise::fractal in a loop", Box::new(|| Ok(single_threaded(&noise, size, scale)))),
        ("CPU, all threads: noise_on_cpu", Box::new(|| noise_on_cpu(&noise, size, [0.0; 3], scale))),
        ("GPU baseline: noise_fill.comp + readback", Box::new(|| fill_on_gpu(&ctx, size))),
        ("GPU: noise_on_gpu (noise.comp + readback)", Box::new(|| noise_on_gpu(&ctx, &noise, size, [0.0; 3], scale))),
    ];
    // One untimed run of each (lavapipe JIT-compiles a pipeline at its first dispatch), kept to
    // check that the paths agree.
    let mut outputs = Vec::new();
    for (_, f) in &rows {
        outputs.push(f()?);
    }
    // Interleaved, so a slow spell of this shared machine falls on every row alike.
    let mut times: [Vec<Duration>; 5] = Default::default();
    for _ in 0..repeats {
        for (k, (_, f)) in rows.iter().enumerate() {
            let t = Instant::now();
            let v = black_box(f()?);
            times[k].push(t.elapsed());
            // Freed outside the timing: freeing is not the path's work.
            drop(v);
        }
    }
    let med: Vec<Duration> = times.into_iter().map(median).collect();
    let rate = |d: Duration| total as f64 / d.as_secs_f64().max(1e-9) / 1e6;
    println!("\n   {:<50} {:>13} {:>11} {:>9}", "", "time", "Msamples/s", "ratio");
    for (k, (label, _)) in rows.iter().enumerate() {
        let base = if k < 3 { med[0] } else { med[3] };
        println!("   {:<50} {:>10} ms {:>11.2} {:>8.2}x", label, significant(ms(med[k])), rate(med[k]), ratio(med[k], base));
    }
    let diff = |a: &[f32], b: &[f32]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
    let gpu_only = med[4].saturating_sub(med[3]);
    println!(
        "\n   noise_on_cpu / one thread: {:.2}x the rate. noise_on_gpu minus the fill (the noise shader's own share): {:.2} ms, {:.2} Msamples/s. \
         max |GPU - CPU| = {:.2e}, max |one thread - noise_on_cpu| = {:.2e}",
        ratio(med[1], med[2]),
        ms(gpu_only),
        rate(gpu_only),
        diff(&outputs[4], &outputs[2]),
        diff(&outputs[1], &outputs[2]),
    );
    Ok(())
}
