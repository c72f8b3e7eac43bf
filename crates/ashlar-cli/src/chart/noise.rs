//! The `noise` family (issue 12 §3): the seed's fractal value noise on the CPU and the GPU.
//!
//! - **Speed against accuracy.** 2D and 3D grids at octaves 1 to 16 and every interpolation,
//!   through `noise_on_cpu` (f64 on every core, f32 output) and `noise_on_gpu` (`noise.comp`,
//!   readback included). x: the median time per sample; y: the largest |value − reference| over
//!   the grid, the reference being `Noise::fractal` evaluated directly per sample in f64 at the
//!   same positions (so the CPU's error is its f32 rounding alone).
//! - **Large coordinates.** A small grid at t₀ + x for t₀ = 1, 10, …, 1e9, against the f64
//!   reference at (t₀ mod n) + x, for the GPU, the CPU, and a naive f32 implementation of the
//!   same definition (`noise_naive.rs`, kept for this chart only).
//!
//! Both panels are drawn on log-log axes (`noise_plot.rs`).

use std::time::Instant;

use serde_json::json;

use super::{median_ms, noise_naive, Family, Point, Progress};
use ashlar::gpu::Context;
use ashlar::model::noise::{Interp, Noise};
use ashlar::render::{noise_gpu_exact, noise_on_cpu, noise_on_gpu};
use crate::{Error, Result};

/// The interpolations, in the order they are drawn.
pub(super) const INTERPS: [(Interp, &str); 4] =
    [(Interp::Linear, "linear"), (Interp::Cosine, "cosine"), (Interp::Smoothstep, "smoothstep"), (Interp::Quintic, "quintic")];

/// The large-coordinate magnitudes t₀ = 10^e, e = 0..=9.
const DECADES: i32 = 9;
/// The lattice period of the speed panel.
const PERIOD: u32 = 16;
/// The speed panel's grid origin (small: the far case is the other panel's).
const ORIGIN: [f64; 3] = [0.3, 0.7, 0.1];
/// The large-coordinate grid's offsets x₀ from t₀ per axis and its spacing: multiples of 1/64,
/// so t₀ + x₀ + i·spacing is exact in f64 up to t₀ = 1e9 (36 bits), and the reference point
/// (t₀ mod n) + x is the same number the far one reduces to.
const FAR_X0: [f64; 3] = [19.0 / 64.0, 37.0 / 64.0, 11.0 / 64.0];
const FAR_SCALE: f64 = 13.0 / 64.0;
/// The bound issue 12 sets for far coordinates, drawn on the chart.
pub(super) const BOUND: f64 = 1e-5;

struct Settings {
    size2: [u32; 3],
    size3: [u32; 3],
    octaves: &'static [u32],
    runs: usize,
}

fn settings(quick: bool) -> Settings {
    match quick {
        true => Settings { size2: [32, 32, 1], size3: [10, 10, 10], octaves: &[1, 4, 16], runs: 3 },
        false => Settings { size2: [512, 512, 1], size3: [64, 64, 64], octaves: &[1, 2, 4, 8, 16], runs: 5 },
    }
}

/// Progress steps: each (dims, octaves, interpolation) point pair, and the far panel.
pub fn steps(quick: bool) -> u64 {
    (2 * settings(quick).octaves.len() * INTERPS.len() + 1) as u64
}

/// The large-coordinate panel's noise: 8 octaves of smoothstep on a period of 256.
fn far_noise(dims: u32) -> Noise {
    Noise { octaves: 8, seed: 1, ..Noise::new(dims, 256, Interp::Smoothstep) }
}

/// The positions `noise_on_cpu` samples (origin reduced mod n in f64, then + idx · scale), in
/// x-fastest order.
fn positions(noise: &Noise, size: [u32; 3], origin: [f64; 3], scale: f64) -> Vec<[f64; 3]> {
    let n = noise.period as f64;
    let base = if noise.lacunarity.fract() == 0.0 { origin.map(|o| o.rem_euclid(n)) } else { origin };
    let mut out = Vec::with_capacity(size.iter().map(|&s| s as usize).product());
    for k in 0..size[2] {
        for j in 0..size[1] {
            for i in 0..size[0] {
                out.push([base[0] + i as f64 * scale, base[1] + j as f64 * scale, base[2] + k as f64 * scale]);
            }
        }
    }
    out
}

/// `Noise::fractal` at every position, in f64, spread over the cores (each value is computed
/// alone, so the split changes nothing).
fn reference(noise: &Noise, at: &[[f64; 3]]) -> Vec<f64> {
    let mut out = vec![0.0; at.len()];
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get()).max(1);
    let per = at.len().div_ceil(threads).max(1);
    std::thread::scope(|s| {
        for (chunk, ps) in out.chunks_mut(per).zip(at.chunks(per)) {
            s.spawn(move || {
                for (v, p) in chunk.iter_mut().zip(ps) {
                    *v = noise.fractal(*p);
                }
            });
        }
    });
    out
}

