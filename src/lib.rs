#![warn(missing_docs)]
//! ashlar: a Vulkan-native, low-level renderer for explicit texture mapping.
//!
//! The stable surface is re-exported here: make a [`Context`] (ashlar's own instance and
//! device, or a host's through [`Context::from_raw`]), load a [`Scene`], and draw it with a
//! [`Renderer`] into a [`Target`] (ashlar's own image, or a host's through
//! [`Target::from_host`]). The synchronization contract of [`Renderer::record`] is on that
//! method and in the README's `## Library` section.
//!
//! Layers, each using only those above it in this list, with their building blocks:
//! - [`gpu`]: Vulkan plumbing (context, memory, images, pipelines, submits, readback).
//! - [`asset`]: files into CPU data (OBJ, MTL, images).
//! - [`model`]: the CPU model of a scene (meshes, materials, textures, camera, lights).
//! - [`mod@render`]: turns a model into GPU work and draws it offscreen.
//!
//! [`color`] (the sRGB transfer function) is a leaf any layer may use.
//!
//! Beside it in the workspace: `ashlar-diff` (image comparison, no Vulkan), `ashlar-tools`
//! (simplification, normal baking, the OBJ writer and OBJ→JSON), `ashlar-files` (the file rules
//! every crate shares) and `ashlar-cli` (the `ashlar` binary). With the `reference` feature,
//! `reference` holds the CPU references the charts and stability tests measure against.

pub mod asset;
pub mod color;
mod error;
pub mod gpu;
pub mod model;
#[cfg(feature = "reference")]
pub mod reference;
pub mod render;

pub use ash::vk;
pub use error::{Error, Result};
pub use gpu::{
    Access, Adapter, Context, ContextOptions, Device, DeviceRequirements, Features, GpuError, HostVulkan, ShaderCompiler, Validation,
    ValidationStats,
};
pub use model::Scene;
pub use render::{NoiseGridError, RenderError, ggx_alpha, GlossyOptions, noise_gpu_exact, noise_image_on_gpu, noise_on_cpu, noise_on_gpu, render, Frame, HostDepth, HostTarget, Prepared, PreparedScene, RenderOptions, Renderer, Target, Timings};
