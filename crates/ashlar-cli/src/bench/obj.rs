//! `ashlar bench obj`: OBJ load-to-mesh time and peak memory, ashlar's loader against plain
//! `tobj::load_obj` with `GPU_LOAD_OPTIONS`, on one generated file, in the same run; and
//! obj2json throughput. Each load runs in a fresh process so its peak RSS is its own.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use super::{median, ms, ratio, scratch};
use ashlar::asset::obj::{self, ObjOptions};
use ashlar::model::Mesh;
use crate::{Error, Result};

#[derive(clap::Args, Debug, Clone)]
pub struct ObjBenchArgs {
    /// Quads per side of the generated grid (1000: 2M triangles, about 165 MB)
    #[arg(long, default_value_t = 1000)]
    pub grid: u32,
    /// Runs per loader (the median is reported)
    #[arg(long, default_value_t = 3)]
    pub runs: usize,
}

#[derive(clap::Args, Debug, Clone)]
pub struct ObjOneArgs {
    /// `ashlar`, `tobj` or `obj2json`
    pub loader: String,
    pub file: PathBuf,
}

/// A `grid`×`grid` quad grid over a gentle height field, with v, vt and vn per corner.
fn generate(path: &Path, grid: u32) -> Result<u64> {
    let io = |source| Error::Io { path: path.to_path_buf(), source };
    let mut f = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(path).map_err(io)?);
    let n = grid + 1;
    let h = |x: f32, z: f32| 0.05 * (x * 9.0).sin() * (z * 7.0).cos();
    for j in 0..n {
        for i in 0..n {
            let (x, z) = (i as f32 / grid as f32, j as f32 / grid as f32);
            writeln!(f, "v {x:.6} {:.6} {z:.6}", h(x, z)).map_err(io)?;
        }
    }
    for j in 0..n {
        for i in 0..n {
            writeln!(f, "vt {:.6} {:.6}", i as f32 / grid as f32, j as f32 / grid as f32).map_err(io)?;
        }
    }
    for j in 0..n {
        for i in 0..n {
            let (x, z) = (i as f32 / grid as f32, j as f32 / grid as f32);
            let e = 1e-3;
            let (dx, dz) = ((h(x + e, z) - h(x - e, z)) / (2.0 * e), (h(x, z + e) - h(x, z - e)) / (2.0 * e));
            let len = (dx * dx + 1.0 + dz * dz).sqrt();
            writeln!(f, "vn {:.6} {:.6} {:.6}", -dx / len, 1.0 / len, -dz / len).map_err(io)?;
        }
    }
    for j in 0..grid {
        for i in 0..grid {
            let a = j * n + i + 1;
            let (b, c, d) = (a + 1, a + n + 1, a + n);
            writeln!(f, "f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c} {d}/{d}/{d}").map_err(io)?;
        }
    }
    f.flush().map_err(io)?;
    drop(f);
    Ok(std::fs::metadata(path).map_err(io)?.len())
}

/// Peak resident memory of this process, from /proc (Linux).
fn peak_rss_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| l.split_whitespace().nth(1)?.parse().ok()))
        .unwrap_or(0)
}

/// Child side: one load, then one line `seconds peak_kb pass_s tobj_s triangles`.
pub fn run_one(args: &ObjOneArgs) -> Result<()> {
    let t = Instant::now();
    let (pass, tobj_s, triangles) = match args.loader.as_str() {
        "tobj" => {
            let (models, _) = tobj::load_obj(&args.file, &tobj::GPU_LOAD_OPTIONS)
                .map_err(|e| Error::Usage(format!("tobj: {e}")))?;
            (0.0, 0.0, models.iter().map(|m| m.mesh.indices.len() / 3).sum())
        }
        "ashlar" | "obj2json" => {
            let model = obj::load(&args.file, &ObjOptions::default())?;
            let stats = model.stats;
            let tris = if args.loader == "obj2json" {
                std::hint::black_box(ashlar_tools::obj2json::convert(&model, false, false)).len()
            } else {
                Mesh::from_obj_owned(model).triangle_count()
            };
            (stats.pass.as_secs_f64(), stats.parse.as_secs_f64(), tris)
        }
        other => return Err(Error::Usage(format!("unknown loader `{other}`"))),
    };
    println!("{} {} {pass} {tobj_s} {triangles}", t.elapsed().as_secs_f64(), peak_rss_kb());
    Ok(())
}

