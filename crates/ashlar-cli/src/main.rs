#![warn(missing_docs)]
// Doc comments on arguments are also clap's help, where `W[xH[xD]]` and `[camera]` are help
// syntax, not links.
#![allow(rustdoc::broken_intra_doc_links)]
//! The `ashlar` command line: render scenes offscreen, compare images, convert and build
//! assets, chart speed against accuracy and benchmark. Each subcommand is one file under
//! `commands/`; exit codes are decided in one place, `error.rs`.

mod bench;
mod chart;
mod commands;
mod error;
mod fixtures;
mod settings;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use commands::DeviceArgs;
use error::{exit, report_error};
pub use error::{Error, Result};

#[derive(Parser)]
#[command(name = "ashlar", version, about = "A Vulkan-native offscreen renderer for explicit texture mapping")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene (.toml), an OBJ file, or the built-in cube, to a PNG
    Render(commands::render::RenderArgs),
    /// List the Vulkan devices with the limits and format support ashlar uses
    Info(DeviceArgs),
    /// Compare two images (or two folders of images): exit 0 pass, 1 fail, 2 unusable input
    Diff(commands::diff::DiffArgs),
    /// Convert an OBJ to the seed's JSON (unwelded positions, normals, texCoords, triangles)
    Obj2json(commands::obj2json::Obj2JsonArgs),
    /// Measure render time (cold and warm pipeline cache), its split, and draw rate
    Bench(commands::bench::BenchArgs),
    /// Chart speed against accuracy for every method (filters, mips, msaa, compilers, cubemaps, tangents, bump, noise, solid, terrain, bake)
    Chart(commands::chart::ChartArgs),
    /// Convert an equirectangular image, cross or faces into a cube, written as a cross or faces
    Cubemap(commands::cubemap::CubemapArgs),
    /// Sample the fractal value noise on a grid and write it as PNG, 16-bit PNG, EXR or raw f32
    /// (with --dims 1 --format png: a plot of each octave and their sum)
    Noise(commands::noise::NoiseArgs),
    /// Build a terrain mesh from a height map and write it as OBJ (v, vt, vn) with an MTL:
    /// a plain grid (--resolution), the level of detail for a camera (--camera), or full resolution
    Terrain(commands::terrain::TerrainArgs),
    /// Simplify an OBJ with meshoptimizer to a triangle budget, ratio or error, keeping UVs,
    /// normals, seams and (with --lock-border) borders; writes OBJ plus a copy of its MTL
    Simplify(commands::simplify::SimplifyArgs),
    /// Bake a dense mesh's normals into a normal map over a simplified mesh's UV layout, in the
    /// tangent frame the renderer uses (MikkTSpace or the seed's formula), or in object space
    BakeNormals(commands::bake_normals::BakeNormalsArgs),
}

fn main() -> ExitCode {
    init_logging();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { exit::BAD_INPUT as u8 } else { exit::OK as u8 });
        }
    };
    let result = match cli.command {
        Command::Render(args) => commands::render::run(args).map(|code| {
            if code != 0 {
                std::process::exit(code);
            }
        }),
        Command::Info(args) => commands::info::run(args),
        Command::Bench(args) => commands::bench::run(&args),
        Command::Chart(args) => commands::chart::run(&args),
        Command::Obj2json(args) => commands::obj2json::run(&args),
        Command::Cubemap(args) => commands::cubemap::run(&args),
        Command::Noise(args) => commands::noise::run(&args),
        Command::Terrain(args) => commands::terrain::run(&args),
        Command::Simplify(args) => commands::simplify::run(&args),
        Command::BakeNormals(args) => commands::bake_normals::run(&args),
        Command::Diff(args) => commands::diff::run(&args).map(|code| {
            if code != 0 {
                std::process::exit(code);
            }
        }),
    };
    match result {
        Ok(()) => ExitCode::from(exit::OK as u8),
        Err(e) => {
            report_error(&e);
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

/// Warnings for people read as errors do, `warning: FILE: ...`; with `RUST_LOG` asking for
/// more than warnings, every record carries its level and module path for debugging.
fn init_logging() {
    let verbose = std::env::var("RUST_LOG").is_ok_and(|v| !matches!(v.trim(), "" | "warn" | "error" | "off"));
    let mut builder = env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn"));
    if !verbose {
        builder.format(|buf, record| {
            use std::io::Write;
            let level = if record.level() == log::Level::Error { "error" } else { "warning" };
            writeln!(buf, "{level}: {}", record.args())
        });
    }
    builder.init();
}

