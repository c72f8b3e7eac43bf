//! `ashlar terrain`: a height map into a terrain mesh ([`ashlar::model::terrain`]), written as
//! a Wavefront OBJ with `v`, `vt` and `vn` and an MTL beside it, so other tools can open the
//! terrain and tests can measure it.
//!
//! - `--resolution N`: the plain N × N grid ([`Terrain::grid`]), no skirts.
//! - `--camera EX,EY,EZ,TX,TY,TZ` (with `--pixel-error P`, default 1 pixel): the level-of-detail
//!   selection for that camera ([`LodTree::select`]), skirts included.
//! - neither: the full-resolution grid, one vertex per texel.
//!
//! Every argument is checked before anything is written, naming its flag or file, and the
//! files are written atomically (ramp copy, then MTL, then OBJ), so bad input leaves no file.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::{Mat4, Vec3};

use ashlar::asset::heightmap;
use ashlar::asset::{same_file, Outputs};
use ashlar::model::terrain::{HeightField, Resolution, Terrain, TerrainNormals};
use ashlar::model::terrain_lod::{LodCamera, LodTree};
use ashlar_tools::obj_write::{self, ObjWrite};
use ashlar::model::{Bounds, Camera, Mesh};
use crate::{Error, Result};

/// The largest `--resolution` (vertices a side).
pub const MAX_RESOLUTION: u32 = 8193;

/// How normals are taken from the height field.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TerrainNormalsArg {
    /// Central differences of the neighbours (one-sided at the edges).
    #[default]
    Central,
    /// The 3 × 3 Sobel operator.
    Sobel,
}

impl From<TerrainNormalsArg> for TerrainNormals {
    fn from(n: TerrainNormalsArg) -> Self {
        match n {
            TerrainNormalsArg::Central => TerrainNormals::Central,
            TerrainNormalsArg::Sobel => TerrainNormals::Sobel,
        }
    }
}

/// The arguments of `ashlar terrain`.
#[derive(clap::Args, Debug, Clone)]
pub struct TerrainArgs {
    /// The height map: 8- or 16-bit greyscale PNG (kept exactly), any image (its luminance),
    /// or EXR/HDR floats; at least 2 texels on each side
    pub height: PathBuf,
    /// The terrain's extent in X and Z, world units, centred on the origin
    #[arg(long, value_name = "X,Z")]
    pub size: String,
    /// World height of normalised height 1.0 (y = h · H)
    #[arg(long, value_name = "H", allow_hyphen_values = true)]
    pub height_scale: f64,
    /// Write the plain N × N grid (2..=8193), sampled bilinearly, no skirts [default: one
    /// vertex per texel]
    #[arg(long, value_name = "N", conflicts_with_all = ["pixel_error", "camera"], allow_hyphen_values = true)]
    pub resolution: Option<i64>,
    /// Level of detail: the largest projected geometric error, pixels (needs --camera)
    /// [default with --camera: 1]
    #[arg(long, value_name = "P", requires = "camera", allow_hyphen_values = true)]
    pub pixel_error: Option<f64>,
    /// Level of detail for this camera: eye and target, six numbers; writes the selected
    /// patches with their skirts
    #[arg(long, value_name = "EX,EY,EZ,TX,TY,TZ", allow_hyphen_values = true)]
    pub camera: Option<String>,
    /// With --camera: the viewport the pixel error is measured in
    #[arg(long, value_name = "WxH", default_value = "1024x1024", requires = "camera")]
    pub viewport: String,
    /// With --camera: vertical field of view, degrees
    #[arg(long, value_name = "DEG", default_value_t = 45.0, requires = "camera", allow_hyphen_values = true)]
    pub fov: f64,
    /// How normals are taken from the height field (in world units, not from the triangles)
    #[arg(long, value_enum, default_value_t = TerrainNormalsArg::Central)]
    pub normals: TerrainNormalsArg,
    /// A colour ramp image indexed by normalised height: named by the MTL's map_Kd and copied
    /// beside the OBJ
    #[arg(long, value_name = "FILE")]
    pub ramp: Option<PathBuf>,
    /// The OBJ to write (.obj); the MTL goes beside it with the same stem
    #[arg(short, long, value_name = "OUT.obj")]
    pub output: PathBuf,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub memory: crate::settings::MemoryArgs,
}

