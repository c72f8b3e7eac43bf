//! `ashlar render`: scenes (.toml), OBJ files or the built-in cube to PNG, one device for a
//! batch, with `--reference` comparing the render as f3d's testing does.

use std::path::PathBuf;
use std::time::Instant;

use ashlar::asset::obj::ObjOptions;
use ashlar::asset::{same_file, Outputs, ReadLog};
use ashlar::render::encode_png;
use ashlar::{Context, RenderOptions, Renderer, Scene, ShaderCompiler};

use super::DeviceArgs;
use crate::error::{exit, report_error};
use crate::{Error, Result};

#[derive(clap::Args)]
pub struct RenderArgs {
    /// Scene files (.toml) or Wavefront OBJs; none: the built-in two-material cube
    inputs: Vec<PathBuf>,
    /// Output PNG, for one input [default: ashlar.png, or INPUT's stem with .png]
    #[arg(short, long, value_name = "OUT.png")]
    output: Option<PathBuf>,
    /// Write each input to DIR/<input stem>.png, sharing one device, its pipelines and samplers
    #[arg(long, value_name = "DIR", conflicts_with = "output")]
    out_dir: Option<PathBuf>,
    /// Image size, overriding the scene's
    #[arg(long, value_name = "WxH", value_parser = parse_size, allow_hyphen_values = true)]
    size: Option<[u32; 2]>,
    /// MSAA samples (1 = off), overriding the scene's
    #[arg(long, value_parser = ["1", "2", "4", "8"])]
    samples: Option<String>,
    #[command(flatten)]
    device: DeviceArgs,
    /// Which compiler's SPIR-V to use [env: ASHLAR_SHADER_COMPILER] [default: glslang]
    #[arg(long, value_name = "glslang|naga")]
    shader_compiler: Option<ShaderCompiler>,
    /// Print the time split to stderr
    #[arg(long)]
    timings: bool,
    /// Print what each scene made: pipelines, textures, environment cubes (and how), skybox
    #[arg(long)]
    report: bool,
    /// Read meshes, MTL files and textures outside the scene's folder (absolute paths, `..`)
    #[arg(long)]
    allow_outside_assets: bool,
    /// Compare the render with this image: exit 1 and write OUT-diff.png beside OUT on failure
    #[arg(long, value_name = "REF.png")]
    reference: Option<PathBuf>,
    /// Threshold for the metric's main figure [default: the metric's]
    #[arg(long, value_name = "T", requires = "reference")]
    reference_threshold: Option<f64>,
    /// Metric for --reference
    #[arg(long, value_enum, default_value_t = ashlar_diff::Metric::Flip, requires = "reference")]
    metric: ashlar_diff::Metric,
    /// With --reference: (re)write the reference from this render and pass
    #[arg(long, requires = "reference")]
    bless: bool,
    /// Which model axis is up when the camera is framed automatically (scans and CAD exports
    /// are often +Z); a scene's own [camera] is kept
    #[arg(long, value_name = "+X|-X|+Y|-Y|+Z|-Z", value_parser = parse_up, allow_hyphen_values = true)]
    up: Option<glam::Vec3>,
    #[command(flatten)]
    memory: crate::settings::MemoryArgs,
}

fn parse_up(s: &str) -> std::result::Result<glam::Vec3, String> {
    let v = match s.trim().to_ascii_uppercase().as_str() {
        "+X" | "X" => glam::Vec3::X,
        "-X" => glam::Vec3::NEG_X,
        "+Y" | "Y" => glam::Vec3::Y,
        "-Y" => glam::Vec3::NEG_Y,
        "+Z" | "Z" => glam::Vec3::Z,
        "-Z" => glam::Vec3::NEG_Z,
        _ => return Err(format!("`{s}`: expected +X, -X, +Y, -Y, +Z or -Z")),
    };
    Ok(v)
}

fn parse_size(s: &str) -> std::result::Result<[u32; 2], String> {
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(|| format!("`{s}`: expected WxH, e.g. 512x512"))?;
    let parse = |v: &str| v.trim().parse::<u32>().ok().filter(|&n| (1..=ashlar::model::MAX_SIZE).contains(&n));
    match (parse(w), parse(h)) {
        (Some(w), Some(h)) => Ok([w, h]),
        _ => Err(format!("`{s}`: expected WxH with each side in 1..={}", ashlar::model::MAX_SIZE)),
    }
}

/// One scene to render and where its PNG goes.
struct Job {
    input: Option<PathBuf>,
    output: PathBuf,
}

