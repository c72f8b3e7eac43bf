//! ashlar: a Vulkan-native, low-level renderer for explicit texture mapping.
//!
//! Layers, each using only those above it in this list:
//! - [`gpu`]: Vulkan plumbing (context, memory, images, pipelines, submits, readback).
//! - [`asset`]: files into CPU data (OBJ, MTL).
//! - [`model`]: the CPU model of a scene (meshes, materials, camera, lights).
//! - [`render`]: turns a model into GPU work and draws it offscreen.
//! - CLI and tools (`main.rs`, [`bench`], [`diff`], [`obj2json`]).

pub mod gpu;
pub mod asset;
pub mod model;
pub mod render;
pub mod bench;
pub mod diff;
pub mod error;
pub mod obj2json;

pub use error::{Error, Result};
