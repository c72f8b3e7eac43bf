//! `ashlar bench batch`: N scenes rendered by one `ashlar render --out-dir` process against N
//! processes of one scene each, so the saving of sharing one device, its pipelines and its
//! samplers is a ratio measured in one run. Both sides use the same warm caches.

use std::path::Path;
use std::time::Instant;

use super::{median, ms, ratio, scratch, time_process};
use crate::{Error, Result};

/// Options of `ashlar bench batch`.
#[derive(clap::Args, Debug, Clone)]
pub struct BatchBenchArgs {
    /// Scenes per batch
    #[arg(long, default_value_t = 20)]
    pub scenes: usize,
    /// Runs of each side (the median is reported)
    #[arg(long, default_value_t = 3)]
    pub runs: usize,
    /// Image side (square)
    #[arg(long, default_value_t = 256)]
    pub size: u32,
}

impl Default for BatchBenchArgs {
    fn default() -> Self {
        Self { scenes: 20, runs: 3, size: 256 }
    }
}

/// Scene `i`: a mix of what goldens render (lit cube, textured sphere, placed quads).
fn scene_text(i: usize, size: u32) -> String {
    let head = format!("[output]\nsize = [{size}, {size}]\nsamples = 4\n");
    match i % 3 {
        0 => format!("{head}[[object]]\nmesh = \"cube\"\nrotate = [0.0, {}.0, 0.0]\n", i * 7),
        1 => format!(
            "{head}[[object]]\nmesh = \"sphere\"\n[[object.texture]]\nsource = {{ checkerboard = {{ size = 64, rows = 8, cols = 8 }} }}\nmin_filter = \"LINEAR_MIPMAP_LINEAR\"\n"
        ),
        _ => format!(
            "{head}[[object]]\nmesh = \"quad\"\ntranslate = [-1.0, 0.0, 0.0]\n[[object]]\nmesh = \"quad\"\ntranslate = [1.0, 0.0, {}.0]\n[[object.texture]]\nsource = {{ color = [0.2, 0.6, 1.0, 1.0] }}\n",
            i % 5
        ),
    }
}

/// Runs the bench and prints its table.
pub fn run(args: &BatchBenchArgs) -> Result<()> {
    let n = args.scenes.max(1);
    let exe = std::env::current_exe().map_err(|source| Error::Io { path: "ashlar".into(), source })?;
    let dir = scratch()?;
    let cache = dir.join("cache");
    let scenes: Vec<String> = (0..n)
        .map(|i| {
            let p = dir.join(format!("scene{i:02}.toml"));
            std::fs::write(&p, scene_text(i, args.size)).map_err(|source| Error::Io { path: p.clone(), source })?;
            Ok(p.to_string_lossy().into_owned())
        })
        .collect::<Result<_>>()?;
    let time = |exe: &Path, args: &[String], cache: &Path| {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        time_process(exe, &args, cache, cache)
    };
    let batch_args = |out: &Path| -> Vec<String> {
        let mut a = vec!["render".to_string()];
        a.extend(scenes.iter().cloned());
        a.extend(["--out-dir".into(), out.to_string_lossy().into_owned()]);
        a
    };
    // Warm both caches with every pipeline first, so neither side pays for compilation.
    time(&exe, &batch_args(&dir.join("warm")), &cache)?;
    let mut one = Vec::new();
    let mut many = Vec::new();
    for r in 0..args.runs.max(1) {
        one.push(time(&exe, &batch_args(&dir.join(format!("one-{r}"))), &cache)?);
        let t = Instant::now();
        for (i, s) in scenes.iter().enumerate() {
            let out = dir.join(format!("many-{r}-{i}.png")).to_string_lossy().into_owned();
            time(&exe, &["render".into(), s.clone(), "-o".into(), out], &cache)?;
        }
        many.push(t.elapsed());
    }
    let (one, many) = (median(one), median(many));
    println!("ashlar bench batch: {n} scenes of {0}x{0}, 4x MSAA, warm caches, medians of {1} runs", args.size, args.runs.max(1));
    println!("   {n} processes, one scene each       {:8.1} ms   1.00x", ms(many));
    println!("   one process, `render ... --out-dir` {:8.1} ms   {:.2}x ({:.1} ms a scene)", ms(one), ratio(one, many), ms(one) / n as f64);
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}
