//! Layer 4: turns a model into GPU work and draws it to an offscreen target.

pub mod png;
pub mod renderer;
pub mod target;
pub mod uniforms;
pub mod upload;

pub use renderer::{render, Frame, Prepared, Timings};
