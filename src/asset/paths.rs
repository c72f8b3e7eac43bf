//! Resolving file names found inside model files, and refusing ones that leave the model's
//! folder, so that a scene or OBJ cannot make the renderer read arbitrary files.

use std::path::{Component, Path, PathBuf};

/// Where referenced files may live.
#[derive(Clone, Debug)]
pub struct AssetRoot {
    /// The model's folder: the OBJ's (or scene file's) directory.
    pub dir: PathBuf,
    /// `--allow-outside-assets`: accept absolute paths and `..` that escape `dir`.
    pub allow_outside: bool,
}

impl AssetRoot {
    pub fn of_file(file: &Path, allow_outside: bool) -> Self {
        Self { dir: file.parent().map(Path::to_path_buf).unwrap_or_default(), allow_outside }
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
        let root = AssetRoot { dir: PathBuf::from("models/a"), allow_outside: false };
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
        let root = AssetRoot { dir: model.clone(), allow_outside: false };
        let e = root.resolve(&model, "link.png").unwrap_err();
        assert!(e.contains("symbolic link") && e.contains("secret.png"), "{e}");
        assert!(root.resolve(&model, "alias.png").is_ok(), "a link within the folder is fine");
        assert!(AssetRoot { allow_outside: true, ..root }.resolve(&model, "link.png").is_ok());
        let _ = std::fs::remove_dir_all(outside.parent().unwrap());
    }

    fn tempfile_dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ashlar-paths-{}", std::process::id())).join(name);
        std::fs::create_dir_all(&d).unwrap();
        d
    }
}
