//! Layer 4: turns a model into GPU work and draws it to an offscreen target.

mod cube_readback;
mod conv;
mod cube;
mod displace;
mod environment;
mod error;
mod height_normal;
mod ibl;
mod noise;
mod noise_push;
mod noise_rows;
mod noise_texture;
mod pipelines;
mod png;
mod renderer;
mod shaders;
mod skybox;
mod solid;
mod streams;
mod target;
mod terrain;
#[cfg(test)]
mod tessellation_tests;
mod textures;
mod uniforms;
mod upload;

pub use cube_readback::{CubeLevel, CubeReadback};
pub use conv::TARGET_FORMATS;
pub use cube::{HDR_FORMAT, LDR_FORMAT};
pub use environment::{Cube, CubeMade, CubeOptions};
pub use error::RenderError;
pub use crate::model::NoiseGridError;
pub use ibl::{ggx_alpha, GlossyLobes, GlossyOptions, MAX_GLOSSY_LOBES};
pub use noise::{noise_gpu_exact, noise_image_on_gpu, noise_on_gpu};
// The CPU grid lives in the model; re-exported beside the GPU one it is checked against.
pub use crate::model::{noise_on_cpu, noise_on_cpu_with, noise_rows_on_cpu, NOISE_MAX_VOXELS};
pub use noise_rows::GpuNoiseRows;
// For `ashlar bench noise`'s GPU baseline.
pub use noise::fill_on_gpu;
pub use png::{encode as encode_png, write_png};
pub use shaders::embedded_spirv;
pub use solid::frame_of as solid_frame_of;
pub use renderer::{render, Frame, Prepared, PreparedScene, RenderOptions, Renderer, Timings};
pub use target::{HostDepth, HostTarget, Target, COLOR_FORMAT, DEPTH_FORMAT};
pub use uniforms::ObjectPush;
pub use upload::used_unit_counts;
