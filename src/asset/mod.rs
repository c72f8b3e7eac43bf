//! Layer 2: files into CPU data: Wavefront OBJ ([`obj`]), MTL ([`mtl`]) and image files
//! ([`image`]), each read with errors that name the file and line.

mod atomic;
pub mod budget;
mod error;
mod exr_out;
pub mod heightmap;
pub mod image;
pub mod mtl;
pub mod obj;
mod outputs;
mod paths;
mod progress;

pub use atomic::write_atomic;
pub use budget::{BudgetError, MemoryBudget};
pub use error::{quote, AssetError};
pub use exr_out::{stage_exr, ExrChannels};
pub use outputs::{same_file, OutputError, Outputs};
pub use paths::ReadLog;
pub use progress::Progress;
pub(crate) use paths::{open_regular, unreadable, AssetRoot};