/// Bytes a terrain vertex costs in memory: position, normal and UV (32), its share of the
/// triangles (2 × 12), and the per-vertex normal field (12). The OBJ text is streamed.
const BYTES_PER_VERTEX: u64 = 68;

/// What is written: the mesh and how it was made.
enum Kind {
    Grid { nx: u32, nz: u32, full: bool },
    Lod { eye: Vec3, target: Vec3, pixel_error: f32, viewport: [u32; 2], fov_y: f32 },
}

/// Runs `ashlar terrain`.
pub fn run(args: &TerrainArgs) -> Result<()> {
    let start = Instant::now();
    let (size, height_scale) = (parse_size(&args.size)?, args.height_scale);
    if !height_scale.is_finite() || !(height_scale as f32).is_finite() {
        return Err(Error::Usage(format!("--height-scale must be a finite number, got {height_scale}")));
    }
    let mtl_path = mtl_path_of(&args.output)?;
    let ramp = match &args.ramp {
        Some(r) => Some(check_ramp(r)?),
        None => None,
    };
    // Nothing is written over an input (the ramp's copy included), checked before any work.
    let mut outputs = Outputs::new();
    outputs.reads(&args.height);
    outputs.check(&args.output)?;
    outputs.check(&mtl_path)?;
    if let Some((src, name)) = &ramp {
        outputs.reads(src);
        let dest = dir_of(&args.output).join(name);
        if !same_file(src, &dest) {
            outputs.check(&dest)?;
        }
        outputs.check(&args.output)?;
        outputs.check(&mtl_path)?;
    }
    let mut kind = match (args.resolution, &args.camera) {
        (Some(n), _) => {
            if !(2..=MAX_RESOLUTION as i64).contains(&n) {
                return Err(Error::Usage(format!("--resolution must be 2..={MAX_RESOLUTION} vertices a side, got {n}")));
            }
            Kind::Grid { nx: n as u32, nz: n as u32, full: false }
        }
        (None, Some(c)) => {
            let (eye, target) = parse_camera(c)?;
            let pixel_error = args.pixel_error.unwrap_or(1.0);
            if !(pixel_error.is_finite() && pixel_error > 0.0) {
                return Err(Error::Usage(format!("--pixel-error must be a finite number of pixels above 0, got {pixel_error}")));
            }
            let viewport = parse_viewport(&args.viewport)?;
            if !(args.fov.is_finite() && args.fov > 0.0 && args.fov < 180.0) {
                return Err(Error::Usage(format!("--fov must be between 0 and 180 degrees, got {}", args.fov)));
            }
            Kind::Lod { eye, target, pixel_error: pixel_error as f32, viewport, fov_y: args.fov as f32 }
        }
        (None, None) => Kind::Grid { nx: 0, nz: 0, full: true },
    };
    let budget = args.memory.budget()?;
    let heights = heightmap::load_in(&args.height, &ashlar::asset::AssetRoot { budget, ..ashlar::asset::AssetRoot::anywhere() })?;
    let (bits, (w, h)) = (heights.bits, (heights.width, heights.height));
    if let Some(i) = heights.values.iter().position(|&v| !(v * height_scale as f32).is_finite()) {
        return Err(Error::Usage(format!(
            "{}: the height {:e} at texel ({}, {}) times --height-scale {height_scale:e} is not a finite f32; scale the map or the height down",
            args.height.display(),
            heights.values[i],
            i as u32 % w,
            i as u32 / w
        )));
    }
    if let Kind::Grid { full: true, .. } = kind {
        if w > MAX_RESOLUTION || h > MAX_RESOLUTION {
            return Err(Error::Usage(format!(
                "{}: the height map is {w}x{h}, and its full-resolution grid would be more than {MAX_RESOLUTION} vertices a side; give --resolution N or --camera for level of detail",
                args.height.display()
            )));
        }
        kind = Kind::Grid { nx: w, nz: h, full: true };
    }
    // The grid (or, for level of detail, at most the full grid with its skirts), next to the
    // heights already decoded.
    let vertices = match kind {
        Kind::Grid { nx, nz, .. } => nx as u64 * nz as u64,
        Kind::Lod { .. } => w as u64 * h as u64 * 5 / 4,
    };
    let what = match args.resolution {
        Some(n) => format!("--resolution {n}"),
        None => format!("the {w}x{h} height map's grid"),
    };
    budget.check_sum(what, &[&[(vertices, "vertices"), (BYTES_PER_VERTEX, "bytes")], &[(w as u64 * h as u64, "texels"), (4, "bytes (heights)")]])?;
    let terrain = Terrain {
        source: args.height.display().to_string(),
        field: HeightField::from_heights(heights),
        size,
        height_scale: height_scale as f32,
        resolution: match kind {
            Kind::Grid { nx, .. } => Resolution::Fixed(nx),
            Kind::Lod { .. } => Resolution::Auto,
        },
        normals: args.normals.into(),
        pixel_error: match kind {
            Kind::Lod { pixel_error, .. } => pixel_error,
            _ => 1.0,
        },
        skirts: true,
        tessellated: false,
    };
    let full_triangles = 2 * (w as u64 - 1) * (h as u64 - 1);

    let mut header = format!(
        "# ashlar terrain from {} ({w}x{h} texels, {bits}-bit)\n# size {} x {} (X, Z, centred on the origin), height_scale {}, normals {}\n",
        file_name(&args.height),
        size[0],
        size[1],
        terrain.height_scale,
        format!("{:?}", args.normals).to_lowercase()
    );
    let (mesh, summary) = match kind {
        Kind::Grid { nx, nz, full } => {
            let mesh = terrain.grid(nx, nz);
            let what = if full { "the full-resolution grid, one vertex per texel" } else { "the plain grid, sampled bilinearly" };
            writeln!(header, "# {nx}x{nz} vertices: {what}; no skirts").unwrap();
            let summary = format!("grid {nx}x{nz}: {} vertices, {} triangles (full grid {full_triangles})", mesh.positions.len(), mesh.triangle_count());
            (mesh, summary)
        }
        Kind::Lod { eye, target, pixel_error, viewport, fov_y } => {
            let up = if (target - eye).normalize().cross(Vec3::Y).length() < 1e-4 { Vec3::NEG_Z } else { Vec3::Y };
            let camera = Camera::looking_at(eye, target, up, fov_y, Some(bounds_of(&terrain)));
            let lod = LodCamera::new(&camera, viewport);
            let tree = LodTree::new(&terrain);
            let (mesh, stats) = tree.select(&terrain, Mat4::IDENTITY, &lod, pixel_error);
            writeln!(
                header,
                "# level of detail for a camera at {},{},{} looking at {},{},{} ({}x{} viewport, fov {fov_y} degrees), pixel error {pixel_error}",
                eye.x, eye.y, eye.z, target.x, target.y, target.z, viewport[0], viewport[1]
            )
            .unwrap();
            writeln!(
                header,
                "# skirts included: vertical strips hang below patch edges where patches of different levels meet, hiding the cracks between them; {} of the {} triangles are skirts",
                stats.skirt_triangles,
                mesh.triangle_count()
            )
            .unwrap();
            writeln!(
                header,
                "# {} patches drawn, {} culled; {} triangles against {} for the full grid; largest projected error {} px",
                stats.patches, stats.culled, stats.triangles, stats.full_triangles, stats.max_error_px
            )
            .unwrap();
            let summary = format!(
                "level of detail: {} vertices, {} triangles ({} of them skirts) against {} for the full grid; {} patches drawn, {} culled; largest projected error {:.3} px (limit {pixel_error})",
                mesh.positions.len(),
                mesh.triangle_count(),
                stats.skirt_triangles,
                stats.full_triangles,
                stats.patches,
                stats.culled,
                stats.max_error_px
            );
            (mesh, summary)
        }
    };
    if let Some((_, name)) = &ramp {
        writeln!(header, "# coloured by the height ramp {name} (see the MTL)").unwrap();
    }

    let mtl_name = file_name(&mtl_path);

    let mtl = mtl_text(ramp.as_ref().map(|(_, n)| n.as_str()), &file_name(&args.height));

    // The ramp copy, the MTL, then the OBJ, all renamed into place only once all are written.
    if let Some((src, name)) = &ramp {
        let dest = dir_of(&args.output).join(name);
        if !same_file(src, &dest) {
            let bytes = ashlar::asset::open_regular(src)
                .and_then(|mut f| {
                    let mut b = Vec::new();
                    std::io::Read::read_to_end(&mut f, &mut b).map(|_| b)
                })
                .map_err(|source| Error::Io { path: src.clone(), source })?;
            if outputs.stage_companion(&dest, &bytes, &format!("ramp {}", src.display()))? {
                eprintln!("copying the ramp {} to {}", src.display(), dest.display());
            }
        }
    }
    outputs.stage(&mtl_path, mtl.as_bytes())?;
    outputs.stage_with(&args.output, |out| write_obj(&mesh, &header, &mtl_name, out))?;
    outputs.commit()?;
    println!("{summary}");
    eprintln!("wrote {} and {} ({:.1} ms)", args.output.display(), mtl_path.display(), start.elapsed().as_secs_f64() * 1e3);
    Ok(())
}

