//! The CLI's error: the library's, the image comparison's, and the CLI's own usage and I/O
//! errors, with the one mapping from each to an exit code.

use std::path::PathBuf;

use ashlar::GpuError;

/// Everything a subcommand can fail with.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The renderer (loading, the GPU, outputs, the memory budget).
    #[error(transparent)]
    Ashlar(#[from] ashlar::Error),
    /// Images that could not be compared.
    #[error(transparent)]
    Diff(#[from] ashlar_diff::DiffError),
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file (or `<stdout>`) being read or written.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// A bad argument or option value.
    #[error("{0}")]
    Usage(String),
}

/// A result with [`Error`] as the default error type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

macro_rules! via_library {
    ($($t:ty),*) => {$(
        impl From<$t> for Error {
            fn from(e: $t) -> Self {
                Error::Ashlar(e.into())
            }
        }
    )*};
}
via_library!(GpuError, ashlar::asset::AssetError, ashlar::asset::OutputError, ashlar::asset::BudgetError);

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
    /// The exit code for this error (see [`exit`]): the one place the CLI decides it.
    pub fn exit_code(&self) -> i32 {
        use ashlar::Error as A;
        match self {
            Error::Usage(_) | Error::Io { .. } | Error::Diff(_) => exit::BAD_INPUT,
            Error::Ashlar(A::Asset(_) | A::Usage(_) | A::Io { .. } | A::Output(_) | A::Budget(_) | A::Render(_)) => exit::BAD_INPUT,
            Error::Ashlar(A::Gpu(g)) if g.is_no_device() => exit::NO_DEVICE,
            Error::Ashlar(A::Gpu(GpuError::Unsupported(_) | GpuError::MissingRequirement(_))) => exit::BAD_INPUT,
            Error::Ashlar(A::Gpu(_)) => exit::FAILURE,
        }
    }
}

/// Prints `e` and its causes to stderr.
pub fn report_error(e: &Error) {
    eprintln!("error: {e}");
    let mut source = std::error::Error::source(e);
    while let Some(s) = source {
        eprintln!("  caused by: {s}");
        source = s.source();
    }
}

