//! Layer 2: files into CPU data: Wavefront OBJ ([`obj`]), MTL ([`mtl`]) and image files
//! ([`image`]), each read with errors that name the file and line.

mod atomic;
mod error;
pub mod heightmap;
pub mod image;
pub mod mtl;
pub mod obj;
mod paths;

pub use atomic::write_atomic;
pub use error::AssetError;
pub(crate) use paths::AssetRoot;
