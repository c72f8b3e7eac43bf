//! A command's outputs as one transaction. Every file (companions too) is written to a
//! temporary name in its own folder and renamed into place by [`Outputs::commit`], only once
//! the whole command has succeeded; dropped uncommitted, the temporaries and any folder it
//! made are removed, so a failure leaves nothing and replaces nothing. No output may resolve
//! (links followed, hard links included) to a file the command reads.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Why an output was refused or could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The output is a file the command reads.
    #[error("{}: refusing to write over {}, which this command reads; name another output", out.display(), input.display())]
    WouldOverwriteInput {
        /// The output as named.
        out: PathBuf,
        /// The input it resolves to.
        input: PathBuf,
    },
    /// The output names a folder where a file is written.
    #[error("{}: is a folder; expected a file name", path.display())]
    IsFolder {
        /// The output as named.
        path: PathBuf,
    },
    /// A companion file (an MTL or ramp copied beside an output) would replace an existing,
    /// different file that the person did not name.
    #[error("{}: exists and differs from the {what} that would be copied there; ashlar does not replace a file you did not name (remove it, or write to another folder)", path.display())]
    CompanionExists {
        /// The existing file.
        path: PathBuf,
        /// What would have been copied, e.g. "MTL file two.mtl".
        what: String,
    },
    /// Writing, renaming or making a folder failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The underlying error.
        source: io::Error,
    },
}

/// A file read, as found when it was noted: its real path and its identity.
#[derive(Debug)]
struct Input {
    shown: PathBuf,
    real: Option<PathBuf>,
    id: Option<(u64, u64)>,
}

#[derive(Debug)]
struct Staged {
    tmp: PathBuf,
    dest: PathBuf,
}

/// The outputs of one command (or one scene of a batch); see the module docs.
#[derive(Debug, Default)]
pub struct Outputs {
    inputs: Vec<Input>,
    staged: Vec<Staged>,
    made_dirs: Vec<PathBuf>,
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

impl Outputs {
    /// No inputs noted, nothing staged.
    pub fn new() -> Self {
        Self::default()
    }

    /// Notes that the command reads `path`, so no output may resolve to it.
    pub fn reads(&mut self, path: &Path) {
        let real = path.canonicalize().ok();
        let id = file_id(path);
        if !self.inputs.iter().any(|i| i.real.is_some() && i.real == real) {
            self.inputs.push(Input { shown: path.to_path_buf(), real, id });
        }
    }

    /// [`Outputs::reads`] for each path.
    pub fn reads_all<'a>(&mut self, paths: impl IntoIterator<Item = &'a PathBuf>) {
        for p in paths {
            self.reads(p);
        }
    }

    /// Refuses `out` when it is a folder or resolves to a file the command reads.
    pub fn check(&self, out: &Path) -> Result<(), OutputError> {
        if out.is_dir() {
            return Err(OutputError::IsFolder { path: out.to_path_buf() });
        }
        let real = resolve(out);
        let id = file_id(out);
        for i in &self.inputs {
            let same_path = real.is_some() && i.real == real;
            let same_file = id.is_some() && i.id == id;
            if same_path || same_file {
                return Err(OutputError::WouldOverwriteInput { out: out.to_path_buf(), input: i.shown.clone() });
            }
        }
        Ok(())
    }

    /// Makes `dir` and its missing parents; those it made are removed again if the outputs
    /// are dropped uncommitted (when empty).
    pub fn create_dir(&mut self, dir: &Path) -> Result<(), OutputError> {
        if dir.exists() && !dir.is_dir() {
            return Err(OutputError::Io { path: dir.to_path_buf(), source: io::Error::other("is a file; expected a folder") });
        }
        let mut missing = Vec::new();
        let mut d = dir;
        while !d.as_os_str().is_empty() && !d.exists() {
            missing.push(d.to_path_buf());
            d = d.parent().unwrap_or(Path::new(""));
        }
        for m in missing.into_iter().rev() {
            std::fs::create_dir(&m).map_err(|source| OutputError::Io { path: m.clone(), source })?;
            self.made_dirs.push(m);
        }
        Ok(())
    }

    /// Writes `bytes` under a temporary name beside `dest`, renamed by [`Outputs::commit`].
    pub fn stage(&mut self, dest: &Path, bytes: &[u8]) -> Result<(), OutputError> {
        self.stage_with(dest, |w| w.write_all(bytes))
    }

    /// As [`Outputs::stage`], streaming: `write` fills the temporary file through a buffer
    /// (seekable, as EXR's offset table needs), so an output never has to be whole in memory.
    pub fn stage_with(&mut self, dest: &Path, write: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>) -> Result<(), OutputError> {
        self.check(dest)?;
        if self.staged.iter().any(|s| s.dest == dest) {
            return Err(OutputError::Io { path: dest.to_path_buf(), source: io::Error::other("written twice by one command") });
        }
        let dir = dest.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let name = dest.file_name().ok_or_else(|| OutputError::Io { path: dest.to_path_buf(), source: io::Error::other("no file name") })?;
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = dir.join(format!(".{}.{}-{n}.tmp", name.to_string_lossy(), std::process::id()));
        let io_err = |source| OutputError::Io { path: dest.to_path_buf(), source };
        let file = File::options().write(true).create_new(true).open(&tmp).map_err(io_err)?;
        // Noted before writing, so a failed write is cleaned up with the rest.
        self.staged.push(Staged { tmp: tmp.clone(), dest: dest.to_path_buf() });
        let mut w = BufWriter::with_capacity(1 << 20, file);
        write(&mut w).and_then(|_| w.flush()).map_err(io_err)?;
        Ok(())
    }

