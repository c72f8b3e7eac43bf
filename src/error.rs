//! The library's error.

use std::path::PathBuf;

use crate::asset::AssetError;
use crate::gpu::GpuError;

/// Everything the library can fail with.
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
    /// The renderer refused the scene or a computation's arguments.
    #[error(transparent)]
    Render(#[from] crate::render::RenderError),
    /// A bad argument or option value.
    #[error("{0}")]
    Usage(String),
}

/// A result with [`Error`] as the default error type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl From<crate::model::NoiseGridError> for Error {
    fn from(e: crate::model::NoiseGridError) -> Self {
        Error::Render(e.into())
    }
}
