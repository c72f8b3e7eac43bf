//! Layer 2: files into CPU data: Wavefront OBJ ([`obj`]), MTL ([`mtl`]) and image files
//! ([`image`]), each read with errors that name the file and line.

mod error;
mod exr_out;
pub mod heightmap;
pub mod image;
pub mod mtl;
pub mod obj;
mod paths;
mod progress;

pub use ashlar_files::{budget, write_atomic, BudgetError, MemoryBudget};
pub use error::{quote, AssetError};
pub use exr_out::{stage_exr, ExrChannels};
pub use ashlar_files::{same_file, OutputError, Outputs};
pub use paths::ReadLog;
pub use progress::Progress;
pub use paths::AssetRoot;
pub use ashlar_files::{open_regular, unreadable};