fn stem_of(p: &std::path::Path) -> String {
    p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "ashlar".into())
}

/// Where each input's PNG goes; refuses `-o` with several inputs and duplicate stems.
fn jobs(args: &RenderArgs) -> Result<Vec<Job>> {
    if args.inputs.len() > 1 && args.output.is_some() {
        return Err(Error::Usage("`-o` names one output; with several inputs use --out-dir DIR".into()));
    }
    if args.reference.is_some() && args.inputs.len() > 1 {
        return Err(Error::Usage("--reference compares one render; give one input".into()));
    }
    let inputs: Vec<Option<PathBuf>> = match args.inputs.is_empty() {
        true => vec![None],
        false => args.inputs.iter().cloned().map(Some).collect(),
    };
    let mut seen = std::collections::BTreeMap::new();
    let mut out = Vec::new();
    for input in inputs {
        let name = format!("{}.png", input.as_deref().map(stem_of).unwrap_or_else(|| "ashlar".into()));
        let output = match (&args.output, &args.out_dir) {
            (Some(o), _) => o.clone(),
            (None, Some(dir)) => dir.join(&name),
            (None, None) => PathBuf::from(&name),
        };
        if let Some(first) = seen.insert(output.clone(), input.clone()) {
            let show = |p: &Option<PathBuf>| p.as_ref().map_or("(built-in)".to_string(), |p| p.display().to_string());
            return Err(Error::Usage(format!(
                "{} and {} would both be written to {}: their stems are the same",
                show(&first),
                show(&input),
                output.display()
            )));
        }
        out.push(Job { input, output });
    }
    Ok(out)
}

fn load_scene(job: &Job, args: &RenderArgs, reads: &ReadLog) -> Result<Scene> {
    let options = ObjOptions {
        allow_outside_assets: args.allow_outside_assets,
        reads: Some(reads.clone()),
        budget: args.memory.budget()?,
        progress: crate::settings::terminal_progress(),
    };
    let mut scene = match &job.input {
        None => Scene::builtin_default(),
        Some(p) => Scene::load_with(p, &options)?,
    };
    if let Some(size) = args.size {
        scene.output.size = size;
    }
    if let Some(s) = &args.samples {
        scene.output.samples = s.parse().map_err(|_| Error::Usage(format!("bad sample count {s}")))?;
    }
    if let Some(up) = args.up {
        scene.framing.up = up;
    }
    Ok(scene)
}

/// Refuses any output (PNG, or with --reference its `-diff.png`) that resolves to a file read:
/// `reads` before loading (the inputs named), then everything the scenes opened.
fn check_outputs(jobs: &[Job], args: &RenderArgs, reads: &[PathBuf]) -> Result<()> {
    let mut inputs = Outputs::new();
    inputs.reads_all(reads);
    inputs.reads_all(jobs.iter().filter_map(|j| j.input.as_ref()));
    // --bless rewrites the reference on purpose; otherwise it is read.
    if let (Some(r), false) = (&args.reference, args.bless) {
        inputs.reads(r);
    }
    for job in jobs {
        inputs.check(&job.output)?;
        if args.reference.is_some() {
            inputs.check(&diff_path(&job.output))?;
            if args.reference.as_deref().is_some_and(|r| same_file(r, &job.output)) {
                return Err(Error::Usage(format!("{}: the render and its --reference are the same file; name another output", job.output.display())));
            }
        }
    }
    Ok(())
}

fn diff_path(output: &std::path::Path) -> PathBuf {
    output.with_file_name(format!("{}-diff.png", stem_of(output)))
}