struct Sample {
    time: Duration,
    peak_kb: u64,
    pass: Duration,
    parse: Duration,
}

fn measure(exe: &Path, loader: &str, file: &Path) -> Result<Sample> {
    let out = Command::new(exe)
        .args(["bench", "obj-one", loader])
        .arg(file)
        .output()
        .map_err(|source| Error::Io { path: exe.to_path_buf(), source })?;
    if !out.status.success() {
        return Err(Error::Usage(format!("{loader} run failed: {}", String::from_utf8_lossy(&out.stderr))));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let f: Vec<f64> = text.split_whitespace().filter_map(|w| w.parse().ok()).collect();
    if f.len() < 4 {
        return Err(Error::Usage(format!("{loader}: unreadable child output `{text}`")));
    }
    Ok(Sample {
        time: Duration::from_secs_f64(f[0]),
        peak_kb: f[1] as u64,
        pass: Duration::from_secs_f64(f[2]),
        parse: Duration::from_secs_f64(f[3]),
    })
}

pub fn run(args: &ObjBenchArgs) -> Result<()> {
    let exe = std::env::current_exe().map_err(|source| Error::Io { path: "ashlar".into(), source })?;
    let dir = scratch()?;
    let file = dir.join("grid.obj");
    let bytes = generate(&file, args.grid)?;
    let runs = args.runs.max(1);
    println!(
        "ashlar bench obj: {g}x{g}-quad grid with v/vt/vn ({} triangles, {:.1} MB), {runs} runs each (medians)",
        2 * args.grid as u64 * args.grid as u64,
        bytes as f64 / 1e6,
        g = args.grid
    );
    let mut results = Vec::new();
    for loader in ["tobj", "ashlar", "obj2json"] {
        let samples: Vec<Sample> = (0..runs).map(|_| measure(&exe, loader, &file)).collect::<Result<_>>()?;
        let pick = |f: fn(&Sample) -> Duration| median(samples.iter().map(f).collect());
        let peak = {
            let mut p: Vec<u64> = samples.iter().map(|s| s.peak_kb).collect();
            p.sort();
            p[p.len() / 2]
        };
        results.push((loader, pick(|s| s.time), peak, pick(|s| s.pass), pick(|s| s.parse)));
    }
    let (_, base_t, base_m, _, _) = results[0];
    println!("\n   {:<44} {:>9} {:>7} {:>10} {:>7}", "", "time", "ratio", "peak RSS", "ratio");
    let label = |l: &str| match l {
        "tobj" => "baseline: tobj::load_obj, GPU_LOAD_OPTIONS",
        "ashlar" => "ashlar: obj::load + Mesh::from_obj_owned",
        _ => "obj2json: load + convert to JSON text",
    };
    for (loader, t, m, _, _) in &results {
        println!(
            "   {:<44} {:>7.0} ms {:>6.2}x {:>7.0} MB {:>6.2}x",
            label(loader),
            ms(*t),
            ratio(*t, base_t),
            *m as f64 / 1024.0,
            *m as f64 / base_m.max(1) as f64
        );
    }
    let (_, t, _, pass, parse) = results[1];
    println!(
        "\n   ashlar's split: statement pass {:.0} ms on its own thread, overlapped with tobj; both done at {:.0} ms;\n   \
         then attributes, triangulation and normals {:.0} ms (total {:.0} ms)",
        ms(pass),
        ms(parse),
        ms(t.saturating_sub(parse)),
        ms(t)
    );
    let json_t = results[2].1;
    println!("   obj2json throughput: {:.1} MB/s of input", bytes as f64 / 1e6 / json_t.as_secs_f64());
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}
