//! `ashlar cubemap`: converts an environment source into a cube and writes it, as a horizontal
//! cross or six face files, for an artist to check a conversion and for tests to read.
//!
//! 8-bit sources are written as sRGB-encoded 8-bit PNGs, without tone mapping; HDR sources as
//! linear EXR. The cube is made exactly as a render makes it (same conversion, same chain).

use std::path::{Path, PathBuf};

use crate::asset::{write_atomic, AssetError};
use crate::gpu::mips_cpu::linear_to_srgb;
use crate::model::cubemap::{faces_to_cross, CubeFaces, Face, FACES};
use crate::model::{Environment, EnvironmentSource};
use crate::render::{BakedCube, CubeOptions};
use crate::{Context, ContextOptions, Error, RenderOptions, Renderer, Result};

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
    #[arg(long, value_name = "N")]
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
    let (w, h) = image::image_dimensions(input).map_err(|e| AssetError::new(input, None, format!("not a readable image: {e}")))?;
    Ok(if w * 3 == h * 4 || w * 4 == h * 3 { EnvironmentSource::Cross(input.to_path_buf()) } else { EnvironmentSource::Equirect(input.to_path_buf()) })
}

/// Runs `ashlar cubemap`.
pub fn run(args: &CubemapArgs) -> Result<()> {
    let mut env = Environment::new(source_of(&args.input)?);
    if args.size.is_some() && !matches!(env.source, EnvironmentSource::Equirect(_)) {
        return Err(Error::Usage(format!("{}: --size applies to equirectangular sources only; faces and crosses keep their own size", args.input.display())));
    }
    env.size = args.size;
    env.decode(crate::model::MAX_SIZE, crate::model::MAX_SIZE)?;
    let hdr = env.image.as_ref().is_some_and(|i| i.hdr());
    let ext = if hdr { "exr" } else { "png" };
    if args.format == CubeLayout::Cross {
        let given = args.output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        if given.as_deref() != Some(ext) {
            let kind = if hdr { "an HDR source is written as linear EXR" } else { "an 8-bit source is written as sRGB PNG" };
            return Err(Error::Usage(format!("{}: {kind}; name the output .{ext}", args.output.display())));
        }
    }
    let options = ContextOptions::from_env()?;
    let ctx = Context::new(&options)?;
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let cube_options = CubeOptions { cpu_conversion: args.cpu, ..CubeOptions::default() };
    let baked = renderer.bake_cube(&env, &cube_options, args.levels)?;
    write(&baked, args, ext)?;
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

fn write(baked: &BakedCube, args: &CubemapArgs, ext: &str) -> Result<()> {
    for (level, faces) in baked.levels.iter().enumerate() {
        match args.format {
            CubeLayout::Cross => {
                let path = if level == 0 {
                    args.output.clone()
                } else {
                    let stem = args.output.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
                    args.output.with_file_name(format!("{stem}-{level}.{ext}"))
                };
                let cross = faces_to_cross(faces);
                write_image(&path, cross.width, cross.height, &cross.texels, baked.hdr)?;
            }
            CubeLayout::Faces => {
                let dir = if level == 0 { args.output.clone() } else { args.output.join(level.to_string()) };
                std::fs::create_dir_all(&dir).map_err(|source| Error::Io { path: dir.clone(), source })?;
                for face in FACES {
                    write_face(&dir, face, faces, baked.hdr, ext)?;
                }
            }
        }
    }
    Ok(())
}

fn write_face(dir: &Path, face: Face, faces: &CubeFaces, hdr: bool, ext: &str) -> Result<()> {
    let path = dir.join(format!("{}.{ext}", face.stem()));
    write_image(&path, faces.size, faces.size, &faces.faces[face.layer()], hdr)
}

/// Writes linear RGBA as EXR (HDR) or as sRGB-encoded 8-bit PNG, atomically.
fn write_image(path: &Path, w: u32, h: u32, linear: &[f32], hdr: bool) -> Result<()> {
    let io = |e: std::io::Error| Error::Io { path: path.to_path_buf(), source: e };
    let mut bytes = std::io::Cursor::new(Vec::new());
    if hdr {
        let img = image::Rgba32FImage::from_raw(w, h, linear.to_vec()).ok_or_else(|| Error::Usage("image size mismatch".into()))?;
        img.write_to(&mut bytes, image::ImageFormat::OpenExr).map_err(|e| io(std::io::Error::other(e)))?;
    } else {
        let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
        let px: Vec<u8> = linear.iter().enumerate().map(|(i, &v)| if i % 4 == 3 { q(v) } else { q(linear_to_srgb(v)) }).collect();
        let img = image::RgbaImage::from_raw(w, h, px).ok_or_else(|| Error::Usage("image size mismatch".into()))?;
        img.write_to(&mut bytes, image::ImageFormat::Png).map_err(|e| io(std::io::Error::other(e)))?;
    }
    write_atomic(path, bytes.get_ref()).map_err(io)
}