/// (max, RMS) of |value − reference|.
fn error(values: &[f32], reference: &[f64]) -> Result<(f64, f64)> {
    if values.len() != reference.len() {
        return Err(Error::Usage(format!("noise chart: {} values against {} references", values.len(), reference.len())));
    }
    let (mut max, mut sq) = (0.0f64, 0.0f64);
    for (v, r) in values.iter().zip(reference) {
        let d = (*v as f64 - r).abs();
        max = max.max(d);
        sq += d * d;
    }
    Ok((max, (sq / values.len().max(1) as f64).sqrt()))
}

/// The speed panel's points for one dimension.
fn speed(ctx: &Context, s: &Settings, dims: u32, progress: &Progress, points: &mut Vec<Point>) -> Result<()> {
    let size = if dims == 2 { s.size2 } else { s.size3 };
    let samples = size.iter().map(|&v| v as usize).product::<usize>();
    let scale = PERIOD as f64 / size[0] as f64;
    for &octaves in s.octaves {
        for (interp, name) in INTERPS {
            let noise = Noise { octaves, seed: 1, ..Noise::new(dims, PERIOD, interp) };
            let want = reference(&noise, &positions(&noise, size, ORIGIN, scale));
            // One untimed run of each (lavapipe JIT-compiles a pipeline at its first dispatch),
            // then both interleaved, so a slow spell of the machine falls on both alike.
            let cpu = noise_on_cpu(&noise, size, ORIGIN, scale)?;
            let gpu = noise_on_gpu(ctx, &noise, size, ORIGIN, scale)?;
            let (mut cpu_t, mut gpu_t) = (Vec::new(), Vec::new());
            for _ in 0..s.runs {
                let t = Instant::now();
                std::hint::black_box(noise_on_cpu(&noise, size, ORIGIN, scale)?);
                cpu_t.push(t.elapsed());
                let t = Instant::now();
                std::hint::black_box(noise_on_gpu(ctx, &noise, size, ORIGIN, scale)?);
                gpu_t.push(t.elapsed());
            }
            for (path, values, times) in [("CPU", cpu, cpu_t), ("GPU", gpu, gpu_t)] {
                let (max, rms) = error(&values, &want)?;
                let time_ms = median_ms(times);
                points.push(Point {
                    spread: Default::default(),
                    method: format!("{path} {dims}D"),
                    params: json!({ "dims": dims, "octaves": octaves, "interp": name, "size": size, "samples": samples }),
                    time_ms,
                    ratio: 0.0,
                    flip: max,
                    rmse: rms,
                    extra: json!({
                        "max_abs_error": max,
                        "rms_error": rms,
                        "ns_per_sample": time_ms * 1e6 / samples as f64,
                        "gpu_exact": noise_gpu_exact(&noise),
                    }),
                });
            }
            progress.step("noise", &format!("{dims}D {octaves} octaves {name}"));
        }
    }
    Ok(())
}

/// One large-coordinate series: the largest error at each magnitude.
#[derive(serde::Serialize)]
struct FarSeries {
    method: &'static str,
    dims: u32,
    max_error: Vec<f64>,
}

/// The large-coordinate panel: every series at every magnitude.
fn far(ctx: &Context) -> Result<(Vec<f64>, Vec<FarSeries>)> {
    let magnitudes: Vec<f64> = (0..=DECADES).map(|e| 10f64.powi(e)).collect();
    let mut series = Vec::new();
    for dims in [2u32, 3] {
        let noise = far_noise(dims);
        let size = if dims == 2 { [16, 16, 1] } else { [8, 8, 8] };
        let n = noise.period as i64;
        let (mut gpu, mut cpu, mut naive) = (Vec::new(), Vec::new(), Vec::new());
        for &t0 in &magnitudes {
            // The far origin t₀ + x₀, and the near one, (t₀ mod n) + x₀, by integer arithmetic.
            let origin = FAR_X0.map(|x| t0 + x);
            let near = FAR_X0.map(|x| (t0 as i64).rem_euclid(n) as f64 + x);
            let want = reference(&noise, &positions(&noise, size, near, FAR_SCALE));
            gpu.push(error(&noise_on_gpu(ctx, &noise, size, origin, FAR_SCALE)?, &want)?.0);
            cpu.push(error(&noise_on_cpu(&noise, size, origin, FAR_SCALE)?, &want)?.0);
            // The naive one takes the far position as it is, t as f32 (no reduction first).
            let at: Vec<f32> = far_positions(size, origin).iter().map(|p| noise_naive::fractal(&noise, p.map(|x| x as f32))).collect();
            naive.push(error(&at, &want)?.0);
        }
        series.push(FarSeries { method: "GPU", dims, max_error: gpu });
        series.push(FarSeries { method: "CPU", dims, max_error: cpu });
        series.push(FarSeries { method: "naive f32", dims, max_error: naive });
    }
    Ok((magnitudes, series))
}

