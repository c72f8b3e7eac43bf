//! The inputs charts and benches read, embedded in the binary so an installed `ashlar` needs no
//! source checkout: the example scenes the `compilers` family draws (with the texture they
//! name), the bunny the `msaa` family draws and the CC0 HDRI the cube-map chart and bench
//! convert. Each is written once per process to a temporary folder, since the loaders read files
//! (a scene's textures are found beside it).

use std::path::PathBuf;
use std::sync::OnceLock;

use crate::{Error, Result};

/// (name, bytes), written side by side.
const FILES: &[(&str, &[u8])] = &[
    ("seed-square.toml", include_bytes!("../../../examples/seed-square.toml")),
    ("two-units.toml", include_bytes!("../../../examples/two-units.toml")),
    ("receding-plane.toml", include_bytes!("../../../examples/receding-plane.toml")),
    ("brick.gif", include_bytes!("../../../examples/brick.gif")),
    ("bunny.obj", include_bytes!("../../../tests/assets/meshes/bunny.obj")),
    ("courtyard.exr", include_bytes!("../../../tests/assets/hdri/courtyard.exr")),
];

static DIR: OnceLock<std::result::Result<tempfile::TempDir, String>> = OnceLock::new();

/// The path of the embedded file `name`, written on first use.
pub fn path(name: &str) -> Result<PathBuf> {
    let dir = DIR.get_or_init(|| {
        let dir = tempfile::Builder::new().prefix("ashlar-fixtures").tempdir().map_err(|e| format!("a folder for the embedded inputs: {e}"))?;
        for (file, bytes) in FILES {
            std::fs::write(dir.path().join(file), bytes).map_err(|e| format!("writing the embedded {file}: {e}"))?;
        }
        Ok(dir)
    });
    let dir = dir.as_ref().map_err(|e| Error::Usage(e.clone()))?;
    if !FILES.iter().any(|(f, _)| *f == name) {
        return Err(Error::Usage(format!("no embedded input {name}")));
    }
    Ok(dir.path().join(name))
}
