//! `ashlar cubemap`: converts an environment source into a cube and writes it, as a horizontal
//! cross or six face files, for an artist to check a conversion and for tests to read.
//!
//! 8-bit sources are written as sRGB-encoded 8-bit PNGs, without tone mapping; HDR sources as
//! linear EXR. The cube is made exactly as a render makes it (same conversion, same chain).

use std::io::Write;
use std::path::{Path, PathBuf};

use ashlar::asset::{stage_exr, AssetError, AssetRoot, ExrChannels, Outputs};
use ashlar::color::linear_to_srgb;
use ashlar::gpu::mips_cpu;
use ashlar::model::cubemap::{cross_row, FACES};
use ashlar::model::{Environment, EnvironmentSource};
use ashlar::render::{CubeReadback, CubeLevel, CubeOptions};
use ashlar::{Context, RenderOptions, Renderer};

use crate::{Error, Result};

/// How the cube is written.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum CubeLayout {
    /// One horizontal-cross image (4×3 faces).
    Cross,
    /// A folder of px, nx, py, ny, pz, nz (layer order).
    Faces,
}

/// The arguments of `ashlar cubemap`.
#[derive(clap::Args, Debug, Clone)]
pub struct CubemapArgs {
    /// An equirectangular image (2:1), a cross (4:3 or 3:4), a folder of px/nx/py/ny/pz/nz
    /// images, or `test-pattern:N` (the procedural six-colour pattern with faces of N²)
    pub input: PathBuf,
    /// The cross image, or with `--format faces` the folder to write the faces into
    #[arg(short, long, value_name = "OUT")]
    pub output: PathBuf,
    /// Face size when converting an equirectangular image [default: its height / 2]
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub size: Option<u32>,
    /// Layout of the output
    #[arg(long, value_enum, default_value_t = CubeLayout::Cross)]
    pub format: CubeLayout,
    /// Also write every mip level: OUT-L.ext for a cross, OUT/L/ for faces
    #[arg(long)]
    pub levels: bool,
    /// Convert with the CPU reference instead of the GPU compute pass
    #[arg(long)]
    pub cpu: bool,
    /// Read faces that are links leading out of the faces folder
    #[arg(long)]
    pub allow_outside_assets: bool,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub memory: crate::settings::MemoryArgs,
}

const FACE_EXTS: [&str; 6] = ["png", "exr", "hdr", "jpg", "jpeg", "tga"];

/// The source `input` names: a folder of faces, or an image told by its aspect.
pub fn source_of(input: &Path) -> Result<EnvironmentSource> {
    if let Some(n) = input.to_str().and_then(|s| s.strip_prefix("test-pattern:")) {
        let n: u32 = n.parse().map_err(|_| Error::Usage(format!("`{}`: expected test-pattern:N with a face size N", input.display())))?;
        return Ok(EnvironmentSource::TestPattern(n));
    }
    if input.is_dir() {
        let faces = FACES.map(|f| {
            FACE_EXTS.iter().map(|e| input.join(format!("{}.{e}", f.stem()))).find(|p| p.is_file())
        });
        if let Some(missing) = FACES.iter().zip(&faces).find(|(_, p)| p.is_none()) {
            return Err(AssetError::new(input, None, format!("expected six faces px, nx, py, ny, pz, nz (.png, .exr, ...); {}.* is missing", missing.0.stem())).into());
        }
        return Ok(EnvironmentSource::Faces(faces.map(|p| p.expect("checked above"))));
    }
    if let Some(why) = ashlar::asset::unreadable(input) {
        return Err(AssetError::new(input, None, format!("{why} (expected an image, a folder of faces or test-pattern:N)")).into());
    }
    let (w, h) = dims(input)?;
    Ok(if w * 3 == h * 4 || w * 4 == h * 3 { EnvironmentSource::Cross(input.to_path_buf()) } else { EnvironmentSource::Equirect(input.to_path_buf()) })
}

/// An image's size from its header. The kind is told by the content, as textures are: a JPEG
/// named .png is still a JPEG.
fn dims(input: &Path) -> Result<(u32, u32)> {
    let probe = ashlar::asset::open_regular(input).map_err(|e| e.to_string()).and_then(|f| {
        let r = image::ImageReader::new(std::io::BufReader::new(f)).with_guessed_format().map_err(|e| e.to_string())?;
        r.into_dimensions().map_err(|e| e.to_string())
    });
    Ok(probe.map_err(|e| AssetError::new(input, None, format!("not a readable image: {e}")))?)
}