/// Renders every input; the exit code (0, 1 for a failed `--reference`, 2 for a bad scene in a
/// batch) is returned so a batch goes on past one bad scene.
pub fn run(args: RenderArgs) -> Result<i32> {
    let start = Instant::now();
    let jobs = jobs(&args)?;
    check_outputs(&jobs, &args, &[])?;
    // A single scene fails before the device is made if it does not load; a batch goes on.
    let reads = ReadLog::new();
    let mut scenes: Vec<Option<Scene>> = Vec::new();
    let mut worst = exit::OK;
    let batch = jobs.len() > 1;
    for job in &jobs {
        match load_scene(job, &args, &reads) {
            Ok(s) => scenes.push(Some(s)),
            Err(e) if batch => {
                report_error(&e);
                worst = worst.max(e.exit_code());
                scenes.push(None);
            }
            Err(e) => return Err(e),
        }
    }
    // Every file the scenes read is known now: no output may be one of them (a batch too,
    // since a later scene's texture must not be replaced by an earlier scene's render).
    check_outputs(&jobs, &args, &reads.files())?;
    if let Some(dir) = &args.out_dir {
        std::fs::create_dir_all(dir).map_err(|source| Error::Io { path: dir.clone(), source })?;
    }
    let t = Instant::now();
    let mut options = crate::settings::context_options()?;
    if let Some(d) = &args.device.device {
        options.device = Some(d.clone());
    }
    if let Some(c) = args.shader_compiler {
        options.shader_compiler = c;
    }
    let ctx = Context::new(&options)?;
    let context_time = t.elapsed();
    let mut renderer = Renderer::new(&ctx, RenderOptions::default());
    renderer.set_progress(crate::settings::terminal_progress());
    for (job, scene) in jobs.iter().zip(&scenes) {
        let Some(scene) = scene else { continue };
        let result = renderer.render_reported(scene).map_err(Error::from).and_then(|(frame, timings, made)| {
            let t = Instant::now();
            let png = encode_png(&frame).map_err(|source| Error::Io { path: job.output.clone(), source })?;
            let mut out = Outputs::new();
            out.stage(&job.output, &png)?;
            out.commit()?;
            Ok((frame, timings, made, t.elapsed()))
        });
        match result {
            Ok((frame, tm, made, encode)) => {
                if args.report {
                    for line in &made {
                        eprintln!("made {line}");
                    }
                }
                if args.timings {
                    eprintln!(
                        "context {:.1} ms, pipeline {:.1} ms, upload {:.1} ms, draw {:.1} ms, readback {:.1} ms, png {:.1} ms, total {:.1} ms",
                        ms(context_time), ms(tm.pipeline), ms(tm.upload), ms(tm.draw), ms(tm.readback), ms(encode), ms(start.elapsed())
                    );
                }
                eprintln!("wrote {} ({}x{})", job.output.display(), frame.width, frame.height);
            }
            Err(e) => {
                // A device's refusal (8x MSAA, a size past its limits) names no file of its own.
                let what = job.input.as_ref().map_or("(built-in)".into(), |p| p.display().to_string());
                eprintln!("error: {what}:");
                report_error(&e);
                if !batch {
                    return Ok(e.exit_code());
                }
                worst = worst.max(e.exit_code());
            }
        }
    }
    if batch {
        eprintln!("rendered {} of {} scenes with {} pipelines and {} samplers", scenes.iter().flatten().count(), jobs.len(), renderer.pipeline_count(), renderer.sampler_count());
    }
    let problems = ctx.validation().problems();
    if problems > 0 {
        log::warn!("the validation layer reported {problems} problem(s)");
    }
    drop(renderer);
    drop(ctx);
    match &args.reference {
        Some(reference) if worst == exit::OK => check_reference(&jobs[0].output, reference, &args),
        _ => Ok(worst),
    }
}

/// `render --reference`: like f3d's. A missing reference is created from this render (exit 1,
/// so CI notices, unless --bless); a failed comparison writes OUT-diff.png and exits 1.
fn check_reference(output: &std::path::Path, reference: &std::path::Path, args: &RenderArgs) -> Result<i32> {
    let copy = |why: &str| -> Result<()> {
        let bytes = std::fs::read(output).map_err(|source| Error::Io { path: output.to_path_buf(), source })?;
        let mut out = Outputs::new();
        out.reads(output);
        out.stage(reference, &bytes)?;
        out.commit()?;
        eprintln!("{why} reference {}", reference.display());
        Ok(())
    };
    if args.bless {
        copy("blessed")?;
        return Ok(0);
    }
    if !reference.exists() {
        copy("created the missing")?;
        return Ok(1);
    }
    let options = ashlar_diff::DiffOptions { metric: args.metric, threshold: args.reference_threshold, ..Default::default() };
    let report = ashlar_diff::compare_files(reference, output, &options)?;
    println!("{}", report.line());
    if report.passed {
        return Ok(0);
    }
    let diff = diff_path(output);
    let png = ashlar_diff::png_bytes(&report.diff_image).map_err(|source| Error::Io { path: diff.clone(), source })?;
    let mut out = Outputs::new();
    out.reads(output);
    out.reads(reference);
    out.stage(&diff, &png)?;
    out.commit()?;
    eprintln!("wrote {}", diff.display());
    Ok(1)
}

fn ms(d: std::time::Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

