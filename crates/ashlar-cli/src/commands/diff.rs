//! `ashlar diff`: the CI pipeline's comparison command.

use std::path::PathBuf;

use ashlar_diff::{compare, defaults, load_with, png_bytes, report_json as json, triptych, DiffOptions, Metric};
use crate::{Error, Result};

/// The arguments of `ashlar diff`.
#[derive(clap::Args, Debug, Clone)]
pub struct DiffArgs {
    /// EXPECTED ACTUAL images (PNG 8/16-bit grey/RGB/RGBA, JPEG); with --dir, two folders
    #[arg(num_args = 2, value_names = ["EXPECTED", "ACTUAL"])]
    pub paths: Vec<PathBuf>,
    /// Compare every same-named image of two folders
    #[arg(long)]
    pub dir: bool,
    /// With --dir: write a report, HTML or JSON by extension, and the full-size expected, diff
    /// and actual images into REPORT-STEM-images/ beside it
    #[arg(long, value_name = "report.html|report.json")]
    pub report: Option<PathBuf>,
    /// With --dir: write JUnit XML (a testcase per image; failure with the figures, error for
    /// unusable input), as GitLab, Jenkins and GitHub's test-report actions read it
    #[arg(long, value_name = "FILE.xml", requires = "dir")]
    pub junit: Option<PathBuf>,
    /// Metric, thresholds and the other comparison options.
    #[command(flatten)]
    pub options: CompareArgs,
    /// Write one JSON object with every figure, the thresholds, sizes and the verdict
    #[arg(long)]
    pub json: bool,
    /// Write the error map (FLIP: magma; other metrics: a heat map)
    #[arg(long, value_name = "OUT.png")]
    pub diff_image: Option<PathBuf>,
    /// Write expected | diff | actual side by side
    #[arg(long, value_name = "OUT.png")]
    pub triptych: Option<PathBuf>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub memory: crate::settings::MemoryArgs,
}

/// The comparison options shared with `render --reference`.
#[derive(clap::Args, Debug, Clone)]
pub struct CompareArgs {
    /// Metric [defaults: flip mean 0.01 (ashlar's goldens), 1-ssim 0.04, vtk-ssim tight error
    /// 0.04 (f3d's --reference-threshold), abs 5/255 with failing fraction 0.001 (Filament
    /// renderdiff)]
    #[arg(long, value_enum, default_value_t = Metric::Flip)]
    pub metric: Metric,
    /// Threshold for the metric's main figure
    #[arg(long)]
    pub threshold: Option<f64>,
    /// FLIP weighted percentile limit, e.g. 99:0.3 (repeatable)
    #[arg(long, value_name = "P:T", value_parser = parse_percentile)]
    pub percentile: Vec<(f64, f64)>,
    /// abs/fuzzy: per-channel tolerance, 0..1
    #[arg(long, default_value_t = defaults::PIXEL_TOLERANCE)]
    pub pixel_tolerance: f64,
    /// abs: fraction of pixels allowed over the tolerance
    #[arg(long, default_value_t = defaults::MAX_FAILING_FRACTION)]
    pub max_failing_fraction: f64,
    /// FLIP pixels per degree
    #[arg(long, default_value_t = defaults::PPD)]
    pub ppd: f32,
    /// Background that alpha is composited over, as R,G,B 0..255
    #[arg(long, default_value = "0,0,0", value_parser = parse_rgb)]
    pub background: [u8; 3],
    /// Resize ACTUAL to EXPECTED's size instead of exiting 2
    #[arg(long)]
    pub resize: bool,
}

impl CompareArgs {
    /// These arguments as [`DiffOptions`].
    pub fn options(&self) -> DiffOptions {
        DiffOptions {
            metric: self.metric,
            threshold: self.threshold,
            percentiles: self.percentile.clone(),
            pixel_tolerance: self.pixel_tolerance,
            max_failing_fraction: self.max_failing_fraction,
            ppd: self.ppd,
            background: self.background,
            resize: self.resize,
            budget: ashlar::asset::MemoryBudget::UNLIMITED,
        }
    }
}

