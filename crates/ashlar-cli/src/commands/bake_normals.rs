//! `ashlar bake-normals HIGH.obj LOW.obj -o normal.png`: the baker on the command line. Both
//! meshes load as the renderer loads them (so LOW's normals and tangents are the ones it will
//! shade with), the map is written atomically, and every refusal exits 2 naming the file.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use ashlar_tools::bake::{bake, unwrap, BakeError, BakeOptions, Baked, MAX_SIZE};
use ashlar::asset::obj::ObjOptions;
use ashlar::asset::{same_file, Outputs, ReadLog};
use ashlar_tools::obj_write::{obj_text, ObjWrite};
use ashlar::model::{load_mesh, Mesh, NormalSpace, TangentMethod};
use crate::{Error, Result};

/// Arguments of `ashlar bake-normals`.
#[derive(clap::Args, Debug)]
pub struct BakeNormalsArgs {
    /// The dense mesh whose normals are baked
    pub high: PathBuf,
    /// The simplified mesh whose UV layout the map follows (it must have vt, or use --unwrap)
    pub low: PathBuf,
    /// The normal map to write (PNG, 8-bit RGB, (n + 1) / 2)
    #[arg(short, long, value_name = "OUT.png")]
    pub output: PathBuf,
    /// The map's side in texels (1..=16384)
    #[arg(long, default_value_t = 1024, allow_hyphen_values = true)]
    pub size: u32,
    /// tangent (LOW's tangent frame) or object (LOW's own coordinates)
    #[arg(long, default_value = "tangent", value_parser = parse_space)]
    pub space: NormalSpace,
    /// The tangent frame the renderer will read the map with: mikktspace or seed
    #[arg(long, default_value = "mikktspace", value_parser = parse_tangents)]
    pub tangents: TangentMethod,
    /// How far from LOW, either way along its normal, HIGH is searched [default: 5% of the
    /// bounds' diagonal]
    #[arg(long, value_name = "D", allow_hyphen_values = true)]
    pub max_distance: Option<f64>,
    /// Samples per texel (1..=256), averaged
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    pub samples: u32,
    /// Pad each UV island by this many texels, so filtering and mips at seams read the island
    #[arg(long, value_name = "PX", default_value_t = 4, allow_hyphen_values = true)]
    pub dilate: u32,
    /// LOW has no UVs: give every triangle its own cell of a grid atlas, write LOW with those
    /// UVs to this OBJ, and bake against it
    #[arg(long, value_name = "LOW-UV.obj")]
    pub unwrap: Option<PathBuf>,
    /// Bake even where LOW's UV islands overlap (as a simplifier's UV fold-overs make them):
    /// the first triangle to claim a texel keeps it, and the count is printed
    #[arg(long)]
    pub allow_overlap: bool,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub memory: crate::settings::MemoryArgs,
}

fn parse_space(s: &str) -> std::result::Result<NormalSpace, String> {
    s.parse()
}

fn parse_tangents(s: &str) -> std::result::Result<TangentMethod, String> {
    match s.parse::<TangentMethod>()? {
        TangentMethod::SeedGramSchmidt => Err("--tangents takes mikktspace or seed".into()),
        t => Ok(t),
    }
}

fn named(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Usage(format!("{}: {e}", path.display()))
}

