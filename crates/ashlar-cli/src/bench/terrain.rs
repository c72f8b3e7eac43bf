//! `ashlar bench terrain`: building a terrain's mesh from a 4096² height field, the full grid
//! (`Terrain::grid(4096, 4096)`, one vertex per texel) against auto LOD (`LodTree::new` and one
//! `select` for the camera of `examples/terrain.toml` on a 640×360 target), build time and peak
//! memory as ratios to the full grid, in the same run.
//!
//! Each build runs in a fresh child process (`ashlar bench terrain-one`, as `bench obj` does),
//! which makes the field (the chart's DEM-like generator), reads its resident high-water mark
//! (`VmHWM` in /proc/self/status), builds, and reads it again: the peak of the whole process,
//! and the peak above the field, which is the build's own (the field itself is the same for
//! both). A third child that only makes the field gives the common floor.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use glam::{Mat4, Vec3};

use super::{median, ms, ratio};
use ashlar::model::terrain::{Resolution, Terrain, TerrainNormals};
use ashlar::model::terrain_lod::{LodCamera, LodTree};
use ashlar::model::Camera;
use crate::{Error, Result};

/// Options of `ashlar bench terrain`.
#[derive(clap::Args, Debug, Clone)]
pub struct TerrainBenchArgs {
    /// Texels a side of the height field
    #[arg(long, default_value_t = 4096)]
    pub size: u32,
    /// Runs per build, each in a fresh process (the median is reported)
    #[arg(long, default_value_t = 1)]
    pub runs: usize,
    /// The LOD selection's largest projected error, pixels
    #[arg(long, default_value_t = 1.0)]
    pub pixel_error: f32,
}

/// The child's arguments.
#[derive(clap::Args, Debug, Clone)]
pub struct TerrainOneArgs {
    /// `field`, `grid` or `lod`
    pub what: String,
    /// Texels a side
    #[arg(long)]
    pub size: u32,
    /// LOD's pixel error
    #[arg(long, default_value_t = 1.0)]
    pub pixel_error: f32,
}

/// The viewport the LOD is selected for.
const VIEWPORT: [u32; 2] = [640, 360];

/// Peak resident memory of this process, kB, from /proc (Linux; 0 elsewhere).
fn peak_rss_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| l.split_whitespace().nth(1)?.parse().ok()))
        .unwrap_or(0)
}

fn terrain(size: u32, pixel_error: f32) -> Terrain {
    Terrain {
        source: format!("DEM-like {size}²"),
        field: crate::chart::dem_field(size),
        size: [100.0, 100.0],
        height_scale: 20.0,
        resolution: Resolution::Auto,
        normals: TerrainNormals::Central,
        pixel_error,
        skirts: true,
        tessellated: false,
    }
}

/// Child side: one build, then one line `build_s tree_s select_s hwm_field_kb hwm_kb triangles`.
pub fn run_one(args: &TerrainOneArgs) -> Result<()> {
    if args.size < 2 {
        return Err(Error::Usage(format!("`--size` must be at least 2, got {}", args.size)));
    }
    let t = terrain(args.size, args.pixel_error);
    let floor = peak_rss_kb();
    let start = Instant::now();
    let (tree_s, select_s, triangles) = match args.what.as_str() {
        "field" => (0.0, 0.0, 0),
        "grid" => {
            let mesh = std::hint::black_box(t.grid(args.size, args.size));
            (0.0, 0.0, mesh.indices.len() / 3)
        }
        "lod" => {
            let tree = LodTree::new(&t);
            let tree_s = start.elapsed().as_secs_f64();
            let camera = Camera::looking_at(Vec3::new(-30.0, 26.0, 62.0), Vec3::new(4.0, 0.0, 0.0), Vec3::Y, 45.0, None);
            let s = Instant::now();
            let (mesh, stats) = tree.select(&t, Mat4::IDENTITY, &LodCamera::new(&camera, VIEWPORT), args.pixel_error);
            std::hint::black_box(&mesh);
            (tree_s, s.elapsed().as_secs_f64(), stats.triangles)
        }
        other => return Err(Error::Usage(format!("unknown build `{other}`; expected field, grid or lod"))),
    };
    let build_s = start.elapsed().as_secs_f64();
    println!("{build_s} {tree_s} {select_s} {floor} {} {triangles}", peak_rss_kb());
    Ok(())
}

