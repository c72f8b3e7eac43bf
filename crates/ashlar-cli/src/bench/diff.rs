//! `ashlar bench diff`: `ashlar diff` on two 4096² RGB images for each metric, against
//! ImageMagick's `compare -metric RMSE` on the same pair, in the same run. Each is timed as a
//! whole process (decode included), as CI would run it. ImageMagick is needed only here
//! (`apt-get install imagemagick`).

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use image::{Rgb, RgbImage};

use super::{median, ms, ratio, scratch};
use crate::{Error, Result};

#[derive(clap::Args, Debug, Clone)]
pub struct DiffBenchArgs {
    /// Image side (square)
    #[arg(long, default_value_t = 4096)]
    pub size: u32,
    /// Runs per tool (the median is reported)
    #[arg(long, default_value_t = 3)]
    pub runs: usize,
}

fn time(cmd: &mut Command) -> Result<Duration> {
    let t = Instant::now();
    let status = cmd.stdout(Stdio::null()).stderr(Stdio::null()).status().map_err(|source| Error::Io { path: "<bench>".into(), source })?;
    let d = t.elapsed();
    // Exit 1 is "images differ" for both tools: expected here.
    match status.code() {
        Some(0 | 1) => Ok(d),
        _ => Err(Error::Usage(format!("{cmd:?} failed with {status}"))),
    }
}

pub fn run(args: &DiffBenchArgs) -> Result<()> {
    let dir = scratch()?;
    let n = args.size;
    let a = RgbImage::from_fn(n, n, |x, y| Rgb([(x ^ y) as u8, (x / 16) as u8, (y / 16) as u8]));
    let mut b = a.clone();
    for (x, y, p) in b.enumerate_pixels_mut() {
        if (x / 64 + y / 64) % 7 == 0 {
            p[0] = p[0].wrapping_add(9);
        }
    }
    let (pa, pb) = (dir.join("a.png"), dir.join("b.png"));
    for (img, p) in [(&a, &pa), (&b, &pb)] {
        img.save(p).map_err(|e| Error::Usage(format!("{}: {e}", p.display())))?;
    }
    let exe = std::env::current_exe().map_err(|source| Error::Io { path: "ashlar".into(), source })?;
    let have_magick = Command::new("compare").arg("-version").stdout(Stdio::null()).stderr(Stdio::null()).status().is_ok_and(|s| s.success());
    if !have_magick {
        return Err(Error::Usage("ImageMagick's `compare` is the baseline; install it with `apt-get install imagemagick`".into()));
    }
    let runs = args.runs.max(1);
    let med = |mk: &dyn Fn() -> Command| -> Result<Duration> {
        Ok(median((0..runs).map(|_| time(&mut mk())).collect::<Result<Vec<_>>>()?))
    };
    let magick = med(&|| {
        let mut c = Command::new("compare");
        c.args(["-metric", "RMSE"]).arg(&pa).arg(&pb).arg("null:");
        c
    })?;
    println!("ashlar bench diff: two {n}x{n} RGB PNGs, whole processes (decode included), medians of {runs}\n");
    println!("   {:<46} {:>9} {:>8}", "", "time", "ratio");
    println!("   {:<46} {:>6.0} ms {:>7.2}x", "baseline: ImageMagick compare -metric RMSE", ms(magick), 1.0);
    let mut flip_all = None;
    for metric in ["abs", "fuzzy", "ssim", "vtk-ssim", "flip"] {
        let t = med(&|| {
            let mut c = Command::new(&exe);
            c.args(["diff", "--metric", metric]).arg(&pa).arg(&pb);
            c
        })?;
        println!("   {:<46} {:>6.0} ms {:>7.2}x", format!("ashlar diff --metric {metric}"), ms(t), ratio(t, magick));
        if metric == "flip" {
            flip_all = Some(t);
        }
    }
    // FLIP's tiles on one rayon thread: what the tiling buys on this machine's cores.
    let one = med(&|| {
        let mut c = Command::new(&exe);
        c.env("RAYON_NUM_THREADS", "1").args(["diff", "--metric", "flip"]).arg(&pa).arg(&pb);
        c
    })?;
    println!("   {:<46} {:>6.0} ms {:>7.2}x", "ashlar diff --metric flip, one thread", ms(one), ratio(one, magick));
    // NVIDIA's own FLIP (PyPI `flip-evaluator`, its `flip` command), when installed.
    let flip_cli = Command::new("flip").arg("--help").output().ok().filter(|o| String::from_utf8_lossy(&o.stdout).contains("FLIP v"));
    let evaluator = match flip_cli {
        Some(_) => Some(med(&|| {
            let mut c = Command::new("flip");
            c.arg("-r").arg(&pa).arg("-t").arg(&pb).args(["-nerm", "-d"]).arg(&dir);
            c
        })?),
        None => None,
    };
    match evaluator {
        Some(t) => println!("   {:<46} {:>6.0} ms {:>7.2}x", "flip-evaluator (NVIDIA's flip command)", ms(t), ratio(t, magick)),
        None => println!("   flip-evaluator: not installed (pip install flip-evaluator), not measured"),
    }
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let all = flip_all.expect("flip was measured");
    print!("\n   FLIP on {threads} threads against one: {:.2}x the speed", ratio(one, all));
    match evaluator {
        Some(t) => println!("; against flip-evaluator: {:.2}x its time", ratio(all, t)),
        None => println!(),
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

