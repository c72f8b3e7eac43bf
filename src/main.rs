//! The `ashlar` command line: render scenes offscreen, list devices, run benchmarks.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};

use ashlar::asset::obj::ObjOptions;
use ashlar::error::exit;
use ashlar::gpu::{Context, ContextOptions, ShaderCompiler};
use ashlar::model::Scene;
use ashlar::render::{png, Prepared};
use ashlar::{Error, Result};

#[derive(Parser)]
#[command(name = "ashlar", version, about = "A Vulkan-native offscreen renderer for explicit texture mapping")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args, Clone)]
struct DeviceArgs {
    /// Vulkan device: an index from `ashlar info`, or a name substring [env: ASHLAR_DEVICE]
    #[arg(long, value_name = "INDEX|NAME")]
    device: Option<String>,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene (.toml), an OBJ file, or the built-in cube, to a PNG
    Render(RenderArgs),
    /// List the Vulkan devices with the limits and format support ashlar uses
    Info(DeviceArgs),
    /// Compare two images (or two folders of images): exit 0 pass, 1 fail, 2 unusable input
    Diff(ashlar::diff::cli::DiffArgs),
    /// Convert an OBJ to the seed's JSON (unwelded positions, normals, texCoords, triangles)
    Obj2json(ashlar::obj2json::Obj2JsonArgs),
    /// Measure render time (cold and warm pipeline cache), its split, and draw rate
    Bench(ashlar::bench::BenchArgs),
}

#[derive(clap::Args)]
struct RenderArgs {
    /// Scene file (.toml) or Wavefront OBJ; omitted: the built-in two-material cube
    input: Option<PathBuf>,
    /// Output PNG [default: ashlar.png, or INPUT's stem with .png]
    #[arg(short, long, value_name = "OUT.png")]
    output: Option<PathBuf>,
    /// Image size, overriding the scene's
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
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
    #[arg(long, value_enum, default_value_t = ashlar::diff::Metric::Flip, requires = "reference")]
    metric: ashlar::diff::Metric,
    /// With --reference: (re)write the reference from this render and pass
    #[arg(long, requires = "reference")]
    bless: bool,
}

fn parse_size(s: &str) -> std::result::Result<[u32; 2], String> {
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(|| format!("`{s}`: expected WxH, e.g. 512x512"))?;
    let parse = |v: &str| v.trim().parse::<u32>().ok().filter(|&n| (1..=ashlar::model::scene_file::MAX_SIZE).contains(&n));
    match (parse(w), parse(h)) {
        (Some(w), Some(h)) => Ok([w, h]),
        _ => Err(format!("`{s}`: expected WxH with each side in 1..={}", ashlar::model::scene_file::MAX_SIZE)),
    }
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { exit::BAD_INPUT as u8 } else { exit::OK as u8 });
        }
    };
    let result = match cli.command {
        Command::Render(args) => render(args).map(|code| {
            if code != 0 {
                std::process::exit(code);
            }
        }),
        Command::Info(args) => info(args),
        Command::Bench(args) => ashlar::bench::run(&args),
        Command::Obj2json(args) => ashlar::obj2json::run(&args),
        Command::Diff(args) => ashlar::diff::cli::run(&args).map(|code| {
            if code != 0 {
                std::process::exit(code);
            }
        }),
    };
    match result {
        Ok(()) => ExitCode::from(exit::OK as u8),
        Err(e) => {
            eprintln!("error: {e}");
            let mut source = std::error::Error::source(&e);
            while let Some(s) = source {
                eprintln!("  caused by: {s}");
                source = s.source();
            }
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

fn render(args: RenderArgs) -> Result<i32> {
    let start = Instant::now();
    let (mut scene, default_out) = match &args.input {
        None => (Scene::builtin_default(), PathBuf::from("ashlar.png")),
        Some(p) => {
            let stem = p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "ashlar".into());
            let options = ObjOptions { allow_outside_assets: args.allow_outside_assets };
            (Scene::load_with(p, &options)?, PathBuf::from(format!("{stem}.png")))
        }
    };
    if let Some(size) = args.size {
        scene.output.size = size;
    }
    if let Some(s) = &args.samples {
        scene.output.samples = s.parse().map_err(|_| Error::Usage(format!("bad sample count {s}")))?;
    }
    let output = args.output.clone().unwrap_or(default_out);
    let t = Instant::now();
    let ctx = Context::new(&ContextOptions {
        device: args.device.device.clone(),
        validation: None,
        shader_compiler: args.shader_compiler,
    })?;
    let context_time = t.elapsed();
    let mut prepared = Prepared::new(&ctx, &scene)?;
    prepared.draw()?;
    let frame = prepared.read()?;
    let t = Instant::now();
    png::write_png(&output, &frame).map_err(|source| Error::Io { path: output.clone(), source })?;
    let encode = t.elapsed();
    if args.timings {
        let tm = prepared.timings;
        eprintln!(
            "context {:.1} ms, pipeline {:.1} ms, upload {:.1} ms, draw {:.1} ms, readback {:.1} ms, png {:.1} ms, total {:.1} ms",
            ms(context_time), ms(tm.pipeline), ms(tm.upload), ms(tm.draw), ms(tm.readback), ms(encode), ms(start.elapsed())
        );
    }
    eprintln!("wrote {} ({}x{})", output.display(), frame.width, frame.height);
    let problems = ctx.validation.problems();
    if problems > 0 {
        log::warn!("the validation layer reported {problems} problem(s)");
    }
    drop(prepared);
    drop(ctx);
    match &args.reference {
        Some(reference) => check_reference(&output, reference, &args),
        None => Ok(0),
    }
}

/// `render --reference`: like f3d's. A missing reference is created from this render (exit 1,
/// so CI notices, unless --bless); a failed comparison writes OUT-diff.png and exits 1.
fn check_reference(output: &std::path::Path, reference: &std::path::Path, args: &RenderArgs) -> Result<i32> {
    let copy = |why: &str| -> Result<()> {
        let bytes = std::fs::read(output).map_err(|source| Error::Io { path: output.to_path_buf(), source })?;
        ashlar::asset::atomic::write_atomic(reference, &bytes).map_err(|source| Error::Io { path: reference.to_path_buf(), source })?;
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
    let options = ashlar::diff::DiffOptions { metric: args.metric, threshold: args.reference_threshold, ..Default::default() };
    let report = ashlar::diff::compare_files(reference, output, &options)?;
    println!("{}", report.line());
    if report.passed {
        return Ok(0);
    }
    let stem = output.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "ashlar".into());
    let diff = output.with_file_name(format!("{stem}-diff.png"));
    ashlar::diff::output::write_png(&diff, &report.diff_image).map_err(|source| Error::Io { path: diff.clone(), source })?;
    eprintln!("wrote {}", diff.display());
    Ok(1)
}

fn ms(d: std::time::Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn info(args: DeviceArgs) -> Result<()> {
    let report = ashlar::gpu::context::report(&ContextOptions { device: args.device, ..Default::default() })?;
    print!("{report}");
    Ok(())
}