fn parse_percentile(s: &str) -> std::result::Result<(f64, f64), String> {
    let (p, t) = s.split_once(':').ok_or_else(|| format!("`{s}`: expected P:T, e.g. 99:0.3"))?;
    match (p.parse::<f64>(), t.parse::<f64>()) {
        (Ok(p), Ok(t)) if (0.0..=100.0).contains(&p) && t >= 0.0 => Ok((p, t)),
        _ => Err(format!("`{s}`: expected P:T with P in 0..100 and T >= 0")),
    }
}

fn parse_rgb(s: &str) -> std::result::Result<[u8; 3], String> {
    let v: Vec<u8> = s.split(',').filter_map(|x| x.trim().parse().ok()).collect();
    v.try_into().map_err(|_| format!("`{s}`: expected R,G,B with each 0..255"))
}

fn io(path: &std::path::Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Io { path: path.to_path_buf(), source }
}

/// Refuses, before any work, flags that would be ignored or misread, and any output that is
/// one of the images compared (in `--dir` mode, any file of either folder).
fn check_outputs(args: &DiffArgs) -> Result<ashlar::asset::Outputs> {
    if let Some(r) = &args.report {
        if !args.dir {
            return Err(Error::Usage(format!("--report {}: a report is for folder comparisons; add --dir", r.display())));
        }
        let ext = r.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        if !matches!(ext.as_deref(), Some("html" | "htm" | "json")) {
            return Err(Error::Usage(format!("--report {}: the report is HTML or JSON, told by its extension; name it .html or .json", r.display())));
        }
    }
    let mut outputs = ashlar::asset::Outputs::new();
    for p in &args.paths {
        match (args.dir, std::fs::read_dir(p)) {
            (true, Ok(list)) => outputs.reads_all(list.flatten().map(|e| e.path()).collect::<Vec<_>>().iter()),
            _ => outputs.reads(p),
        }
    }
    let named = [&args.report, &args.junit, &args.diff_image, &args.triptych];
    for p in named.into_iter().flatten() {
        outputs.check(p)?;
    }
    Ok(outputs)
}

/// Runs the command; the value is the exit code (0 pass, 1 fail); unusable input is an `Err`.
pub fn run(args: &DiffArgs) -> Result<i32> {
    let mut options = args.options.options();
    options.budget = args.memory.budget()?;
    let (expected, actual) = (&args.paths[0], &args.paths[1]);
    let outputs = check_outputs(args)?;
    if args.dir {
        let mut outputs = outputs;
        let report_path = args.report.clone();
        let entries = ashlar_diff::compare_dirs(expected, actual, &options, &mut |name, imgs| match &report_path {
            Some(r) => ashlar_diff::stage_images(&mut outputs, r, name, imgs),
            None => Ok(()),
        })?;
        for e in &entries {
            match &e.result {
                Ok(r) => println!("{}: {}", e.name, r.line()),
                Err(err) => println!("{}: unusable: {err}", e.name),
            }
        }
        if let Some(report) = &args.report {
            let text = if report.extension().is_some_and(|x| x.eq_ignore_ascii_case("json")) {
                serde_json::to_string_pretty(&ashlar_diff::json_report(&entries, expected, actual, Some(report))).expect("json")
            } else {
                ashlar_diff::html_report(&entries, report)
            };
            outputs.stage(report, text.as_bytes())?;
        }
        if let Some(junit) = &args.junit {
            outputs.stage(junit, ashlar_diff::junit(&entries).as_bytes())?;
        }
        outputs.commit()?;
        let s = ashlar_diff::summary(&entries);
        eprintln!("{} failed, {} passed, {} unusable of {}", s.failed, s.passed, s.unusable, s.total);
        let worst = entries.iter().map(ashlar_diff::Entry::code).max().unwrap_or(0);
        return Ok(worst);
    }
    let e = load_with(expected, &options)?;
    let a = load_with(actual, &options)?;
    let report = compare(&e, &a, &options)?;
    let mut outputs = outputs;
    if let Some(p) = &args.diff_image {
        outputs.stage(p, &png_bytes(&report.diff_image).map_err(io(p))?)?;
    }
    if let Some(p) = &args.triptych {
        outputs.stage(p, &png_bytes(&triptych(&e, &report.diff_image, &a)).map_err(io(p))?)?;
    }
    outputs.commit()?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&json(&report, expected, actual)).expect("json"));
    } else {
        println!("{}", report.line());
    }
    Ok(if report.passed { 0 } else { 1 })
}