/// X,Z: two finite numbers above 0.
fn parse_size(s: &str) -> Result<[f32; 2]> {
    let bad = || Error::Usage(format!("--size `{s}`: expected X,Z, two finite numbers above 0 (the extent in X and Z)"));
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 2 {
        return Err(bad());
    }
    let mut out = [0.0f32; 2];
    for (o, p) in out.iter_mut().zip(&parts) {
        let v = p.trim().parse::<f64>().map_err(|_| bad())?;
        if !(v.is_finite() && v > 0.0 && (v as f32).is_finite() && v as f32 > 0.0) {
            return Err(bad());
        }
        *o = v as f32;
    }
    Ok(out)
}

/// EX,EY,EZ,TX,TY,TZ: six finite numbers, eye and target apart.
fn parse_camera(s: &str) -> Result<(Vec3, Vec3)> {
    let bad = |why: &str| Error::Usage(format!("--camera `{s}`: {why}"));
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 6 {
        return Err(bad("expected EX,EY,EZ,TX,TY,TZ, six finite numbers (the eye, then the target)"));
    }
    let mut v = [0.0f32; 6];
    for (o, p) in v.iter_mut().zip(&parts) {
        *o = p.trim().parse::<f32>().ok().filter(|x| x.is_finite()).ok_or_else(|| bad("expected EX,EY,EZ,TX,TY,TZ, six finite numbers (the eye, then the target)"))?;
    }
    let (eye, target) = (Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]));
    if (target - eye).length() < 1e-6 {
        return Err(bad("the eye and the target are the same point"));
    }
    Ok((eye, target))
}