/// Bytes a level-0 cube face texel costs on the way from source to written file at the
/// worst, all at once at the peak: 32 for HDR faces, a cross or an equirect (the faces held
/// as half floats, their staging, the GPU cube and its readback: on lavapipe all host
/// memory), half that for 8-bit faces; a third more with `--levels`. Every output streams from
/// the bytes read back (8-bit crosses row by row, EXR as its encoder asks). Measured: see the
/// README's Memory section.
const CUBE_BYTES_PER_TEXEL: u64 = 44;
/// Bytes a source texel costs while it is decoded and widened to f32 (HDR: 12 + 16).
const SOURCE_BYTES_PER_TEXEL: u64 = 28;

/// Checks the conversion's memory, from the headers alone, before anything is decoded.
fn check_budget(source: &EnvironmentSource, args: &CubemapArgs, budget: &ashlar::asset::MemoryBudget) -> Result<()> {
    let (texels, face) = match source {
        EnvironmentSource::TestPattern(n) => (0, *n as u64),
        EnvironmentSource::Equirect(p) => {
            let (w, h) = dims(p)?;
            (w as u64 * h as u64, args.size.map_or((h / 2).max(1), |s| s) as u64)
        }
        EnvironmentSource::Cross(p) => {
            let (w, h) = dims(p)?;
            (w as u64 * h as u64, (w.max(h) / 4) as u64)
        }
        EnvironmentSource::Faces(f) => {
            let (w, _) = dims(&f[0])?;
            (6 * w as u64 * w as u64, w as u64)
        }
    };
    // The chain is made on the GPU either way; with --levels every level is read back too.
    let what = format!("`cubemap {}`{}", args.input.display(), args.size.map_or(String::new(), |s| format!(" --size {s}")));
    budget.check_sum(
        what,
        &[&[(texels, "source texels"), (SOURCE_BYTES_PER_TEXEL, "bytes")], &[(6, "faces"), (face * face, "texels a face"), (CUBE_BYTES_PER_TEXEL, "bytes a texel, its mip chain included")]],
    )?;
    Ok(())
}

/// Runs `ashlar cubemap`.
pub fn run(args: &CubemapArgs) -> Result<()> {
    let mut env = Environment::new(source_of(&args.input)?);
    if args.size.is_some() && !matches!(env.source, EnvironmentSource::Equirect(_)) {
        return Err(Error::Usage(format!("{}: --size applies to equirectangular sources only; faces and crosses keep their own size", args.input.display())));
    }
    env.size = args.size;
    check_budget(&env.source, args, &args.memory.budget()?)?;
    let mut outputs = Outputs::new();
    outputs.reads_all(source_files(&env.source).iter());
    check_outputs(&outputs, args)?;
    // The folder of faces is the person's choice; a face linked out of it is not.
    let root = match (&env.source, args.allow_outside_assets) {
        (EnvironmentSource::Faces(_), false) => AssetRoot::confined(args.input.clone()),
        _ => AssetRoot::anywhere(),
    };
    env.decode_in(ashlar::model::MAX_SIZE, ashlar::model::MAX_SIZE, &root)?;
    let hdr = env.image.as_ref().is_some_and(|i| i.hdr());
    let ext = if hdr { "exr" } else { "png" };
    if args.format == CubeLayout::Cross {
        let given = args.output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        if given.as_deref() != Some(ext) {
            let kind = if hdr { "an HDR source is written as linear EXR" } else { "an 8-bit source is written as sRGB PNG" };
            return Err(Error::Usage(format!("{}: {kind}; name the output .{ext}", args.output.display())));
        }
    }
    let options = crate::settings::context_options()?;
    let ctx = Context::new(&options)?;
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    // Without --levels only level 0 is written: no chain is made (a third more memory).
    let cube_options = CubeOptions { cpu_conversion: args.cpu, mipmaps: args.levels, ..CubeOptions::default() };
    let baked = renderer.read_cube(&env, &cube_options, args.levels)?;
    write(&mut outputs, &baked, args, ext)?;
    outputs.commit()?;
    eprintln!(
        "wrote {} ({}² faces, {} level(s), {:?}, {:.1} ms)",
        args.output.display(),
        baked.levels[0].size,
        baked.levels.len(),
        baked.made,
        baked.time.as_secs_f64() * 1e3
    );
    Ok(())
}

/// The files a source reads.
fn source_files(source: &EnvironmentSource) -> Vec<PathBuf> {
    match source {
        EnvironmentSource::Equirect(p) | EnvironmentSource::Cross(p) => vec![p.clone()],
        EnvironmentSource::Faces(f) => f.to_vec(),
        EnvironmentSource::TestPattern(_) => Vec::new(),
    }
}

/// Where level `level` goes: the cross `OUT` or `OUT-L.ext`, or the folder `OUT` or `OUT/L`.
fn level_path(args: &CubemapArgs, level: usize, ext: &str) -> PathBuf {
    match (args.format, level) {
        (_, 0) => args.output.clone(),
        (CubeLayout::Cross, _) => {
            let stem = args.output.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
            args.output.with_file_name(format!("{stem}-{level}.{ext}"))
        }
        (CubeLayout::Faces, _) => args.output.join(level.to_string()),
    }
}

