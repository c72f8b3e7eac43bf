//! The library's error, and the CLI's exit code for each kind.

use std::path::PathBuf;

use crate::asset::AssetError;
use crate::gpu::GpuError;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Asset(#[from] AssetError),
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Diff(#[from] crate::diff::DiffError),
    /// A bad argument or option value.
    #[error("{0}")]
    Usage(String),
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

/// The CLI's exit codes.
pub mod exit {
    pub const OK: i32 = 0;
    /// A comparison failed (reserved for `diff` and `--reference`), or an internal error.
    pub const FAILURE: i32 = 1;
    pub const BAD_INPUT: i32 = 2;
    pub const NO_DEVICE: i32 = 3;
}

impl Error {
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Asset(_) | Error::Usage(_) | Error::Io { .. } | Error::Diff(_) => exit::BAD_INPUT,
            Error::Gpu(g) if g.is_no_device() => exit::NO_DEVICE,
            Error::Gpu(GpuError::Unsupported(_) | GpuError::MissingRequirement(_)) => exit::BAD_INPUT,
            Error::Gpu(_) => exit::FAILURE,
        }
    }
}
