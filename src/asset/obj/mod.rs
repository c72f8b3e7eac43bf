//! Wavefront OBJ files into unwelded CPU meshes: `positions[i]`, `normals[i]` and
//! `texcoords[i]` belong together, one vertex per distinct (v, vt, vn) in order of first use.
//!
//! Our pass (`pass.rs`) reads the statements and keeps the file's numbering; tobj parses the
//! coordinates. Polygons are kept whole; the model layer triangulates them.

mod lines;
mod pass;
mod smoothing;

use std::io::{BufRead, BufReader, Cursor};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::error::AssetError;
use super::mtl::{self, MtlMaterial};
use super::AssetRoot;
use lines::{words, LogicalLines};
use pass::{ChunkReader, Pass, NONE};

pub use pass::mtllib_names;

/// How [`load`] and [`parse`] treat the files an OBJ refers to.
#[derive(Clone, Debug, Default)]
pub struct ObjOptions {
    /// Read MTL and texture files outside the OBJ's folder (absolute paths, `..`).
    pub allow_outside_assets: bool,
    /// Where every file read is noted (the OBJ, its MTL files and textures), for a command
    /// that must not write over its inputs.
    pub reads: Option<super::ReadLog>,
    /// What decoding one texture, environment or height map may allocate (default: no limit
    /// beyond the fixed caps; the CLI passes `--max-memory`'s).
    pub budget: super::MemoryBudget,
    /// Where long work while loading (a scene terrain's noise field) reports its progress.
    pub progress: super::Progress,
}

/// One object, group and material range, in polygons.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjGroup {
    /// The `o` name in effect, as written; empty before any `o`.
    pub object: String,
    /// The `g` name(s) in effect, as written; empty before any `g`.
    pub group: String,
    /// Index into [`ObjModel::materials`]; `None` before any `usemtl` or for an unknown name.
    pub material: Option<usize>,
    /// Index of the range's first polygon (into [`ObjModel::arities`]).
    pub first: u32,
    /// Number of polygons in the range.
    pub count: u32,
}

/// An OBJ file as unwelded vertices, polygons, group ranges and materials.
#[derive(Clone, Debug, Default)]
pub struct ObjModel {
    /// The OBJ file it was read from.
    pub path: PathBuf,
    /// Position of each unwelded vertex.
    pub positions: Vec<[f32; 3]>,
    /// The `v` index (0-based) of each vertex: vertices at one position share generated normals.
    pub position_ids: Vec<u32>,
    /// Present when some face references `vt`; corners without one get [0, 0].
    pub texcoords: Option<Vec<[f32; 2]>>,
    /// Present when some face references `vn`; `None` entries are corners without one.
    pub normals: Option<Vec<Option<[f32; 3]>>>,
    /// Vertex ids of each polygon's corners, concatenated; see `arities`.
    pub corners: Vec<u32>,
    /// Corner count of each polygon, in file order.
    pub arities: Vec<u32>,
    /// 1-based line of each polygon's `f` statement, for triangulation warnings.
    pub polygon_lines: Vec<u32>,
    /// Smoothing group of each polygon (`s`; 0 is off), present when the file has an `s`
    /// statement. Used for generated normals only (see [`crate::model::NormalMode`]).
    pub smoothing: Option<Vec<u32>>,
    /// Object, group and material ranges of polygons, in file order.
    pub groups: Vec<ObjGroup>,
    /// Materials of all `mtllib` files; the first definition of a name wins.
    pub materials: Vec<MtlMaterial>,
    /// Things worth telling a person (already logged as warnings).
    pub warnings: Vec<String>,
    /// Where this load's time went.
    pub stats: LoadStats,
}

/// Where a load's time went, for `ashlar bench obj`.
#[derive(Clone, Copy, Debug, Default)]
pub struct LoadStats {
    /// Our statement pass (validation, unwelding, the stream tobj reads), on its own thread.
    pub pass: Duration,
    /// Wall time until both the pass and tobj (parsing the coordinates) were done.
    pub parse: Duration,
    /// Everything: pass, tobj, gathering attributes, MTL files.
    pub total: Duration,
}

impl ObjModel {
    /// Each polygon's corner vertex ids, in file order.
    pub fn polygons(&self) -> impl Iterator<Item = &[u32]> {
        let mut at = 0usize;
        self.arities.iter().map(move |&n| {
            let p = &self.corners[at..at + n as usize];
            at += n as usize;
            p
        })
    }
}

