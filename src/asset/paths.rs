//! The one path policy: resolving file names found inside model files, refusing ones that
//! leave the model's folder, and opening every file a command reads.
//!
//! A name is checked twice: lexically when it is resolved (so the error names the key), and
//! again on the opened handle ([`AssetRoot::open`]), because a link can be swapped between the
//! two. What is decoded is always what was checked: the handle, never the name again.

use std::fs::File;
use std::io;
use std::path::{Component, Path, PathBuf};

use ashlar_files::open_regular;

/// Where referenced files may live.
#[derive(Clone, Debug)]
pub struct AssetRoot {
    /// The model's folder: the OBJ's (or scene file's) directory.
    pub dir: PathBuf,
    /// `--allow-outside-assets`: accept absolute paths and `..` that escape `dir`.
    pub allow_outside: bool,
    /// Where every file opened through this root is noted, when a command asked.
    pub log: Option<ReadLog>,
    /// What decoding a file found here may allocate.
    pub budget: super::MemoryBudget,
    /// Where long work on what is read here reports its progress.
    pub progress: super::Progress,
}

/// The files a load opened, so a command can refuse to write over any of them.
#[derive(Clone, Debug, Default)]
pub struct ReadLog(std::sync::Arc<std::sync::Mutex<Vec<PathBuf>>>);

impl ReadLog {
    /// An empty log.
    pub fn new() -> Self {
        Self::default()
    }

    /// Notes that `path` was read.
    pub fn note(&self, path: &Path) {
        if let Ok(mut v) = self.0.lock() {
            v.push(path.to_path_buf());
        }
    }

    /// Every file noted, in the order read (repeats included).
    pub fn files(&self) -> Vec<PathBuf> {
        self.0.lock().map(|v| v.clone()).unwrap_or_default()
    }
}

impl AssetRoot {
    /// No confinement: for files a person or host named themselves.
    pub fn anywhere() -> Self {
        Self { dir: PathBuf::new(), allow_outside: true, log: None, budget: super::MemoryBudget::UNLIMITED, progress: super::Progress::none() }
    }

    /// Files under `dir` only.
    pub fn confined(dir: impl Into<PathBuf>) -> Self {
        Self { dir: dir.into(), allow_outside: false, log: None, budget: super::MemoryBudget::UNLIMITED, progress: super::Progress::none() }
    }

    /// The folder of `file`, confined unless `options` allow outside files, noting reads and
    /// budgeting decodes as `options` say.
    pub fn of_file(file: &Path, options: &super::obj::ObjOptions) -> Self {
        Self {
            dir: file.parent().map(Path::to_path_buf).unwrap_or_default(),
            allow_outside: options.allow_outside_assets,
            log: options.reads.clone(),
            budget: options.budget,
            progress: options.progress.clone(),
        }
    }

    /// Resolves `name` (as written in a file in `base`, which is inside `dir`). Windows `\`
    /// separators count as separators on every OS. Errs with the reason when refused.
    pub fn resolve(&self, base: &Path, name: &str) -> Result<PathBuf, String> {
        let name = name.replace('\\', "/");
        let rel = Path::new(&name);
        let windows_drive = name.len() >= 2 && name.as_bytes()[1] == b':' && name.as_bytes()[0].is_ascii_alphabetic();
        if rel.is_absolute() || windows_drive {
            if self.allow_outside {
                return Ok(rel.to_path_buf());
            }
            return Err(format!("`{name}` is an absolute path; only files inside the model's folder are read (allow with --allow-outside-assets)"));
        }
        let joined = base.join(rel);
        if self.allow_outside {
            return Ok(joined);
        }
        if escapes(&self.dir, &joined) {
            return Err(format!("`{name}` leaves the model's folder through `..` (allow with --allow-outside-assets)"));
        }
        // Lexically inside; a symbolic link on the way may still point out. Resolve both
        // sides (a file that does not exist is reported as missing by the caller).
        if let Ok(real) = joined.canonicalize() {
            let root = self.dir.canonicalize().unwrap_or_else(|_| self.dir.clone());
            let root = if self.dir.as_os_str().is_empty() { Path::new(".").canonicalize().unwrap_or(root) } else { root };
            if !real.starts_with(&root) {
                return Err(format!(
                    "`{name}` is a symbolic link to {}, outside the model's folder (allow with --allow-outside-assets)",
                    real.display()
                ));
            }
        }
        Ok(joined)
    }
}

