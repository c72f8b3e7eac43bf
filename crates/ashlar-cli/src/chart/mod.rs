//! `ashlar chart`: speed against accuracy for every method, each family a chart.
//!
//! A family sweeps one kind of method (`filters`, `mips`, `msaa`, `compilers`, `cubemaps`,
//! `tangents`, `bump`, `noise`, `solid`, `terrain`, `bake`).
//! Every point is timed in the same run as the family's baseline (shown as a ratio to it) and
//! measured against an independent reference (`reference.rs`, or the family's own, as for
//! `cubemaps`): FLIP mean on the y axis, RMSE and the rest in the JSON. Each family writes
//! `FAMILY.svg`, `FAMILY.png` and `FAMILY.json`, and the run writes an `index.html` showing
//! every chart with its method note. `tangents` sweeps mesh size over three decades, so its
//! chart is drawn on log-log axes against absolute time (`loglog.rs`). `bump` is measured
//! against two references, the renderer's finest displacement and a CPU ray-cast, so its
//! chart has a panel for each. `noise` times the fractal value noise on the CPU and the GPU
//! against its own f64 reference, and charts the error far from the origin next to a naive f32
//! implementation, both on log-log axes (`noise_plot.rs`). `solid` weighs the seed's claim for
//! solid textures: stored 3D images of 32³ to 512³ against evaluation per fragment. `terrain`
//! sets full grids of 65² to 2049² against level of detail at 0.5 to 8 pixels of error, on a
//! noise terrain and a generated DEM-like one, with panels for frame time and triangles, both
//! on log x (`terrain.rs` draws it). `bake` weighs simplified meshes of 100 to 100k
//! triangles, plain and with a normal map baked from a 4M-triangle mesh, against that mesh's
//! render from three views, one of them grazing (its own panel).

mod bake;
mod bump;
mod compilers;
mod cubemaps;
pub(crate) mod filters;
mod glossy;
mod glossy_reference;
mod loglog;
mod mips;
mod msaa;
mod noise;
mod noise_naive;
mod noise_plot;
mod overlay;
mod solid;
mod summary;
// pub(crate): `ashlar noise` draws its 1D plot with the same font setup.
pub(crate) mod plot;
mod tangent_bake;
mod tangent_surfaces;
mod tangents;
mod terrain;
mod timing;
// For `ashlar bench terrain`'s field.
pub(crate) use terrain::dem_field;

use std::path::{Path, PathBuf};
use std::time::Duration;

use image::RgbImage;
use serde::{Deserialize, Serialize};

pub use timing::Spread;
use ashlar::gpu::Context;
use ashlar::render::Frame;
use crate::{Error, Result};

/// Options of `ashlar chart`.
#[derive(clap::Args, Debug, Clone)]
pub struct ChartArgs {
    /// Families to run (filters, mips, msaa, compilers, cubemaps, tangents, bump, noise, solid, terrain, bake); none: all
    pub families: Vec<String>,
    /// Where the charts, JSON and index.html go
    #[arg(long, default_value = "docs/charts")]
    pub out_dir: PathBuf,
    /// Small sizes and few repeats: the whole run fits in a test
    #[arg(long)]
    pub quick: bool,
    /// Device, as for `render`
    #[arg(long)]
    pub device: Option<String>,
}

/// The families, in the order they run and show.
pub const FAMILIES: [&str; 11] = ["filters", "mips", "msaa", "compilers", "cubemaps", "tangents", "bump", "noise", "solid", "terrain", "bake"];

/// One measured method.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Point {
    /// The series: the WebGL name where one applies (`LINEAR_MIPMAP_LINEAR`), else the method.
    pub method: String,
    /// What else distinguishes the point (anisotropy, size, scene, ...).
    pub params: serde_json::Value,
    /// Median time, milliseconds.
    pub time_ms: f64,
    /// `time_ms` over the family baseline's, measured in the same run.
    pub ratio: f64,
    /// FLIP mean against the reference: the y axis (`noise`: the largest absolute error).
    pub flip: f64,
    /// RMSE against the reference, 0..1 of full scale.
    pub rmse: f64,
    /// Every sample of the time, one a sweep (`timing.rs`); `time_ms` and `ratio` are their medians.
    #[serde(default)]
    pub spread: Spread,
    /// Family-specific figures (far-field error, edge error, per-level errors, ...).
    pub extra: serde_json::Value,
}

