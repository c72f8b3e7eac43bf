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

/// Input quoted in a message: at most 80 characters, the rest counted, so a 10 MB token in a
/// file is not echoed whole to the terminal.
pub fn quote(bytes: &[u8]) -> String {
    const KEEP: usize = 80;
    let text = String::from_utf8_lossy(bytes);
    match text.char_indices().nth(KEEP) {
        None => text.into_owned(),
        Some((cut, _)) => format!("{}… ({} bytes in all)", &text[..cut], bytes.len()),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn long_quotes_are_cut() {
        assert_eq!(super::quote(b"1.5e3"), "1.5e3");
        let q = super::quote("9".repeat(10_000_000).as_bytes());
        assert!(q.len() < 120 && q.ends_with("(10000000 bytes in all)"), "{q}");
    }
}
