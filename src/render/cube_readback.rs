//! Making an environment's cube on its own and reading every face of every level back: what
//! `ashlar cubemap` writes, what the seam tests measure and what the benchmarks time.

use std::time::{Duration, Instant};

use super::cube::HDR_FORMAT;
use super::environment::{stage_cube, CubeMade, CubeOptions};
use super::renderer::Renderer;
use crate::gpu::mips_cpu::{self, Encoding};
use crate::gpu::{Readback, Staging};
use crate::model::cubemap::CubeFaces;
use crate::model::Environment;
use crate::Result;

/// A cube read back: its faces per level, as the GPU held them.
#[derive(Clone, Debug)]
pub struct CubeReadback {
    /// Level 0 first.
    pub levels: Vec<CubeLevel>,
    /// Whether the source was HDR (write EXR) or 8-bit (write sRGB PNG).
    pub hdr: bool,
    /// How level 0 was made.
    pub made: CubeMade,
    /// From staging to the end of the submit: conversion (GPU or CPU) and the chain.
    pub time: Duration,
}

/// One level of a baked cube: each face's texel bytes as read back (8-bit sRGB or half
/// floats: a quarter or half of linear f32's), decoded on demand, so a writer can hold one
/// face in f32 at a time rather than all six.
#[derive(Clone, Debug)]
pub struct CubeLevel {
    /// Texels per side.
    pub size: u32,
    /// How the bytes encode colour.
    pub encoding: Encoding,
    /// `size`² RGBA texels per face, in layer order, top row first.
    pub bytes: [Vec<u8>; 6],
}

impl CubeLevel {
    /// Face `layer` in linear RGBA f32.
    pub fn face(&self, layer: usize) -> Vec<f32> {
        mips_cpu::decode(&self.bytes[layer], self.encoding)
    }

    /// Every face in linear RGBA f32.
    pub fn faces(&self) -> CubeFaces {
        CubeFaces { size: self.size, faces: std::array::from_fn(|l| self.face(l)) }
    }
}

impl Renderer<'_> {
    /// Makes `env`'s cube with `options` and reads back level 0 or, with `all_levels`, every
    /// level. `env` must have been decoded ([`Environment::decode`]).
    pub fn read_cube(&self, env: &Environment, options: &CubeOptions, all_levels: bool) -> Result<CubeReadback> {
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
        let (size0, hdr, made) = (cube.size(), cube.hdr, cube.made);
        // The image goes before the bytes are copied out (on lavapipe it is host memory).
        drop(cube);
        // Each readback is freed as soon as its bytes are copied out: the host holds the
        // cube's bytes about once, not twice (on lavapipe the readbacks are host memory too).
        let mut levels = Vec::new();
        let mut reads = reads.into_iter();
        for level in 0..count {
            let size = (size0 >> level).max(1);
            let mut bytes: [Vec<u8>; 6] = Default::default();
            for face in bytes.iter_mut() {
                let r = reads.next().expect("six readbacks a level");
                *face = r.bytes()?;
            }
            levels.push(CubeLevel { size, encoding: enc, bytes });
        }
        Ok(CubeReadback { levels, hdr, made, time })
    }
}