/// Where the OBJ's text comes from; read twice only when reporting a bad number.
enum Source<'a> {
    File(&'a Path),
    Bytes(&'a [u8]),
}

impl Source<'_> {
    fn open(&self, path: &Path) -> Result<Box<dyn BufRead + Send + '_>, AssetError> {
        match self {
            Source::File(p) => {
                let f = super::open_regular(p).map_err(|e| AssetError::new(path, None, format!("cannot read OBJ file: {e}")))?;
                Ok(Box::new(BufReader::with_capacity(1 << 16, f)))
            }
            Source::Bytes(b) => Ok(Box::new(Cursor::new(*b))),
        }
    }
}

/// Chunks (64 KiB each) the pass may run ahead of tobj. Files put their `v` lines first and
/// their faces after; the faces produce no output for tobj, so the further the pass runs ahead
/// through the coordinates, the more of its face work overlaps tobj's number parsing. Measured
/// on the 166 MB bench grid: 512 chunks (32 MiB) 1.11x tobj's time at 1.17x its peak memory,
/// 2048 (128 MiB) 1.05x at 1.25x. Time is the goal, so the larger cap.
const CHANNEL_CHUNKS: usize = 2048;

/// Loads an OBJ file and the MTL files it names.
pub fn load(path: &Path, options: &ObjOptions) -> Result<ObjModel, AssetError> {
    let root = AssetRoot::of_file(path, options);
    if let Some(log) = &options.reads {
        log.note(path);
    }
    read(path, Source::File(path), &root, &|p: &Path| root.read(p).map(Some).or_else(not_found_is_none))
}

/// Parses OBJ bytes (any encoding: names are read lossily); `read_file` returns the bytes of
/// an MTL or texture by path (`None`: missing).
pub fn parse(
    path: &Path,
    bytes: &[u8],
    options: &ObjOptions,
    read_file: &dyn Fn(&Path) -> std::io::Result<Option<Vec<u8>>>,
) -> Result<ObjModel, AssetError> {
    let root = AssetRoot::of_file(path, options);
    read(path, Source::Bytes(bytes), &root, read_file)
}

fn not_found_is_none(e: std::io::Error) -> std::io::Result<Option<Vec<u8>>> {
    if e.kind() == std::io::ErrorKind::NotFound {
        Ok(None)
    } else {
        Err(e)
    }
}

fn read(
    path: &Path,
    source: Source,
    root: &AssetRoot,
    read_file: &dyn Fn(&Path) -> std::io::Result<Option<Vec<u8>>>,
) -> Result<ObjModel, AssetError> {
    let start = Instant::now();
    let input = source.open(path)?;
    let pass = Pass::new(input, path.to_path_buf());
    let opts = tobj::LoadOptions {
        single_index: false,
        triangulate: false,
        ignore_points: false,
        ignore_lines: false,
    };
    let (tx, rx) = std::sync::mpsc::sync_channel(CHANNEL_CHUNKS);
    let (parsed, (r, error)) = std::thread::scope(|s| {
        let producer = s.spawn(move || pass.run(tx));
        let mut reader = ChunkReader::new(rx);
        let parsed = tobj::load_obj_buf(&mut reader, &opts, |_| Err(tobj::LoadError::GenericFailure));
        // Hang up first, so a pass still sending (tobj failed early) stops.
        drop(reader);
        (parsed, producer.join().expect("the OBJ pass does not panic"))
    });
    if let Some(e) = error {
        return Err(e);
    }
    let parsed_at = start.elapsed();
    let (models, _) = match parsed {
        Ok(m) => m,
        Err(e) => return Err(locate_bad_number(path, &source).unwrap_or_else(|| {
            AssetError::new(path, None, format!("invalid OBJ: {e}"))
        })),
    };
    // The synthetic face made tobj's arrays the file's own, in order (see pass.rs).
    let mesh = models.into_iter().next().map(|m| m.mesh).unwrap_or_default();
    let [nv, nvt, nvn] = r.counts.map(|c| c as usize);
    if mesh.positions.len() != nv * 3 || mesh.texcoords.len() != nvt * 2 || mesh.normals.len() != nvn * 3 {
        return Err(AssetError::new(path, None, "internal: tobj's arrays do not match the file's counts"));
    }
    if mesh.positions.iter().chain(&mesh.texcoords).chain(&mesh.normals).any(|x| !x.is_finite()) {
        return Err(locate_bad_number(path, &source)
            .unwrap_or_else(|| AssetError::new(path, None, "a coordinate is not a finite number")));
    }
    let at3 = |a: &[f32], i: u32| [a[i as usize * 3], a[i as usize * 3 + 1], a[i as usize * 3 + 2]];
    let positions = r.keys.iter().map(|k| at3(&mesh.positions, k.0)).collect();
    let position_ids = r.keys.iter().map(|k| k.0).collect();
    let texcoords = r.any_vt.then(|| {
        let t = &mesh.texcoords;
        r.keys.iter().map(|k| if k.1 == NONE { [0.0; 2] } else { [t[k.1 as usize * 2], t[k.1 as usize * 2 + 1]] }).collect()
    });
    let normals = r.any_vn.then(|| r.keys.iter().map(|k| (k.2 != NONE).then(|| at3(&mesh.normals, k.2))).collect());

    let mut warnings = r.warnings;
    let materials = load_materials(path, root, &r.mtllibs, read_file, &mut warnings)?;
    let mut unknown_reported = false;
    let groups = r
        .groups
        .iter()
        .map(|g| {
            let material = g.material.as_ref().and_then(|name| {
                let found = materials.iter().position(|m| &m.name == name);
                if found.is_none() && !unknown_reported && !materials.is_empty() {
                    unknown_reported = true;
                    warnings.push(format!("{}:{}: no material `{name}` in the MTL files; using grey", path.display(), g.material_line));
                }
                found
            });
            ObjGroup { object: g.object.clone(), group: g.group.clone(), material, first: g.first, count: g.count }
        })
        .collect();
    for w in &warnings {
        log::warn!("{w}");
    }
    Ok(ObjModel {
        path: path.to_path_buf(),
        positions,
        position_ids,
        texcoords,
        normals,
        corners: r.corners,
        arities: r.arities,
        polygon_lines: r.polygon_lines,
        smoothing: r.smoothing.into_groups(),
        groups,
        materials,
        warnings,
        stats: LoadStats { pass: r.time, parse: parsed_at, total: start.elapsed() },
    })
}