/// Runs `ashlar bake-normals`.
pub fn run(args: &BakeNormalsArgs) -> Result<()> {
    // Options first: a bad size should not wait for a 4M-triangle load.
    if args.size == 0 || args.size > MAX_SIZE {
        return Err(Error::Usage(format!("--size must be 1..={MAX_SIZE}, got {}", args.size)));
    }
    let options = BakeOptions {
        size: args.size,
        space: args.space,
        tangents: args.tangents,
        max_distance: args.max_distance,
        samples: args.samples,
        dilate: args.dilate,
        allow_overlap: args.allow_overlap,
    };
    if args.output.extension().is_none_or(|e| !e.eq_ignore_ascii_case("png")) {
        return Err(Error::Usage(format!("{}: the normal map is written as PNG; name it .png", args.output.display())));
    }
    ashlar_tools::bake::check_options(&options).map_err(|e| Error::Usage(e.to_string()))?;
    // The map is held as the 8-bit texels written (3 bytes), padded in place with a bitmask of
    // the filled ones, and streamed into the PNG: 4 bytes a texel covers it (measured 3).
    let budget = args.memory.budget()?;
    let side = args.size as u64;
    budget.check(format!("--size {}", args.size), &[(side * side, "texels"), (4, "bytes")])?;
    // Outputs (the map and the unwrap OBJ) are refused before any work if they are inputs,
    // and land together only when the bake has succeeded.
    let mut outputs = Outputs::new();
    outputs.reads(&args.high);
    outputs.reads(&args.low);
    outputs.check(&args.output)?;
    if let Some(u) = &args.unwrap {
        outputs.check(u)?;
        if same_file(u, &args.output) {
            return Err(Error::Usage(format!("--unwrap {} and -o name the same file; the unwrap is an OBJ, the map a PNG", u.display())));
        }
    }
    let t = Instant::now();
    let reads = ReadLog::new();
    let obj = ObjOptions { reads: Some(reads.clone()), budget, ..Default::default() };
    let high = load_mesh(&args.high, &obj)?;
    let mut low = load_mesh(&args.low, &obj)?;
    outputs.reads_all(reads.files().iter());
    outputs.check(&args.output)?;
    if let Some(u) = &args.unwrap {
        outputs.check(u)?;
    }
    if high.triangle_count() == 0 {
        return Err(named(&args.high, "the mesh has no triangles"));
    }
    if low.triangle_count() == 0 {
        return Err(named(&args.low, "the mesh has no triangles"));
    }
    let load = t.elapsed();
    match (&args.unwrap, low.texcoords.is_some()) {
        (Some(_), true) => return Err(named(&args.low, "the mesh already has texture coordinates; drop --unwrap to bake on its layout")),
        (Some(path), false) => {
            low = unwrap::unwrap(&low, args.size).map_err(|e| named(&args.low, e))?;
            write_obj(&mut outputs, path, &low)?;
            eprintln!("unwrap: {} triangles laid out one per half grid cell (written with the map)", low.triangle_count());
        }
        (None, false) => return Err(named(&args.low, BakeError::NoUvs)),
        (None, true) => {}
    }
    eprintln!(
        "bake: {} ({} triangles) onto {} ({} triangles), {s}x{s}, {} sample(s) a texel, {} space{}",
        args.high.display(),
        high.triangle_count(),
        args.low.display(),
        low.triangle_count(),
        args.samples,
        match args.space {
            NormalSpace::Tangent => "tangent",
            NormalSpace::Object => "object",
        },
        match args.space {
            NormalSpace::Tangent => format!(" ({} frame)", args.tangents),
            NormalSpace::Object => String::new(),
        },
        s = args.size
    );
    let bar = progress(args.size as u64);
    let baked = bake(&high, &low, &options, &|n| bar.inc(n)).map_err(|e| match e {
        BakeError::Overlap { .. } | BakeError::NoUvs | BakeError::Tangents(_) => named(&args.low, e),
        e => Error::Usage(e.to_string()),
    })?;
    bar.finish_and_clear();
    report(&baked, load.as_secs_f64());
    if baked.covered > 0 && baked.no_hit == baked.covered {
        return Err(Error::Usage(format!(
            "{}: no texel hit {} within --max-distance {:.6}: every texel would be flat; nothing written (raise --max-distance, or check that the meshes overlap)",
            args.low.display(),
            args.high.display(),
            baked.max_distance
        )));
    }
    write_png(&mut outputs, &args.output, &baked)?;
    for p in outputs.commit()? {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

fn progress(rows: u64) -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(rows);
    if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} rows, {eta} left") {
        bar.set_style(style);
    }
    bar
}

fn report(b: &Baked, load: f64) {
    let t = &b.times;
    let cast = t.cast.as_secs_f64();
    eprintln!(
        "load {load:.2} s, tangents {:.2} s, layout {:.2} s, BVH {:.2} s, rays {cast:.2} s ({:.2} M rays, {:.2} M rays/s), dilate {:.2} s",
        t.frames.as_secs_f64(),
        t.layout.as_secs_f64(),
        t.bvh.as_secs_f64(),
        b.rays as f64 / 1e6,
        b.rays as f64 / 1e6 / cast.max(1e-9),
        t.dilate.as_secs_f64()
    );
    eprintln!("max distance: {:.6}", b.max_distance);
    if b.degenerate_uv_triangles > 0 {
        eprintln!("degenerate in UV: {} triangles (they cover no texel)", b.degenerate_uv_triangles);
    }
    if b.overlapping > 0 {
        eprintln!("overlap: {} texels claimed by two triangles (allowed; the first keeps each)", b.overlapping);
    }
    let total = (b.size as u64 * b.size as u64).max(1);
    eprintln!("covered: {} texels ({:.1}%)", b.covered, 100.0 * b.covered as f64 / total as f64);
    println!("no hit: {} texels", b.no_hit);
}

/// Streams the map into the PNG row by row: no 8-bit copy of it is held.
fn write_png(outputs: &mut Outputs, path: &Path, b: &Baked) -> Result<()> {
    outputs.stage_with(path, |out| {
        let mut enc = png::Encoder::new(out, b.size, b.size);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(std::io::Error::other)?;
        let mut stream = writer.stream_writer().map_err(std::io::Error::other)?;
        for y in 0..b.size {
            std::io::Write::write_all(&mut stream, &b.rgb8_row(y))?;
        }
        stream.finish().map_err(std::io::Error::other)
    })?;
    Ok(())
}

/// LOW with its new UVs, welded by position (so other tools see one surface), without
/// materials: the layout is what matters here, and LOW's MTL still applies by hand.
fn write_obj(outputs: &mut Outputs, path: &Path, mesh: &Mesh) -> Result<()> {
    let header = "# ashlar bake-normals --unwrap: one triangle per half grid cell\n";
    let text = obj_text(mesh, &ObjWrite { header, texcoords: true, normals: true, weld_positions: true, ..Default::default() });
    Ok(outputs.stage(path, text.as_bytes())?)
}
