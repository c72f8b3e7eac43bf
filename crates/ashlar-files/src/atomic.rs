//! Writing files atomically: a temp file beside the target, then a rename, so a failed or
//! interrupted write never leaves a partial file under the real name.

use std::io;
use std::path::Path;

/// Writes `bytes` to `path` via a temp file in the same folder and a rename; the temp file
/// is removed if either step fails.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().ok_or_else(|| io::Error::other("output path has no file name"))?;
    let tmp = dir.join(format!(".{}.{}.tmp", name.to_string_lossy(), std::process::id()));
    let result = std::fs::write(&tmp, bytes).and_then(|_| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