    /// Stages a companion (`what`, for the message) at `dest`, which the person did not name:
    /// an existing file there is never replaced, unless it already holds exactly `bytes`
    /// (a rerun), in which case nothing is written. Returns whether it was staged.
    pub fn stage_companion(&mut self, dest: &Path, bytes: &[u8], what: &str) -> Result<bool, OutputError> {
        self.check(dest)?;
        match std::fs::symlink_metadata(dest) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => {}
            Err(source) => return Err(OutputError::Io { path: dest.to_path_buf(), source }),
            Ok(m) if m.is_file() && m.len() == bytes.len() as u64 && std::fs::read(dest).is_ok_and(|b| b == bytes) => return Ok(false),
            Ok(_) => return Err(OutputError::CompanionExists { path: dest.to_path_buf(), what: what.to_string() }),
        }
        self.stage(dest, bytes)?;
        Ok(true)
    }

    /// Renames every staged file into place, in the order staged. Each rename is within one
    /// folder, so it replaces its file whole; the writes that can fail are all behind us.
    pub fn commit(mut self) -> Result<Vec<PathBuf>, OutputError> {
        let staged = std::mem::take(&mut self.staged);
        let mut done = Vec::with_capacity(staged.len());
        let mut rest = staged.into_iter();
        while let Some(s) = rest.next() {
            // Checked again: an input may have been linked to an output since it was staged.
            let refused = self.check(&s.dest).err();
            let failed = match refused {
                Some(e) => Some(e),
                None => std::fs::rename(&s.tmp, &s.dest).err().map(|source| OutputError::Io { path: s.dest.clone(), source }),
            };
            if let Some(e) = failed {
                let _ = std::fs::remove_file(&s.tmp);
                for r in rest {
                    let _ = std::fs::remove_file(&r.tmp);
                }
                return Err(e);
            }
            done.push(s.dest);
        }
        self.made_dirs.clear();
        Ok(done)
    }
}

impl Drop for Outputs {
    fn drop(&mut self) {
        for s in &self.staged {
            let _ = std::fs::remove_file(&s.tmp);
        }
        for d in self.made_dirs.iter().rev() {
            let _ = std::fs::remove_dir(d);
        }
    }
}

/// Whether `a` and `b` name one file: the same name, or (both existing) the same file under
/// any name, links followed and hard links included.
pub fn same_file(a: &Path, b: &Path) -> bool {
    if a == b {
        return true;
    }
    match (file_id(a), file_id(b)) {
        (Some(x), Some(y)) => x == y,
        _ => matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y),
    }
}

/// `out` with links followed: itself if it exists, else its folder's real path and its name.
fn resolve(out: &Path) -> Option<PathBuf> {
    if let Ok(p) = out.canonicalize() {
        return Some(p);
    }
    let dir = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    Some(dir.canonicalize().ok()?.join(out.file_name()?))
}

/// (device, inode): the same file under any name, hard links included.
fn file_id(path: &Path) -> Option<(u64, u64)> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
    }
    #[cfg(not(unix))]
    {
        let _ = path;
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ashlar-outputs-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn nothing_lands_until_commit_and_nothing_stays_on_drop() {
        let d = dir("drop");
        std::fs::write(d.join("old.png"), b"old").unwrap();
        {
            let mut o = Outputs::new();
            o.create_dir(&d.join("a/b")).unwrap();
            o.stage(&d.join("a/b/x.png"), b"x").unwrap();
            o.stage(&d.join("old.png"), b"new").unwrap();
            assert_eq!(std::fs::read(d.join("old.png")).unwrap(), b"old");
        }
        assert_eq!(std::fs::read(d.join("old.png")).unwrap(), b"old");
        assert!(!d.join("a").exists(), "the folders it made are gone");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1, "no temporary is left");
        let mut o = Outputs::new();
        o.stage(&d.join("old.png"), b"new").unwrap();
        o.commit().unwrap();
        assert_eq!(std::fs::read(d.join("old.png")).unwrap(), b"new");
    }

    #[cfg(unix)]
    #[test]
    fn an_output_that_is_an_input_is_refused_under_any_name() {
        let d = dir("inputs");
        std::fs::write(d.join("in.png"), b"in").unwrap();
        std::os::unix::fs::symlink(d.join("in.png"), d.join("link.png")).unwrap();
        std::fs::hard_link(d.join("in.png"), d.join("hard.png")).unwrap();
        let mut o = Outputs::new();
        o.reads(&d.join("in.png"));
        for name in ["in.png", "link.png", "hard.png", "./in.png"] {
            let e = o.check(&d.join(name)).unwrap_err();
            assert!(matches!(e, OutputError::WouldOverwriteInput { .. }), "{name}: {e}");
        }
        assert!(o.check(&d.join("other.png")).is_ok());
        assert!(matches!(o.check(&d).unwrap_err(), OutputError::IsFolder { .. }));
    }
}
