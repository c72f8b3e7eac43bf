//! The error every file loader returns: which file, which line where known, and what was wrong.

use std::fmt;
use std::path::{Path, PathBuf};

/// A load error, shown as `path:line: message` (or `path: message` without a line).
#[derive(Debug, thiserror::Error)]
pub struct AssetError {
    /// The file at fault: the OBJ, an MTL file or a texture.
    pub path: PathBuf,
    /// 1-based line number; `None` when the error concerns the whole file.
    pub line: Option<usize>,
    /// What was wrong, for a person.
    pub message: String,
}

impl AssetError {
    /// Makes an error for `path`, at `line` when known.
    pub fn new(path: &Path, line: Option<usize>, message: impl Into<String>) -> Self {
        Self { path: path.to_path_buf(), line, message: message.into() }
    }
}

impl fmt::Display for AssetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{l}: {}", self.path.display(), self.message),
            None => write!(f, "{}: {}", self.path.display(), self.message),
        }
    }
}