/// Refuses, before any work, every name a level could be written to that is an input (a
/// chain has at most 15 levels: 16384² faces).
fn check_outputs(outputs: &Outputs, args: &CubemapArgs) -> Result<()> {
    for level in 0..15 {
        for ext in FACE_EXTS {
            let path = level_path(args, level, ext);
            match args.format {
                CubeLayout::Cross => outputs.check(&path)?,
                CubeLayout::Faces => {
                    for face in FACES {
                        outputs.check(&path.join(format!("{}.{ext}", face.stem())))?;
                    }
                }
            }
        }
    }
    Ok(())
}

/// Writes every level read back, straight from the bytes read back (4 or 8 a face texel): an
/// 8-bit cross streams row by row, EXR asks each texel as it writes, and an 8-bit face is
/// encoded on its own.
fn write(outputs: &mut Outputs, baked: &CubeReadback, args: &CubemapArgs, ext: &str) -> Result<()> {
    for (level, faces) in baked.levels.iter().enumerate() {
        let path = level_path(args, level, ext);
        match args.format {
            CubeLayout::Cross if baked.hdr => {
                let n = faces.size;
                let pixel = |x: usize, y: usize| match cross_row(n, y as u32)[x / n as usize] {
                    Some((layer, r)) => half_texel(faces, layer, x % n as usize, r as usize),
                    None => [0.0; 4],
                };
                stage_exr(outputs, &path, (4 * n, 3 * n), ExrChannels::Rgba, pixel)?;
            }
            CubeLayout::Cross => stream_cross_png8(outputs, &path, faces)?,
            CubeLayout::Faces => {
                outputs.create_dir(&path)?;
                for face in FACES {
                    let path = path.join(format!("{}.{ext}", face.stem()));
                    if baked.hdr {
                        let pixel = |x: usize, y: usize| half_texel(faces, face.layer(), x, y);
                        stage_exr(outputs, &path, (faces.size, faces.size), ExrChannels::Rgba, pixel)?;
                    } else {
                        write_png8(outputs, &path, faces.size, faces.size, faces.face(face.layer()))?;
                    }
                }
            }
        }
    }
    Ok(())
}

/// Streams the 8-bit sRGB cross of `faces` row by row: no image of the cross is held.
fn stream_cross_png8(outputs: &mut Outputs, path: &Path, faces: &CubeLevel) -> Result<()> {
    let n = faces.size;
    let texel = faces.bytes[0].len() / (n as usize * n as usize).max(1);
    outputs.stage_with(path, |out| {
        let mut enc = png::Encoder::new(out, 4 * n, 3 * n);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(std::io::Error::other)?;
        let mut stream = writer.stream_writer().map_err(std::io::Error::other)?;
        let mut row = Vec::with_capacity(16 * n as usize);
        for y in 0..3 * n {
            row.clear();
            for cell in cross_row(n, y) {
                match cell {
                    Some((layer, r)) => {
                        let at = r as usize * n as usize * texel;
                        let linear = mips_cpu::decode(&faces.bytes[layer][at..at + n as usize * texel], faces.encoding);
                        row.extend(linear.iter().enumerate().map(|(i, &v)| srgb8(i % 4, v)));
                    }
                    None => row.extend(std::iter::repeat_n(0u8, 4 * n as usize)),
                }
            }
            stream.write_all(&row)?;
        }
        stream.finish().map_err(std::io::Error::other)
    })?;
    Ok(())
}

/// Linear light to the 8-bit sRGB level written (alpha stays linear).
fn srgb8(channel: usize, v: f32) -> u8 {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    if channel == 3 {
        q(v)
    } else {
        q(linear_to_srgb(v))
    }
}

/// Texel (x, y) of face `layer` of an HDR level, linear RGBA.
fn half_texel(level: &CubeLevel, layer: usize, x: usize, y: usize) -> [f32; 4] {
    let at = (y * level.size as usize + x) * 8;
    let b = &level.bytes[layer][at..at + 8];
    std::array::from_fn(|c| half::f16::from_le_bytes([b[2 * c], b[2 * c + 1]]).to_f32())
}

/// Stages linear RGBA as sRGB-encoded 8-bit PNG.
fn write_png8(outputs: &mut Outputs, path: &Path, w: u32, h: u32, linear: Vec<f32>) -> Result<()> {
    let px: Vec<u8> = linear.iter().enumerate().map(|(i, &v)| srgb8(i % 4, v)).collect();
    drop(linear);
    let img = image::RgbaImage::from_raw(w, h, px).ok_or_else(|| Error::Usage("image size mismatch".into()))?;
    outputs.stage_with(path, |out| img.write_with_encoder(image::codecs::png::PngEncoder::new(out)).map_err(std::io::Error::other))?;
    Ok(())
}
