//! Layer 4: turns a model into GPU work and draws it to an offscreen target.

pub mod conv;
pub mod pipelines;
pub mod png;
pub mod renderer;
pub mod target;
pub mod textures;
pub mod uniforms;
pub mod upload;

pub use renderer::{render, Frame, Prepared, PreparedScene, RenderOptions, Renderer, Timings};
pub use target::{HostDepth, HostTarget, Target};