/// WxH, each side 1..=16384.
fn parse_viewport(s: &str) -> Result<[u32; 2]> {
    let bad = || Error::Usage(format!("--viewport `{s}`: expected WxH, each side 1..=16384 pixels"));
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let p = |v: &str| v.trim().parse::<u32>().ok().filter(|n| (1..=16384).contains(n));
    match (p(w), p(h)) {
        (Some(w), Some(h)) => Ok([w, h]),
        _ => Err(bad()),
    }
}

/// The MTL's path for OUT.obj (OUT.mtl); OUT must end in .obj.
fn mtl_path_of(out: &Path) -> Result<PathBuf> {
    let is_obj = out.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("obj"));
    if !is_obj || out.file_stem().is_none() {
        return Err(Error::Usage(format!("-o {}: the output must be an .obj file (its MTL goes beside it with the same stem)", out.display())));
    }
    Ok(out.with_extension("mtl"))
}

/// The ramp must be a readable image; returns it and the file name the MTL uses.
fn check_ramp(path: &Path) -> Result<(PathBuf, String)> {
    let bad = |why: String| Error::Usage(format!("--ramp {}: {why}", path.display()));
    if let Some(why) = ashlar::asset::unreadable(path) {
        return Err(bad(if why == "not found" { "no such file".into() } else { why }));
    }
    let (w, h) = ashlar::asset::open_regular(path)
        .and_then(|f| image::ImageReader::new(std::io::BufReader::new(f)).with_guessed_format())
        .map_err(|e| bad(format!("cannot read it: {e}")))?
        .into_dimensions()
        .map_err(|e| bad(format!("not a readable image: {e}")))?;
    // The ramp is a texture of the terrain: it must be one the renderer can load.
    let max = ashlar::model::MAX_SIZE;
    if w == 0 || h == 0 || w > max || h > max {
        return Err(bad(format!("the image is {w}x{h}; a ramp is a texture, 1..={max} texels a side")));
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).ok_or_else(|| bad("has no file name".into()))?;
    Ok((path.to_path_buf(), name))
}