fn load_materials(
    obj: &Path,
    root: &AssetRoot,
    mtllibs: &[(String, usize)],
    read_file: &dyn Fn(&Path) -> std::io::Result<Option<Vec<u8>>>,
    warnings: &mut Vec<String>,
) -> Result<Vec<MtlMaterial>, AssetError> {
    let base = obj.parent().unwrap_or(Path::new(""));
    let mut materials: Vec<MtlMaterial> = Vec::new();
    for (name, line) in mtllibs {
        let p = root.resolve(base, name).map_err(|e| AssetError::new(obj, Some(*line), format!("`mtllib`: {e}")))?;
        let bytes = read_file(&p).map_err(|e| AssetError::new(obj, Some(*line), format!("`mtllib`: cannot read MTL file {}: {e}", p.display())))?;
        let Some(bytes) = bytes else {
            warnings.push(format!("{}:{line}: MTL file {} not found; its materials fall back to grey", obj.display(), p.display()));
            continue;
        };
        for m in mtl::parse(&p, &String::from_utf8_lossy(&bytes), root)? {
            for t in &m.maps {
                if read_file(&t.path).ok().flatten().is_none() {
                    warnings.push(format!("{}:{}: texture {} not found", p.display(), t.line, t.path.display()));
                }
            }
            // The first definition of a name wins, as in other loaders.
            if !materials.iter().any(|x| x.name == m.name) {
                materials.push(m);
            }
        }
    }
    Ok(materials)
}

/// The slow path after tobj rejected a number: finds the first `v`/`vt`/`vn` line whose
/// numbers do not parse as finite f32, to name its line.
fn locate_bad_number(path: &Path, source: &Source) -> Option<AssetError> {
    let mut lines = LogicalLines::new(source.open(path).ok()?);
    let mut line = Vec::new();
    while let Ok(Some(n)) = lines.next_into(&mut line) {
        let mut w = words(&line);
        let (kw, take) = match w.next() {
            Some(b"v") | Some(b"vn") => ("coordinate", 3),
            Some(b"vt") => ("texture coordinate", 2),
            _ => continue,
        };
        for tok in w.take(take) {
            let s = String::from_utf8_lossy(tok);
            match s.parse::<f32>() {
                Ok(v) if v.is_finite() => {}
                Ok(_) => return Some(AssetError::new(path, Some(n), format!("{kw} `{s}` overflows to infinity; expected a finite f32"))),
                Err(_) => return Some(AssetError::new(path, Some(n), format!("expected a number, found `{s}`"))),
            }
        }
    }
    None
}
