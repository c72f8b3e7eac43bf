//! `ashlar bench`: speed figures, always as ratios against a baseline measured in the same run
//! (these machines are shared and noisy).
//! - `render`: render wall time (cold/warm caches), its split, and draw rate.
//! - `diff`: `ashlar diff` per metric against ImageMagick's `compare`.
//! - `texture`: mip chains (blit vs CPU) and upload throughput against memcpy.
//! - `batch`: N scenes in one process against N processes.
//! - `obj`: OBJ load-to-mesh time and peak memory against plain tobj, and obj2json throughput.
//! - `cubemap`: equirectangular → cube conversion (GPU vs CPU) and cube mip chains (blit vs CPU).
//! - `tangents`: MikkTSpace tangent frames against the seed's formula on a 2M-triangle grid.
//! - `noise`: fractal value noise samples a second on the CPU (one thread, all) and the GPU,
//!   against loops that only write the buffer.
//! - `terrain`: a 4096² height field's mesh, full grid against auto LOD, build time and peak
//!   memory as ratios.
//! - `bake`: the normal-mapping demo on the dense torus: rays a second and BVH build on one
//!   thread against all cores, and simplifying the 4M-triangle mesh against loading it.

pub mod bake;
pub mod batch;
pub mod cubemap;
pub mod diff;
pub mod noise;
pub mod obj;
pub mod render;
pub mod tangents;
pub mod terrain;
pub mod texture;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;
use std::time::Duration;

use crate::{Error, Result};

/// The arguments of `ashlar bench`.
#[derive(clap::Args, Debug, Clone)]
pub struct BenchArgs {
    /// Which benchmark; `None` runs `render` with its defaults.
    #[command(subcommand)]
    pub what: Option<BenchCommand>,
}

#[derive(clap::Subcommand, Debug, Clone)]
pub enum BenchCommand {
    /// Render time of the built-in cube (the default)
    Render(render::RenderBenchArgs),
    /// OBJ loading on a generated 2M-triangle grid, against tobj
    Obj(obj::ObjBenchArgs),
    /// `ashlar diff` per metric on 4096² images, against ImageMagick's compare
    Diff(diff::DiffBenchArgs),
    /// Mip chains for a 4096² texture, blit against CPU, and upload throughput
    Texture(texture::TextureBenchArgs),
    /// 20 scenes in one `render --out-dir` process, against 20 processes
    Batch(batch::BatchBenchArgs),
    /// Equirectangular to 6x512² cube, GPU against CPU, and cube mip chains, blit against CPU
    Cubemap(cubemap::CubemapBenchArgs),
    /// Tangent frames on a generated 2M-triangle grid, MikkTSpace against the seed's formula
    Tangents(tangents::TangentsBenchArgs),
    /// Fractal value noise over a grid, CPU (one thread, all) and GPU, against buffer-filling loops
    Noise(noise::NoiseBenchArgs),
    /// A 4096² height field's mesh, full grid against auto LOD: build time and peak memory
    Terrain(terrain::TerrainBenchArgs),
    /// Baking the 4M-triangle torus onto 500: rays/s and BVH on one thread against all, simplify against load
    Bake(bake::BakeBenchArgs),
    /// One measured load in a fresh process (used by `bench obj`)
    #[command(hide = true)]
    ObjOne(obj::ObjOneArgs),
    /// One measured terrain build in a fresh process (used by `bench terrain`)
    #[command(hide = true)]
    TerrainOne(terrain::TerrainOneArgs),
}

/// Runs the chosen benchmark and prints its figures.
pub fn run(args: &BenchArgs) -> Result<()> {
    match &args.what {
        None => render::run(&render::RenderBenchArgs::default()),
        Some(BenchCommand::Render(a)) => render::run(a),
        Some(BenchCommand::Obj(a)) => obj::run(a),
        Some(BenchCommand::ObjOne(a)) => obj::run_one(a),
        Some(BenchCommand::Texture(a)) => texture::run(a),
        Some(BenchCommand::Diff(a)) => diff::run(a),
        Some(BenchCommand::Batch(a)) => batch::run(a),
        Some(BenchCommand::Cubemap(a)) => cubemap::run(a),
        Some(BenchCommand::Tangents(a)) => tangents::run(a),
        Some(BenchCommand::Noise(a)) => noise::run(a),
        Some(BenchCommand::Terrain(a)) => terrain::run(a),
        Some(BenchCommand::TerrainOne(a)) => terrain::run_one(a),
        Some(BenchCommand::Bake(a)) => bake::run(a),
    }
}

pub(crate) fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

pub(crate) fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

pub(crate) fn ratio(a: Duration, b: Duration) -> f64 {
    a.as_secs_f64() / b.as_secs_f64().max(1e-9)
}

pub(crate) fn scratch() -> Result<PathBuf> {
    let dir = std::env::temp_dir().join(format!("ashlar-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|source| Error::Io { path: dir.clone(), source })?;
    Ok(dir)
}

/// Runs the `ashlar` binary with `args`, timing it from spawn to exit.
/// `cache` is ashlar's pipeline-cache folder, `mesa` Mesa's own shader-cache folder.
pub(crate) fn time_process(exe: &Path, args: &[&str], cache: &Path, mesa: &Path) -> Result<Duration> {
    let t = Instant::now();
    let status = Command::new(exe)
        .args(args)
        .env("ASHLAR_CACHE_DIR", cache)
        // Mesa keeps its own shader cache; it is pointed at a known folder so "cold" is cold.
        .env("MESA_SHADER_CACHE_DIR", mesa)
        .env_remove("ASHLAR_VALIDATION")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .map_err(|source| Error::Io { path: exe.to_path_buf(), source })?;
    let elapsed = t.elapsed();
    if !status.success() {
        return Err(Error::Usage(format!("`ashlar {}` failed with {status}", args.join(" "))));
    }
    Ok(elapsed)
}
