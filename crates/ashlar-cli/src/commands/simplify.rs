//! `ashlar simplify`: an OBJ reduced by meshoptimizer ([`ashlar_tools::simplify`]) to a triangle
//! budget, a ratio or an error limit, keeping its UVs, normals and materials, written as an OBJ
//! with the input's MTL files copied beside it.
//!
//! Every argument is checked, and the input loaded and simplified, before anything is written;
//! files are written atomically (MTL copies, then the OBJ), so bad input leaves no file.

use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::time::Instant;

use ashlar::asset::obj::{self, mtllib_names, ObjOptions};
use ashlar::asset::{same_file, AssetError, Outputs, ReadLog};
use ashlar_tools::obj_write::{obj_text, ObjWrite};
use ashlar_tools::simplify::{simplify, NormalsOut, SimplifyOptions, Target};
use ashlar::model::Mesh;
use crate::{Error, Result};

/// Which normals `ashlar simplify` writes.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SimplifyNormals {
    /// The input's `vn` at the vertices kept (none when the input has none).
    #[default]
    Keep,
    /// Area-weighted normals of the simplified triangles, shared across UV seams.
    Recompute,
}

/// The arguments of `ashlar simplify`.
#[derive(clap::Args, Debug, Clone)]
#[command(group(clap::ArgGroup::new("goal").required(true).multiple(true).args(["triangles", "ratio", "error"])))]
pub struct SimplifyArgs {
    /// The OBJ to simplify
    pub input: PathBuf,
    /// The triangle budget; met unless topology prevents it (no error limit applies unless
    /// --error is given too)
    #[arg(long, value_name = "N", conflicts_with = "ratio", allow_hyphen_values = true)]
    pub triangles: Option<i64>,
    /// The budget as a fraction of the input's triangles, in (0, 1]
    #[arg(long, value_name = "R", allow_hyphen_values = true)]
    pub ratio: Option<f64>,
    /// The largest error, relative to the model's extent (meshoptimizer's measure, 0.01 = 1%);
    /// alone, simplifies as far as it allows
    #[arg(long, value_name = "E", allow_hyphen_values = true)]
    pub error: Option<f64>,
    /// Keep every vertex on the mesh's open border in place
    #[arg(long)]
    pub lock_border: bool,
    /// Keep the input's normals, or recompute them from the simplified triangles
    #[arg(long, value_enum, default_value_t = SimplifyNormals::Keep)]
    pub normals: SimplifyNormals,
    /// The OBJ to write (.obj); the input's MTL files are copied beside it
    #[arg(short, long, value_name = "OUT.obj")]
    pub output: PathBuf,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub memory: crate::settings::MemoryArgs,
}

/// The options for the library, with each flag checked and named.
fn options(args: &SimplifyArgs) -> Result<SimplifyOptions> {
    let target = match (args.triangles, args.ratio) {
        (Some(n), _) if n < 1 => return Err(Error::Usage(format!("--triangles must be at least 1, got {n}"))),
        (Some(n), _) => Some(Target::Triangles(n as usize)),
        (None, Some(r)) if !(r > 0.0 && r <= 1.0) => return Err(Error::Usage(format!("--ratio must be in (0, 1], got {r}"))),
        (None, Some(r)) => Some(Target::Ratio(r)),
        (None, None) => None,
    };
    let max_error = match args.error {
        Some(e) if !(e >= 0.0 && e.is_finite()) => return Err(Error::Usage(format!("--error must be a finite number at least 0, got {e}"))),
        e => e.map(|e| e as f32),
    };
    if target.is_none() && max_error.is_none() {
        return Err(Error::Usage("give --triangles N, --ratio R or --error E".into()));
    }
    let normals = match args.normals {
        SimplifyNormals::Keep => NormalsOut::Keep,
        SimplifyNormals::Recompute => NormalsOut::Recompute,
    };
    Ok(SimplifyOptions { target, max_error, lock_border: args.lock_border, normals })
}