impl AssetRoot {
    /// Opens `path` (a regular file) and checks the opened handle, not the name, against the
    /// root: a link swapped after [`AssetRoot::resolve`] cannot redirect the read.
    pub fn open(&self, path: &Path) -> io::Result<File> {
        let file = open_regular(path)?;
        if let Some(log) = &self.log {
            log.note(path);
        }
        if self.allow_outside {
            return Ok(file);
        }
        let real = real_path(&file, path)?;
        let root = match self.dir.as_os_str().is_empty() {
            true => Path::new(".").canonicalize()?,
            false => self.dir.canonicalize()?,
        };
        if !real.starts_with(&root) {
            return Err(io::Error::new(
                io::ErrorKind::PermissionDenied,
                format!("it resolves to {}, outside the model's folder {} (allow with --allow-outside-assets)", real.display(), root.display()),
            ));
        }
        Ok(file)
    }

    /// Reads the whole of `path` through [`AssetRoot::open`].
    pub fn read(&self, path: &Path) -> io::Result<Vec<u8>> {
        use io::Read;
        let mut file = self.open(path)?;
        let mut bytes = Vec::with_capacity(file.metadata().map_or(0, |m| m.len() as usize));
        file.read_to_end(&mut bytes)?;
        Ok(bytes)
    }
}

/// Where the opened `file` really is. Linux names the handle's own path; elsewhere the name is
/// resolved and must still be the same file as the handle.
fn real_path(file: &File, path: &Path) -> io::Result<PathBuf> {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        if let Ok(p) = std::fs::read_link(format!("/proc/self/fd/{}", file.as_raw_fd())) {
            return Ok(p);
        }
    }
    let real = path.canonicalize()?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let (a, b) = (std::fs::metadata(&real)?, file.metadata()?);
        if (a.dev(), a.ino()) != (b.dev(), b.ino()) {
            return Err(io::Error::other("the file changed while it was being opened"));
        }
    }
    Ok(real)
}

/// Lexically: does `path` (which starts with `root`) climb out of `root`?
fn escapes(root: &Path, path: &Path) -> bool {
    let Ok(rest) = path.strip_prefix(root) else { return true };
    let mut depth = 0i32;
    for c in rest.components() {
        match c {
            Component::ParentDir => {
                depth -= 1;
                if depth < 0 {
                    return true;
                }
            }
            Component::Normal(_) => depth += 1,
            Component::CurDir => {}
            _ => return true,
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inside_outside() {
        let root = AssetRoot::confined("models/a");
        let base = Path::new("models/a");
        assert_eq!(root.resolve(base, "tex\\brick.gif").unwrap(), PathBuf::from("models/a/tex/brick.gif"));
        assert!(root.resolve(base, "sub/../x.png").is_ok());
        assert!(root.resolve(base, "../b/x.png").unwrap_err().contains(".."));
        assert!(root.resolve(base, "/etc/passwd").unwrap_err().contains("absolute"));
        assert!(root.resolve(base, "C:\\tex\\a.png").unwrap_err().contains("absolute"));
        let open = AssetRoot { allow_outside: true, ..root };
        assert!(open.resolve(base, "../b/x.png").is_ok());
    }

    #[cfg(unix)]
    #[test]
    fn links_that_point_outside_are_refused() {
        let outside = tempfile_dir("outside");
        let model = tempfile_dir("model");
        std::fs::write(outside.join("secret.png"), b"not yours").unwrap();
        std::fs::write(model.join("inside.png"), b"fine").unwrap();
        std::os::unix::fs::symlink(outside.join("secret.png"), model.join("link.png")).unwrap();
        std::os::unix::fs::symlink(model.join("inside.png"), model.join("alias.png")).unwrap();
        let root = AssetRoot::confined(model.clone());
        let e = root.resolve(&model, "link.png").unwrap_err();
        assert!(e.contains("symbolic link") && e.contains("secret.png"), "{e}");
        assert!(root.resolve(&model, "alias.png").is_ok(), "a link within the folder is fine");
        assert!(AssetRoot { allow_outside: true, ..root.clone() }.resolve(&model, "link.png").is_ok());
        // The handle is checked too: what resolve passed is refused if it now leads outside.
        assert!(root.open(&model.join("alias.png")).is_ok());
        let e = root.open(&model.join("link.png")).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::PermissionDenied, "{e}");
        let _ = std::fs::remove_dir_all(outside.parent().unwrap());
    }

    fn tempfile_dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ashlar-paths-{}", std::process::id())).join(name);
        std::fs::create_dir_all(&d).unwrap();
        d
    }
}
