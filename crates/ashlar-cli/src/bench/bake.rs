//! `ashlar bench bake`: the normal-mapping demo's pipeline on the dense torus, as ratios against
//! baselines measured in the same run:
//! - mesh steps, against loading the 4M-triangle OBJ the way `ashlar simplify` does
//!   (`obj::load` + `Mesh::from_obj_file_vertices`): loading it the way `ashlar bake-normals`
//!   and the renderer do (`load_mesh`), and simplifying it to 500 triangles (meshoptimizer,
//!   normals recomputed, as `ashlar simplify --normals recompute`);
//! - bakes of the dense mesh onto the simplified one (`bake::bake`), against the same bake on
//!   one thread (a one-thread rayon pool): the same bake on rayon's global pool (all cores),
//!   as rays a second over the cast and as the BVH's build time (obvhs builds with rayon too).
//!
//! The torus (`DenseTorus::with_triangles`) is written as OBJ text to a scratch folder (under
//! the system's temporary folder or `--work-dir`), which is removed at the end, failure or not.
//! Bakes run interleaved (one thread, all, one, all, ...) so a slow spell of a shared machine
//! falls on both alike; the medians are reported.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::{median, ms, ratio};
use ashlar::asset::obj::{self, ObjOptions};
use ashlar_tools::bake::{bake, BakeOptions, Baked, MAX_SAMPLES, MAX_SIZE};
use ashlar_tools::dense_torus::DenseTorus;
use ashlar_tools::obj_write::{obj_text, ObjWrite};
use ashlar_tools::simplify::{simplify, NormalsOut, SimplifyOptions, Target};
use ashlar::model::{load_mesh, Mesh};
use crate::{Error, Result};

/// The most triangles `--triangles` accepts (a 50M-triangle OBJ is some 4 GB of text).
const MAX_TRIANGLES: usize = 50_000_000;

/// Options of `ashlar bench bake`.
#[derive(clap::Args, Debug, Clone)]
pub struct BakeBenchArgs {
    /// Triangles of the dense torus (HIGH), about
    #[arg(long, default_value_t = 4_000_000)]
    pub triangles: usize,
    /// The triangle budget of the simplified mesh (LOW)
    #[arg(long, default_value_t = 500)]
    pub low: usize,
    /// The normal map's side in texels
    #[arg(long, default_value_t = 1024)]
    pub size: u32,
    /// Samples per texel
    #[arg(long, default_value_t = 1)]
    pub samples: u32,
    /// Bakes at each thread count (the median is reported)
    #[arg(long, default_value_t = 3)]
    pub repeats: usize,
    /// Loads and simplifications of the dense mesh (the median is reported)
    #[arg(long, default_value_t = 1)]
    pub runs: usize,
    /// Folder for the scratch OBJ files (default: the system's temporary folder); a folder of
    /// the bench's own is made in it and removed at the end
    #[arg(long, value_name = "DIR")]
    pub work_dir: Option<PathBuf>,
}

/// The scratch folder, removed when dropped (on success and on every error path).
struct Scratch(PathBuf);

