//! `ashlar obj2json`: the seed's OBJ→JSON converter (`ashlar_tools::obj2json`), to a file
//! (atomically) or stdout.

use std::path::PathBuf;

use ashlar::asset::obj::{self, ObjOptions};
use ashlar::model::TangentMethod;
use ashlar_tools::obj2json::{convert, convert_with_normals, convert_with_tangents};

use crate::{Error, Result};

/// The arguments of `ashlar obj2json`.
#[derive(clap::Args, Debug, Clone)]
pub struct Obj2JsonArgs {
    /// The Wavefront OBJ to convert
    pub input: PathBuf,
    /// Write here (atomically) instead of to stdout
    #[arg(short, long, value_name = "OUT")]
    pub output: Option<PathBuf>,
    /// The seed's JavaScript form: `var obj = { positions : [ [ 1, -1, -1 ], ... ], ... }`
    #[arg(long)]
    pub js: bool,
    /// Add `materials` (MTL values and maps with options) and `groups` (ranges in `triangles`)
    #[arg(long)]
    pub materials: bool,
    /// Read MTL files outside the OBJ's folder
    #[arg(long)]
    pub allow_outside_assets: bool,
    /// Always print `normals`: those the renderer uses, generated for a file without `vn`
    /// (vertices split where they differ)
    #[arg(long)]
    pub normals: bool,
    /// Add tangent frames from the texCoords as printed: `seed` (or `seed_gram_schmidt`, the
    /// same orthonormalised) adds `tangents` and `bitangents` ([x, y, z]); `mikktspace` adds `tangents` ([x, y, z, w]) on re-split vertices
    #[arg(long, value_name = "seed|mikktspace|seed_gram_schmidt")]
    pub tangents: Option<TangentMethod>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub memory: crate::settings::MemoryArgs,
}

/// Loads the OBJ and writes its JSON (or JS) to the output file or stdout.
pub fn run(args: &Obj2JsonArgs) -> Result<()> {
    let mut outputs = ashlar::asset::Outputs::new();
    outputs.reads(&args.input);
    if let Some(p) = &args.output {
        outputs.check(p)?;
    }
    let reads = ashlar::asset::ReadLog::new();
    let model = obj::load(&args.input, &ObjOptions { allow_outside_assets: args.allow_outside_assets, reads: Some(reads.clone()), budget: args.memory.budget()?, ..Default::default() })?;
    outputs.reads_all(reads.files().iter());
    let text = match args.tangents {
        Some(method) => convert_with_tangents(&model, args.js, args.materials, method)?,
        // With tangents the renderer's normals print anyway.
        None if args.normals => convert_with_normals(&model, args.js, args.materials),
        None => convert(&model, args.js, args.materials),
    };
    match &args.output {
        Some(p) => {
            outputs.stage(p, text.as_bytes())?;
            outputs.commit()?;
            Ok(())
        }
        None => {
            use std::io::Write;
            let mut stdout = std::io::stdout().lock();
            stdout
                .write_all(text.as_bytes())
                .and_then(|_| stdout.flush())
                .map_err(|source| Error::Io { path: "<stdout>".into(), source })
        }
    }
}