fn file_name(p: &Path) -> String {
    p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| p.display().to_string())
}

fn dir_of(p: &Path) -> PathBuf {
    p.parent().filter(|d| !d.as_os_str().is_empty()).map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."))
}

/// The terrain's box: the extent in X and Z, the field's height range in Y.
fn bounds_of(t: &Terrain) -> Bounds {
    let (lo, hi) = t.field.values.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let (a, b) = (lo * t.height_scale, hi * t.height_scale);
    let (x, z) = (t.size[0] / 2.0, t.size[1] / 2.0);
    Bounds { min: Vec3::new(-x, a.min(b), -z), max: Vec3::new(x, a.max(b), z) }
}

/// The OBJ: header, `mtllib`, then `v`, `vt`, `vn` (one of each per vertex, so every corner is
/// `a/a/a`) and the triangles, by the shared writer ([`obj_write`]).
fn write_obj(mesh: &Mesh, header: &str, mtl_name: &str, out: &mut dyn std::io::Write) -> std::io::Result<()> {
    let (mtllibs, names) = ([mtl_name.to_string()], [Some("terrain".to_string())]);
    let w = ObjWrite { header, mtllibs: &mtllibs, object: Some("terrain"), material_names: &names, texcoords: true, normals: true, weld_positions: false };
    obj_write::obj_write(mesh, &w, out)
}

/// The MTL: one white material (Ka 1, as a scene terrain has, so the scene's ambient light
/// reaches it the same way), with the ramp as map_Kd when given.
fn mtl_text(ramp: Option<&str>, height: &str) -> String {
    let mut s = format!("# ashlar terrain from {height}\nnewmtl terrain\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\n");
    if let Some(name) = ramp {
        s.push_str(
            "# map_Kd is a height ramp: its u is the normalised height (left column height 0), not a\n\
             # texture over the terrain. MTL has no height lookup, so other tools show it spread over\n\
             # the vt coordinates; ashlar's terrain object (`terrain_texture.ramp`) looks it up by height.\n",
        );
        writeln!(s, "map_Kd {name}").unwrap();
    }
    s
}
