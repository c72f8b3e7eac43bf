//! ashlar: a Vulkan-native, low-level renderer for explicit texture mapping.
//!
//! Layers, each using only those above it in this list:
//! - [`gpu`]: Vulkan plumbing (context, memory, images, pipelines, submits, readback).
//! - [`asset`]: files into CPU data (OBJ, MTL, images).
//! - [`model`]: the CPU model of a scene (meshes, materials, textures, camera, lights).
//! - [`render`]: turns a model into GPU work and draws it offscreen.
//! - CLI and tools (`main.rs`, [`bench`], [`diff`], [`obj2json`]).

pub mod gpu;
pub mod asset;
pub mod model;
pub mod render;
pub mod bench;
pub mod diff;
mod env;
pub mod error;
pub mod obj2json;

pub use env::pipeline_cache_dir;
pub use error::{Error, Result};
pub use gpu::{Access, Context, ContextOptions, Device, DeviceRequirements, Features, GpuError, HostVulkan, ShaderCompiler, Validation};
pub use model::Scene;
pub use render::{render, Frame, HostDepth, HostTarget, Prepared, PreparedScene, RenderOptions, Renderer, Target, Timings};
