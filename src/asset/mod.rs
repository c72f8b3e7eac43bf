//! Layer 2: files into CPU data.

pub mod atomic;
pub mod error;
pub mod image;
pub mod mtl;
pub mod obj;
pub mod paths;

pub use error::AssetError;
