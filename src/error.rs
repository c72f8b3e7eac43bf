//! The library's error, and the CLI's exit code for each kind.

use std::path::PathBuf;

use crate::asset::AssetError;
use crate::gpu::GpuError;

/// Everything the library can fail with; [`Error::exit_code`] maps each to the CLI's exit code.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A model, material or texture file could not be loaded.
    #[error(transparent)]
    Asset(#[from] AssetError),
    /// The GPU layer failed: no usable Vulkan, an unsupported request, or a failed call or allocation.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file (or `<stdout>`) being read or written.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// An output was refused (it is an input, or a folder) or could not be written.
    #[error(transparent)]
    Output(#[from] crate::asset::OutputError),
    /// A request past the host memory budget, refused before allocating.
    #[error(transparent)]
    Budget(#[from] crate::asset::BudgetError),
    /// Images that could not be compared.
    #[error(transparent)]
    Diff(#[from] crate::diff::DiffError),
    /// A bad argument or option value.
    #[error("{0}")]
    Usage(String),
}

/// A result with [`Error`] as the default error type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// The CLI's exit codes.
pub mod exit {
    /// Success, or a comparison that passed.
    pub const OK: i32 = 0;
    /// A comparison failed (reserved for `diff` and `--reference`), or an internal error.
    pub const FAILURE: i32 = 1;
    /// Unusable input: a bad file, argument or image, or a request the device cannot meet.
    pub const BAD_INPUT: i32 = 2;
    /// No usable Vulkan: no loader, no driver or no suitable device.
    pub const NO_DEVICE: i32 = 3;
}

impl Error {
    /// The CLI's exit code for this error (see [`exit`]).
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Asset(_) | Error::Usage(_) | Error::Io { .. } | Error::Output(_) | Error::Budget(_) | Error::Diff(_) => exit::BAD_INPUT,
            Error::Gpu(g) if g.is_no_device() => exit::NO_DEVICE,
            Error::Gpu(GpuError::Unsupported(_) | GpuError::MissingRequirement(_)) => exit::BAD_INPUT,
            Error::Gpu(_) => exit::FAILURE,
        }
    }
}
