//! Making an environment's cube on its own and reading every face of every level back: what
//! `ashlar cubemap` writes, what the seam tests measure and what the benchmarks time.

use std::time::{Duration, Instant};

use super::environment::{stage_cube, CubeMade, CubeOptions, HDR_FORMAT};
use super::renderer::Renderer;
use crate::gpu::mips_cpu::{self, Encoding};
use crate::gpu::{Readback, Staging};
use crate::model::cubemap::CubeFaces;
use crate::model::Environment;
use crate::Result;

/// A cube read back: linear RGBA faces per level.
#[derive(Clone, Debug)]
pub struct BakedCube {
    /// Level 0 first; each level's faces in layer order, top row first, linear light.
    pub levels: Vec<CubeFaces>,
    /// Whether the source was HDR (write EXR) or 8-bit (write sRGB PNG).
    pub hdr: bool,
    /// How level 0 was made.
    pub made: CubeMade,
    /// From staging to the end of the submit: conversion (GPU or CPU) and the chain.
    pub time: Duration,
}

impl Renderer<'_> {
    /// Makes `env`'s cube with `options` and reads back level 0 or, with `all_levels`, every
    /// level. `env` must have been decoded ([`Environment::decode`]).
    pub fn bake_cube(&self, env: &Environment, options: &CubeOptions, all_levels: bool) -> Result<BakedCube> {
        let device = self.context().device();
        let t = Instant::now();
        let mut staging = Staging::new(device);
        let cube = stage_cube(device, || self.converter(), self.samplers(), &mut staging, env, options)?;
        staging.finish()?;
        let time = t.elapsed();
        let image = &cube.texture.image;
        let (enc, texel) = match image.desc().format {
            HDR_FORMAT => (Encoding::Float16, 8),
            _ => (Encoding::Srgb8, 4),
        };
        let count = if all_levels { cube.levels() } else { 1 };
        // Every face of every level copied in one submit, not one submit and wait per face.
        let mut reads = Vec::new();
        for level in 0..count {
            for layer in 0..6 {
                reads.push(Readback::layer(device, image, level, layer, texel)?);
            }
        }
        device.one_shot(|cmd| {
            for r in &reads {
                // SAFETY: `one_shot` hands a recording buffer of this device and waits for it
                // while `image` and the readbacks are borrowed.
                unsafe { r.record(device, cmd, image) };
            }
            Ok(())
        })?;
        let mut levels = Vec::new();
        for (level, faces) in reads.chunks(6).enumerate() {
            let size = (cube.size() >> level).max(1);
            let mut out: [Vec<f32>; 6] = Default::default();
            for (face, r) in out.iter_mut().zip(faces) {
                *face = mips_cpu::decode(&r.bytes()?, enc);
            }
            levels.push(CubeFaces { size, faces: out });
        }
        Ok(BakedCube { levels, hdr: cube.hdr, made: cube.made, time })
    }
}