/// t₀ + x₀ + idx · spacing, unreduced, in f64 (exact: see [`FAR_X0`]).
fn far_positions(size: [u32; 3], origin: [f64; 3]) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    for k in 0..size[2] {
        for j in 0..size[1] {
            for i in 0..size[0] {
                out.push([origin[0] + i as f64 * FAR_SCALE, origin[1] + j as f64 * FAR_SCALE, origin[2] + k as f64 * FAR_SCALE]);
            }
        }
    }
    out
}

/// Runs the family.
pub fn run(ctx: &Context, quick: bool, progress: &Progress) -> Result<Family> {
    let s = settings(quick);
    let mut points = Vec::new();
    for dims in [2, 3] {
        speed(ctx, &s, dims, progress, &mut points)?;
    }
    // The baseline: the seed's own noise (2D, one octave, linear) on the CPU, per sample.
    let per_sample = |p: &Point| p.extra["ns_per_sample"].as_f64().unwrap_or(0.0);
    let baseline = points
        .iter()
        .find(|p| p.method == "CPU 2D" && p.params["octaves"] == 1 && p.params["interp"] == "linear")
        .map(per_sample)
        .ok_or_else(|| Error::Usage("noise chart: no baseline point".into()))?;
    for p in &mut points {
        p.ratio = per_sample(p) / baseline.max(1e-12);
    }
    let t = Instant::now();
    let (magnitudes, series) = far(ctx)?;
    let far_ms = t.elapsed().as_secs_f64() * 1e3;
    progress.step("noise", "large coordinates");
    let at = |method: &str, dims: u32, e: usize| series.iter().find(|f| f.method == method && f.dims == dims).map_or(f64::NAN, |f| f.max_error[e]);
    let worst = |method: &str| series.iter().filter(|f| f.method == method).flat_map(|f| f.max_error.iter().copied()).fold(0.0f64, f64::max);
    let far_n = far_noise(2);
    Ok(Family {
        name: "noise".into(),
        title: "Fractal value noise: CPU and GPU, speed, accuracy and far coordinates".into(),
        note: format!(
            "Left: the seed's fractal value noise (period {PERIOD}, lacunarity 2, gain 1/2, seed 1) over a {} 2D and a {} 3D grid \
             (one period across the width, origin {ORIGIN:?}), at octaves {:?} and the four interpolations (marker), through \
             noise_on_cpu (f64 on every core, f32 output) and noise_on_gpu (shaders/noise.comp: integer lattice cell plus 64-bit \
             fixed-point fraction; the time includes the buffer, the submit and the readback). x: absolute median time per \
             sample over {} runs, log axis (ratio in the JSON: to the CPU's 2D 1-octave linear noise, the seed's, {baseline:.1} ns \
             a sample). y: the largest |value - reference| over the grid, log axis, against Noise::fractal evaluated directly per \
             sample in f64 at the same positions, so the CPU's error is f32 rounding alone. Right: a 16x16 (2D) and 8x8x8 (3D) grid \
             at t0 + x, spacing 13/64, for t0 = 1, 10, ..., 1e9 on every axis, against the f64 reference at (t0 mod n) + x \
             (period {}, {} octaves, smoothstep); the naive f32 series is the same definition with the position a plain f32 (t as \
             f32, floor and each octave's L^k t in f32, chart-only code). Errors below 1e-9 are drawn at 1e-9. Measured: naive \
             f32 {:.2e} at 1e7 and {:.2e} at 1e9 (2D); GPU at most {:.2e} and CPU at most {:.2e} at any magnitude; the dotted line \
             is the issue's 1e-5 bound.",
            show(s.size2),
            show(s.size3),
            s.octaves,
            s.runs,
            far_n.period,
            far_n.octaves,
            at("naive f32", 2, 7),
            at("naive f32", 2, 9),
            worst("GPU"),
            worst("CPU"),
        ),
        reference: "Noise::fractal (model/noise.rs) evaluated directly per sample in f64; far points against (t0 mod n) + x".into(),
        baseline: format!("noise_on_cpu, 2D, 1 octave, linear: {baseline:.1} ns a sample"),
        device: ctx.adapter().name.clone(),
        quick,
        points,
        measurements: json!({
            "baseline_ns_per_sample": baseline,
            "large_coordinates": {
                "magnitudes": magnitudes,
                "x0": FAR_X0,
                "spacing": FAR_SCALE,
                "period": far_n.period,
                "octaves": far_n.octaves,
                "interp": "smoothstep",
                "grid_2d": [16, 16],
                "grid_3d": [8, 8, 8],
                "bound": BOUND,
                "ms": far_ms,
                "series": series,
            },
        }),
        conclusions: Vec::new(),
    })
}

fn show(size: [u32; 3]) -> String {
    match size[2] {
        1 => format!("{}x{}", size[0], size[1]),
        _ => format!("{}x{}x{}", size[0], size[1], size[2]),
    }
}
