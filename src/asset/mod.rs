//! Layer 2: files into CPU data.

pub mod error;
pub mod mtl;
pub mod obj;

pub use error::AssetError;
