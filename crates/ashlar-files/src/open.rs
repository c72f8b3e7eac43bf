//! Opening a file a command reads: regular files only, without blocking, so a FIFO, socket or
//! device in a file's place is refused rather than waited on.

use std::fs::File;
use std::io;
use std::path::Path;

/// Opens `path` for reading, refusing anything but a regular file. The open does not block,
/// so a FIFO in a file's place is refused rather than waited on.
pub fn open_regular(path: &Path) -> io::Result<File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // O_NONBLOCK changes nothing for a regular file's reads; it only keeps a FIFO's open
        // from waiting for a writer.
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        let kind = if meta.is_dir() { "a folder" } else { "not a regular file (a FIFO, socket or device)" };
        return Err(io::Error::new(io::ErrorKind::InvalidInput, format!("it is {kind}; expected a file")));
    }
    Ok(file)
}

/// Why `path` cannot be read as a file: "not found", "is a folder; …", or `None` when it is a
/// regular file.
pub fn unreadable(path: &Path) -> Option<String> {
    match std::fs::metadata(path) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => Some("not found".into()),
        Err(e) => Some(format!("cannot be read ({e})")),
        Ok(m) if m.is_dir() => Some("is a folder; expected a file".into()),
        Ok(m) if !m.is_file() => Some("is not a regular file (a FIFO, socket or device); expected a file".into()),
        Ok(_) => None,
    }
}
