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
//! - tools: [`diff`] (image comparison), and the CLI's subcommands in [`cli`].

pub mod asset;
mod bake;
mod bench;
mod chart;
mod cubemap_cli;
pub mod diff;
mod env;
mod error;
pub mod gpu;
pub mod model;
mod noise_cli;
mod obj2json;
pub mod render;
mod simplify_cli;
mod terrain_cli;

pub use ash::vk;
pub use bake::{bake as bake_normals, overlapping_texels, BakeError, BakeOptions, BakeTimes, Baked};
pub use env::{memory_budget, pipeline_cache_dir, terminal_progress, MemoryArgs};
pub use error::{exit, Error, Result};
pub use gpu::{
    Access, Adapter, Context, ContextOptions, Device, DeviceRequirements, Features, GpuError, HostVulkan, ShaderCompiler, Validation,
    ValidationStats,
};
pub use model::Scene;
pub use obj2json::convert as obj2json;
pub use render::{ggx_alpha, GlossyOptions, noise_gpu_exact, noise_image_on_gpu, noise_on_cpu, noise_on_gpu, render, Frame, HostDepth, HostTarget, Prepared, PreparedScene, RenderOptions, Renderer, Target, Timings};

/// CPU references that `ashlar chart` and the stability tests measure renders against.
pub mod reference {
    pub use crate::chart::filters::{plane_reference, plane_scene};
    pub use crate::chart::reference::{downsample, exact_level, PlaneView};
}

/// The `ashlar` binary's subcommands, for the CLI (`main.rs`) and tools built like it.
pub mod cli {
    pub use crate::bake::cli::{run as bake_normals, BakeNormalsArgs};
    pub use crate::bench::{run as bench, BenchArgs};
    pub use crate::chart::{run as chart, ChartArgs};
    pub use crate::cubemap_cli::{run as cubemap, CubeLayout, CubemapArgs};
    pub use crate::diff::cli::{run as diff, DiffArgs};
    pub use crate::noise_cli::{run as noise, NoiseArgs, NoiseFormat};
    pub use crate::obj2json::{run as obj2json, Obj2JsonArgs};
    pub use crate::simplify_cli::{run as simplify, SimplifyArgs};
    pub use crate::terrain_cli::{run as terrain, TerrainArgs, TerrainNormalsArg};
}