/// Runs `ashlar simplify`.
pub fn run(args: &SimplifyArgs) -> Result<()> {
    let start = Instant::now();
    let opts = options(args)?;
    let out = &args.output;
    let is_obj = out.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("obj"));
    if !is_obj || out.file_stem().is_none() {
        return Err(Error::Usage(format!("-o {}: the output must be an .obj file", out.display())));
    }
    let input = &args.input;
    let mut outputs = Outputs::new();
    outputs.reads(input);
    outputs.check(out)?;
    let reads = ReadLog::new();
    let model = obj::load(input, &ObjOptions { reads: Some(reads.clone()), budget: args.memory.budget()?, ..Default::default() })?;
    outputs.reads_all(reads.files().iter());
    outputs.check(out)?;
    // The file's own vertices (one per distinct v/vt/vn, nothing split by generated normals):
    // meshoptimizer sees the seams the file has, and no others.
    let mesh = Mesh::from_obj_file_vertices(&model);
    if mesh.triangle_count() == 0 {
        return Err(AssetError::new(input, None, "the OBJ has no faces to simplify").into());
    }
    let mtl_count = model.materials.len();
    drop(model);
    let mtls = mtl_files(input)?;
    // The copies are checked before any work, too.
    let dir = dir_of(out);
    for (src, name) in &mtls {
        let dest = dir.join(name);
        if !same_file(src, &dest) {
            outputs.check(&dest)?;
        }
    }
    let loaded = start.elapsed();

    let s = simplify(&mesh, &opts).map_err(|e| Error::Usage(format!("{}: {e}", input.display())))?;
    let simplified = start.elapsed() - loaded;
    let shortfall = s.shortfall(&opts);

    let names: Vec<Option<String>> = s.mesh.materials.iter().enumerate().map(|(i, m)| (i < mtl_count).then(|| m.name.clone())).collect();
    let mtl_names: Vec<String> = mtls.iter().map(|(_, n)| n.clone()).collect();
    let header = format!(
        "# ashlar simplify from {} ({} triangles) with meshoptimizer\n# {} triangles; error {} relative to the extent, {} model units\n",
        file_name(input),
        s.input_triangles,
        s.mesh.triangle_count(),
        s.relative_error,
        s.absolute_error
    );
    let w = ObjWrite {
        header: &header,
        mtllibs: &mtl_names,
        object: None,
        material_names: &names,
        texcoords: true,
        normals: s.mesh.normals_from_file,
        weld_positions: true,
    };
    let text = obj_text(&s.mesh, &w);
    write_outputs(outputs, &ashlar::asset::AssetRoot::of_file(input, &ObjOptions::default()), out, &mtls, text.as_bytes())?;

    let budget = match s.target_triangles {
        Some(t) => format!(" (budget {t})"),
        None => String::new(),
    };
    println!("input: {} triangles, {} vertices", s.input_triangles, mesh.positions.len());
    println!("output: {} triangles, {} vertices{budget}", s.mesh.triangle_count(), s.mesh.positions.len());
    println!("error: {} relative to the extent, {} model units", s.relative_error, s.absolute_error);
    println!(
        "time: {:.3} s (load {:.3} s, simplify {:.3} s, write {:.3} s)",
        start.elapsed().as_secs_f64(),
        loaded.as_secs_f64(),
        simplified.as_secs_f64(),
        (start.elapsed() - loaded - simplified).as_secs_f64()
    );
    let folds = ashlar_tools::simplify::uv_foldovers(&s.mesh);
    if s.mesh.texcoords.is_some() {
        println!("uv fold-overs: {folds} triangles");
    }
    if let Some(why) = shortfall {
        eprintln!("warning: {}: {why}", input.display());
    }
    if folds > 0 {
        eprintln!(
            "warning: {}: {folds} triangles are folded over in UV (meshoptimizer keeps 3D windings, not UV ones); their texels overlap, \
             which `ashlar bake-normals` refuses unless --allow-overlap",
            out.display()
        );
    }
    eprintln!("wrote {}", out.display());
    Ok(())
}

/// The MTL files the OBJ names that exist (the loader has warned about the others), with
/// the file name each is copied under.
fn mtl_files(obj_path: &Path) -> Result<Vec<(PathBuf, String)>> {
    let io = |source| Error::Io { path: obj_path.to_path_buf(), source };
    let mut reader = std::io::BufReader::with_capacity(1 << 16, std::fs::File::open(obj_path).map_err(io)?);
    let base = obj_path.parent().unwrap_or(Path::new(""));
    let (mut line, mut found) = (Vec::new(), Vec::<(PathBuf, String)>::new());
    while reader.read_until(b'\n', &mut line).map_err(io)? > 0 {
        let t = line.trim_ascii_start();
        if t.len() > 6 && t.starts_with(b"mtllib") && t[6].is_ascii_whitespace() {
            for name in mtllib_names(&t[6..]) {
                let path = base.join(&name);
                let Some(file) = path.file_name().map(|n| n.to_string_lossy().into_owned()) else { continue };
                if !path.is_file() {
                    continue;
                }
                if found.iter().any(|(p, f)| *f == file && !same_file(p, &path)) {
                    log::warn!("{}: two MTL files are named {file}; only the first is copied", obj_path.display());
                } else if !found.iter().any(|(_, f)| *f == file) {
                    found.push((path, file));
                }
            }
        }
        line.clear();
    }
    Ok(found)
}

/// The MTL copies beside OUT (where not already there; an existing, different file of that
/// name is refused, not replaced), then the OBJ, renamed into place together.
fn write_outputs(mut outputs: Outputs, root: &ashlar::asset::AssetRoot, out: &Path, mtls: &[(PathBuf, String)], obj: &[u8]) -> Result<()> {
    let dir = dir_of(out);
    for (src, name) in mtls {
        let dest = dir.join(name);
        if same_file(src, &dest) {
            continue;
        }
        let bytes = root.read(src).map_err(|source| Error::Io { path: src.clone(), source })?;
        outputs.stage_companion(&dest, &bytes, &format!("MTL file {}", src.display()))?;
    }
    outputs.stage(out, obj)?;
    outputs.commit()?;
    Ok(())
}

fn dir_of(out: &Path) -> PathBuf {
    out.parent().filter(|d| !d.as_os_str().is_empty()).map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."))
}

fn file_name(p: &Path) -> String {
    p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| p.display().to_string())
}