impl Scratch {
    fn new(parent: &Path) -> Result<Self> {
        let dir = parent.join(format!("ashlar-bench-bake-{}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(|source| Error::Io { path: dir.clone(), source })?;
        Ok(Self(dir))
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `v` with four significant digits.
fn significant(v: f64) -> String {
    let digits = if v > 0.0 { (3 - v.log10().floor() as i32).clamp(0, 9) as usize } else { 2 };
    format!("{v:.digits$}")
}

fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|source| Error::Io { path: path.to_path_buf(), source })
}

fn check(args: &BakeBenchArgs) -> Result<()> {
    if !(100..=MAX_TRIANGLES).contains(&args.triangles) {
        return Err(Error::Usage(format!("--triangles must be 100..={MAX_TRIANGLES}, got {}", args.triangles)));
    }
    if args.low < 2 || args.low >= args.triangles {
        return Err(Error::Usage(format!("--low must be at least 2 and below --triangles ({}), got {}", args.triangles, args.low)));
    }
    if args.size == 0 || args.size > MAX_SIZE {
        return Err(Error::Usage(format!("--size must be 1..={MAX_SIZE}, got {}", args.size)));
    }
    if args.samples == 0 || args.samples > MAX_SAMPLES {
        return Err(Error::Usage(format!("--samples must be 1..={MAX_SAMPLES}, got {}", args.samples)));
    }
    if let Some(d) = &args.work_dir {
        if !d.is_dir() {
            return Err(Error::Usage(format!("--work-dir {}: not a folder", d.display())));
        }
    }
    Ok(())
}

/// CPU time (user and system, all threads) this process has used, from /proc (Linux; `None`
/// elsewhere). The kernel reports it in USER_HZ ticks, 100 a second.
fn cpu_time() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The fields after the command name, which is in parentheses and may hold spaces: the
    // third field (state) first, so utime (the 14th) and stime (the 15th) are 11th and 12th.
    let mut f = stat.get(stat.rfind(')')? + 1..)?.split_whitespace().skip(11);
    let (user, system): (f64, f64) = (f.next()?.parse().ok()?, f.next()?.parse().ok()?);
    Some((user + system) / 100.0)
}

fn n_threads(n: usize) -> String {
    if n == 1 { "1 thread".into() } else { format!("{n} threads") }
}

/// One load as `ashlar simplify` does it: the file's own vertices, the model dropped.
fn load_as_simplify(path: &Path) -> Result<Mesh> {
    let model = obj::load(path, &ObjOptions::default())?;
    let mesh = Mesh::from_obj_file_vertices(&model);
    drop(model);
    Ok(mesh)
}

/// Runs the benchmark and prints its tables.
pub fn run(args: &BakeBenchArgs) -> Result<()> {
    check(args)?;
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get());
    let pool_threads = rayon::current_num_threads();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| Error::Io { path: "rayon thread pool".into(), source: std::io::Error::other(e) })?;
    let (runs, repeats) = (args.runs.max(1), args.repeats.max(1));
    let torus = DenseTorus::with_triangles(args.triangles);
    println!(
        "ashlar bench bake: dense torus of {} triangles ({} x {} cells) simplified to {}, baked {s}x{s} at {} sample(s) a texel; \
         {threads} CPU threads (available_parallelism), rayon's global pool {pool_threads}; {runs} load and simplify run(s), \
         {repeats} bakes at each thread count, interleaved (medians)",
        torus.triangle_count(),
        torus.major_segments,
        torus.minor_segments,
        args.low,
        args.samples,
        s = args.size,
    );

    let parent = args.work_dir.clone().unwrap_or_else(std::env::temp_dir);
    let scratch = Scratch::new(&parent)?;
    let high_path = scratch.0.join("torus.obj");
    let t = Instant::now();
    let made = torus.mesh();
    let make_t = t.elapsed();
    let t = Instant::now();
    let text = obj_text(&made, &ObjWrite { texcoords: true, normals: true, weld_positions: true, ..Default::default() });
    drop(made);
    write(&high_path, &text)?;
    let (write_t, bytes) = (t.elapsed(), text.len());
    drop(text);
    println!(
        "   setup, not compared: made the mesh in {:.2} s; wrote {:.1} MB of OBJ (v welded, vt, vn) in {:.2} s, removed at the end",
        make_t.as_secs_f64(),
        bytes as f64 / 1e6,
        write_t.as_secs_f64()
    );

    // Mesh steps, interleaved per run.
    let options = SimplifyOptions { target: Some(Target::Triangles(args.low)), normals: NormalsOut::Recompute, ..Default::default() };
    let (mut load_s, mut load_r, mut simp) = (Vec::new(), Vec::new(), Vec::new());
    let (mut high, mut simplified): (Option<Mesh>, _) = (None, None);
    for _ in 0..runs {
        let t = Instant::now();
        let file_mesh = load_as_simplify(&high_path)?;
        load_s.push(t.elapsed());
        if file_mesh.triangle_count() == 0 {
            return Err(Error::Usage(format!("{}: the OBJ has no faces", high_path.display())));
        }
        let t = Instant::now();
        let s = simplify(&file_mesh, &options).map_err(|e| Error::Usage(format!("simplify: {e}")))?;
        simp.push(t.elapsed());
        drop(file_mesh);
        simplified = Some(s);
        // Dropped before the next load, so two dense meshes are never held at once.
        drop(high.take());
        let t = Instant::now();
        let h = load_mesh(&high_path, &ObjOptions::default())?;
        load_r.push(t.elapsed());
        high = Some(h);
    }
    let (high, s) = (high.expect("runs >= 1"), simplified.expect("runs >= 1"));
    // LOW as `ashlar simplify` writes it and `ashlar bake-normals` loads it.
    let low_path = scratch.0.join("low.obj");
    let low_text = obj_text(&s.mesh, &ObjWrite { texcoords: true, normals: s.mesh.normals_from_file, weld_positions: true, ..Default::default() });
    write(&low_path, &low_text)?;
    let low = load_mesh(&low_path, &ObjOptions::default())?;
    let (load_s, load_r, simp) = (median(load_s), median(load_r), median(simp));

    println!("\n   {:<66} {:>12} {:>8}", "mesh steps, against the load ashlar simplify does", "time", "ratio");
    let mesh_rows = [
        ("baseline: load, obj::load + Mesh::from_obj_file_vertices (simplify)", load_s),
        ("load, load_mesh (bake-normals and the renderer)", load_r),
        ("simplify, meshoptimizer, normals recomputed", simp),
    ];
    for (label, t) in mesh_rows {
        println!("   {label:<66} {:>9} ms {:>7.3}x", significant(ms(t)), ratio(t, load_s));
    }
    println!(
        "   simplified: {} triangles to {} (budget {}), error {:.3e} relative to the extent",
        s.input_triangles,
        low.triangle_count(),
        args.low,
        s.relative_error
    );

    // Bakes, interleaved: one thread, all threads, one, all, ...
    let bake_options = BakeOptions { size: args.size, samples: args.samples, ..Default::default() };
    let run_bake = |all: bool| -> Result<Baked> {
        let go = || bake(&high, &low, &bake_options, &|_rows| {}).map_err(|e| Error::Usage(format!("bake: {e}")));
        if all {
            go()
        } else {
            one.install(go)
        }
    };
    let mut samples: [Vec<Baked>; 2] = Default::default();
    // CPU time and wall time of each thread count's bakes, summed.
    let mut busy = [(Some(0.0), 0.0); 2];
    for _ in 0..repeats {
        for (k, all) in [false, true].into_iter().enumerate() {
            let (cpu, t) = (cpu_time(), Instant::now());
            let mut b = run_bake(all)?;
            let wall = t.elapsed().as_secs_f64();
            busy[k] = (busy[k].0.zip(cpu_time().zip(cpu)).map(|(sum, (after, before))| sum + after - before), busy[k].1 + wall);
            // The map itself is not needed; only its counts and times.
            b.drop_map();
            samples[k].push(b);
        }
    }
    let rays = samples[0][0].rays;
    if samples.iter().flatten().any(|b| b.rays != rays) {
        return Err(Error::Usage("bake: the thread counts cast different numbers of rays".into()));
    }
    let pick = |k: usize, f: fn(&Baked) -> Duration| median(samples[k].iter().map(f).collect());
    let rows: Vec<(String, usize, Duration, Duration)> = [(0, 1), (1, pool_threads)]
        .into_iter()
        .map(|(k, n)| {
            let label = if k == 0 { "baseline: bake, one thread".to_string() } else { "bake, all threads (rayon's global pool)".to_string() };
            (label, n, pick(k, |b| b.times.bvh), pick(k, |b| b.times.cast))
        })
        .collect();
    let rate = |cast: Duration| rays as f64 / cast.as_secs_f64().max(1e-9) / 1e6;
    let (base_bvh, base_cast) = (rows[0].2, rows[0].3);
    println!(
        "\n   {:<40} {:>7} {:>12} {:>8} {:>12} {:>10} {:>8}",
        "bakes, against one thread", "threads", "BVH build", "ratio", "cast", "M rays/s", "ratio"
    );
    for (label, n, bvh, cast) in &rows {
        // The BVH's ratio is of times (below 1: faster); the rate's is of rates (above 1: faster).
        println!(
            "   {label:<40} {n:>7} {:>9} ms {:>7.3}x {:>9} ms {:>10} {:>7.3}x",
            significant(ms(*bvh)),
            ratio(*bvh, base_bvh),
            significant(ms(*cast)),
            significant(rate(*cast)),
            rate(*cast) / rate(base_cast),
        );
    }
    let b = &samples[1][0];
    println!(
        "   each bake: {rays} rays over {} covered texels ({} with no hit), max distance {:.4}; tangent frames {:.1} ms, layout {:.1} ms, dilate {:.1} ms (all threads)",
        b.covered,
        b.no_hit,
        b.max_distance,
        ms(pick(1, |b| b.times.frames)),
        ms(pick(1, |b| b.times.layout)),
        ms(pick(1, |b| b.times.dilate)),
    );
    if let [(Some(one_cpu), one_wall), (Some(all_cpu), all_wall)] = busy {
        // On a shared machine the pool's threads may not all get a core: this says how many did.
        println!(
            "   cores busy (this process's CPU time over wall time) during the bakes: {:.2} on one thread, {:.2} on {}",
            one_cpu / one_wall.max(1e-9),
            all_cpu / all_wall.max(1e-9),
            n_threads(pool_threads)
        );
    }
    let (all_bvh, all_cast) = (rows[1].2, rows[1].3);
    let n = n_threads(pool_threads);
    println!(
        "\n   ratios: rays/s on {n} over rays/s on 1 thread = {:.3}x; BVH build time on 1 thread over on {n} = {:.3}x; \
         simplify time over load time (simplify's load) = {:.3}x; load_mesh time over simplify's load time = {:.3}x",
        rate(all_cast) / rate(base_cast),
        ratio(base_bvh, all_bvh),
        ratio(simp, load_s),
        ratio(load_r, load_s),
    );
    drop(scratch);
    Ok(())
}