struct Sample {
    time: Duration,
    tree: Duration,
    select: Duration,
    floor_kb: u64,
    peak_kb: u64,
    triangles: u64,
}

fn measure(exe: &Path, what: &str, args: &TerrainBenchArgs) -> Result<Sample> {
    let out = Command::new(exe)
        .args(["bench", "terrain-one", what, "--size", &args.size.to_string(), "--pixel-error", &args.pixel_error.to_string()])
        .output()
        .map_err(|source| Error::Io { path: exe.to_path_buf(), source })?;
    if !out.status.success() {
        return Err(Error::Usage(format!("terrain {what} run failed: {}", String::from_utf8_lossy(&out.stderr))));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let f: Vec<f64> = text.split_whitespace().filter_map(|w| w.parse().ok()).collect();
    if f.len() < 6 {
        return Err(Error::Usage(format!("terrain {what}: unreadable child output `{text}`")));
    }
    let d = Duration::from_secs_f64;
    Ok(Sample { time: d(f[0]), tree: d(f[1]), select: d(f[2]), floor_kb: f[3] as u64, peak_kb: f[4] as u64, triangles: f[5] as u64 })
}

fn mid(mut v: Vec<u64>) -> u64 {
    v.sort();
    v[v.len() / 2]
}

/// Runs the benchmark and prints its table.
pub fn run(args: &TerrainBenchArgs) -> Result<()> {
    if args.size < 2 {
        return Err(Error::Usage(format!("`--size` must be at least 2, got {}", args.size)));
    }
    if !(args.pixel_error.is_finite() && args.pixel_error > 0.0) {
        return Err(Error::Usage(format!("`--pixel-error` must be a finite number above 0, got {}", args.pixel_error)));
    }
    let exe = std::env::current_exe().map_err(|source| Error::Io { path: "ashlar".into(), source })?;
    let runs = args.runs.max(1);
    let n = args.size;
    println!(
        "ashlar bench terrain: {n}x{n} DEM-like height field over 100 x 100 units, full grid against auto LOD at {} px \
         for examples/terrain.toml's camera on {}x{}; {runs} run(s) each in a fresh process (medians)",
        args.pixel_error, VIEWPORT[0], VIEWPORT[1]
    );
    let mut rows = Vec::new();
    for what in ["field", "grid", "lod"] {
        let s: Vec<Sample> = (0..runs).map(|_| measure(&exe, what, args)).collect::<Result<_>>()?;
        let pick = |f: fn(&Sample) -> Duration| median(s.iter().map(f).collect());
        let (peak, floor) = (mid(s.iter().map(|x| x.peak_kb).collect()), mid(s.iter().map(|x| x.floor_kb).collect()));
        rows.push((what, pick(|x| x.time), pick(|x| x.tree), pick(|x| x.select), peak, peak.saturating_sub(floor), s[0].triangles));
    }
    let (_, grid_t, _, _, grid_peak, grid_own, grid_tris) = rows[1];
    let mb = |kb: u64| kb as f64 / 1024.0;
    let field = rows[0].4;
    println!("   height field alone (the floor of both): {:.0} MB peak RSS", mb(field));
    println!("\n   {:<46} {:>10} {:>7} {:>10} {:>7} {:>12} {:>7} {:>11}", "", "build", "ratio", "peak RSS", "ratio", "above field", "ratio", "triangles");
    for &(what, t, _, _, peak, own, tris) in &rows[1..] {
        let label = match what {
            "grid" => format!("baseline: full grid, Terrain::grid({n}, {n})"),
            _ => format!("auto LOD: LodTree::new + select ({} px)", args.pixel_error),
        };
        println!(
            "   {label:<46} {:>7.0} ms {:>6.3}x {:>7.0} MB {:>6.3}x {:>9.0} MB {:>6.3}x {tris:>11}",
            ms(t),
            ratio(t, grid_t),
            mb(peak),
            peak as f64 / grid_peak.max(1) as f64,
            mb(own),
            own as f64 / grid_own.max(1) as f64,
        );
    }
    let (_, _, tree, select, _, _, tris) = rows[2];
    println!(
        "\n   LOD's split: LodTree::new {:.0} ms (once per terrain), select {:.1} ms (per view); {tris} triangles drawn of {grid_tris} ({:.2}%)",
        ms(tree),
        ms(select),
        100.0 * tris as f64 / grid_tris.max(1) as f64
    );
    Ok(())
}