/// One family's chart.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Family {
    /// `filters`, `mips`, `msaa`, `compilers`, `cubemaps`, `tangents`, `bump`, `noise`, `solid`, `terrain` or `bake`.
    pub name: String,
    /// The chart's title.
    pub title: String,
    /// The method note shown under the chart.
    pub note: String,
    /// What the errors are measured against.
    pub reference: String,
    /// What the ratios are relative to.
    pub baseline: String,
    /// The device the times come from.
    pub device: String,
    /// Whether this was a `--quick` run.
    #[serde(default)]
    pub quick: bool,
    /// The points.
    pub points: Vec<Point>,
    /// Further measurements that are not points of the chart.
    #[serde(default)]
    pub measurements: serde_json::Value,
    /// What the chart says, a line per subject, computed from the points (`summary.rs`).
    #[serde(default)]
    pub conclusions: Vec<String>,
}

/// The median of some durations, in milliseconds.
pub(crate) fn median_ms(mut v: Vec<Duration>) -> f64 {
    v.sort();
    v.get(v.len() / 2).map_or(0.0, |d| d.as_secs_f64() * 1e3)
}

pub(crate) fn rgb(frame: &Frame) -> RgbImage {
    let rgb: Vec<u8> = frame.rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    RgbImage::from_raw(frame.width, frame.height, rgb).expect("frame size")
}

/// FLIP mean and RMSE of `actual` against `reference`.
pub(crate) fn errors(reference: &RgbImage, actual: &RgbImage) -> (f64, f64) {
    let (flip, _) = ashlar_diff::flip(reference, actual, ashlar_diff::defaults::PPD, &[]);
    let (abs, _) = ashlar_diff::abs(reference, actual, ashlar_diff::defaults::PIXEL_TOLERANCE);
    (flip.mean, abs.rmse)
}

/// Rows `y0..y1` of an image.
pub(crate) fn rows(img: &RgbImage, y0: u32, y1: u32) -> RgbImage {
    image::imageops::crop_imm(img, 0, y0, img.width(), y1.saturating_sub(y0).max(1)).to_image()
}

/// A progress bar on a terminal, nothing otherwise (indicatif draws only to a terminal).
pub(crate) struct Progress(indicatif::ProgressBar);

impl Progress {
    fn new(total: u64) -> Self {
        let bar = indicatif::ProgressBar::with_draw_target(Some(total), indicatif::ProgressDrawTarget::stderr());
        if let Ok(style) = indicatif::ProgressStyle::with_template("{prefix:>10} [{bar:40}] {pos}/{len} {msg}") {
            bar.set_style(style.progress_chars("=> "));
        }
        Self(bar)
    }

    /// Counts one step of `family`, naming it.
    pub(crate) fn step(&self, family: &str, what: &str) {
        self.0.set_prefix(family.to_string());
        self.0.set_message(what.to_string());
        self.0.inc(1);
    }
}

/// The context every family measures on: the CLI's environment, validation off (it would
/// distort the times).
fn context(args: &ChartArgs) -> Result<Context> {
    let mut options = crate::settings::context_options()?;
    options.validation = ashlar::gpu::Validation::Off;
    if let Some(d) = &args.device {
        options.device = Some(d.clone());
    }
    Ok(Context::new(&options)?)
}

/// Runs the families `args` names and writes their files and the index.
pub fn run(args: &ChartArgs) -> Result<()> {
    let names: Vec<&str> = match args.families.is_empty() {
        true => FAMILIES.to_vec(),
        false => args.families.iter().map(String::as_str).collect(),
    };
    if let Some(bad) = names.iter().find(|n| !FAMILIES.contains(n)) {
        return Err(Error::Usage(format!("unknown chart family `{bad}`; expected one of {}", FAMILIES.join(", "))));
    }
    std::fs::create_dir_all(&args.out_dir).map_err(|source| Error::Io { path: args.out_dir.clone(), source })?;
    plot::load_font()?;
    let ctx = context(args)?;
    let sweeps = timing::sweeps(args.quick);
    let progress = Progress::new(names.iter().map(|n| steps(n, &ctx, args.quick) * sweeps_of(n, sweeps) as u64).sum());
    let mut done = Vec::new();
    for name in &names {
        let runs = (0..sweeps_of(name, sweeps)).map(|_| run_family(name, &ctx, args, &progress)).collect::<Result<Vec<_>>>()?;
        let mut family = timing::merge(runs)?;
        family.conclusions = summary::conclusions(&family);
        write_family(&args.out_dir, &family)?;
        done.push(family);
    }
    progress.0.finish_and_clear();
    summary::write_index(&args.out_dir)?;
    for f in &done {
        eprintln!("wrote {}/{}.{{svg,png,json}} ({} points)", args.out_dir.display(), f.name, f.points.len());
    }
    Ok(())
}

/// Whole sweeps a family runs: `cubemaps` sweeps its mirror series and interleaves its glossy
/// rounds itself, so its glossy series' references are made once.
fn sweeps_of(name: &str, sweeps: usize) -> usize {
    if name == "cubemaps" { 1 } else { sweeps }
}

/// One sweep of family `name`.
fn run_family(name: &str, ctx: &Context, args: &ChartArgs, progress: &Progress) -> Result<Family> {
    Ok(match name {
        "filters" => filters::run(ctx, args.quick, progress)?,
        "mips" => mips::run(ctx, args.quick, progress)?,
        "msaa" => msaa::run(ctx, args.quick, progress)?,
        "cubemaps" => cubemaps::run(ctx, args.quick, progress)?,
        "tangents" => tangents::run(ctx, args.quick, progress)?,
        "bump" => bump::run(ctx, args.quick, progress)?,
        "noise" => noise::run(ctx, args.quick, progress)?,
        "solid" => solid::run(ctx, args.quick, progress)?,
        "terrain" => terrain::run(ctx, args.quick, progress)?,
        "bake" => bake::run(ctx, args.quick, progress)?,
        _ => compilers::run(args, args.quick, progress)?,
    })
}

/// Steps a family takes, for the progress bar.
fn steps(name: &str, ctx: &Context, quick: bool) -> u64 {
    match name {
        "filters" => filters::steps(quick),
        "mips" => mips::steps(quick),
        "msaa" => msaa::steps(ctx),
        "cubemaps" => cubemaps::steps(quick),
        "tangents" => tangents::steps(quick),
        "bump" => bump::steps(quick),
        "noise" => noise::steps(quick),
        "solid" => solid::steps(quick),
        "terrain" => terrain::steps(quick),
        "bake" => bake::steps(quick),
        _ => compilers::steps(),
    }
}

fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    ashlar::asset::write_atomic(path, bytes).map_err(|source| Error::Io { path: path.to_path_buf(), source })
}

fn write_family(dir: &Path, f: &Family) -> Result<()> {
    let json = serde_json::to_string_pretty(f).map_err(|e| Error::Usage(format!("chart JSON: {e}")))?;
    write(&dir.join(format!("{}.json", f.name)), json.as_bytes())?;
    let (svg, png) = match f.name.as_str() {
        "tangents" => (loglog::svg(f)?, loglog::png(f)?),
        "noise" => (noise_plot::svg(f)?, noise_plot::png(f)?),
        "terrain" => (terrain::svg(f)?, terrain::png(f)?),
        "bump" => (plot::svg_with(f, Some(bump::SECOND))?, plot::png_with(f, Some(bump::SECOND))?),
        "bake" => (bake::svg(f)?, bake::png(f)?),
        _ => (plot::svg(f)?, plot::png(f)?),
    };
    write(&dir.join(format!("{}.svg", f.name)), svg.as_bytes())?;
    write(&dir.join(format!("{}.png", f.name)), &png)
}

/// The points not dominated by another (faster and no worse, or no slower and better).
pub fn pareto(points: &[Point]) -> Vec<usize> {
    let mut front: Vec<usize> = (0..points.len())
        .filter(|&i| {
            let p = &points[i];
            !points.iter().any(|q| (q.ratio <= p.ratio && q.flip < p.flip) || (q.ratio < p.ratio && q.flip <= p.flip))
        })
        .collect();
    front.sort_by(|&a, &b| points[a].ratio.total_cmp(&points[b].ratio));
    front
}
