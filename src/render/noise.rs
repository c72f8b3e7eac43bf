//! The seed's fractal value noise over a grid, on the GPU (`shaders/noise.comp`) and on the CPU
//! (`model::noise`, in f64), with identical arguments and layouts so that a caller (the
//! `ashlar noise` CLI, the tests) can swap one for the other.
//!
//! A grid is `size` = [W, H, D] samples, x fastest: sample (i, j, k) sits at
//! `origin + (i, j, k) · scale` and is at index `i + W·(j + H·k)`.
//!
//! Large coordinates: with an integer lacunarity the noise is periodic with the period n in
//! every octave, so the origin is reduced modulo n in f64 before anything else. The GPU then
//! receives it, and the scale, as an integer cell (mod n) plus a 64-bit fixed-point fraction, and
//! the shader keeps each octave's coordinate in that form, exactly (see `shaders/noise.glsl`).
//! Only the fraction inside one cell ever becomes an f32, so noise at 1e9 + x matches noise at
//! (1e9 mod n) + x, and the GPU is as precise as the f64 reference at any coordinate.
//! A non-integer lacunarity has no such form ([`noise_gpu_exact`] says which case applies): the
//! GPU then evaluates in plain f32, accurate near the origin only.

use ash::vk;
use bytemuck::{Pod, Zeroable};
use gpu_allocator::MemoryLocation;

use super::shaders;
use crate::gpu::descriptors::{write_buffer, DescriptorPool};
use crate::gpu::{record_buffer_barrier, BufferAccess};
use crate::gpu::{Buffer, Context, GpuError};
use crate::model::noise::{Interp, Noise};
use crate::{Error, Result};

/// The most samples one grid may have: 4096³.
pub const NOISE_MAX_VOXELS: u64 = 4096 * 4096 * 4096;

/// Invocations per workgroup (the shader's `local_size_x`).
const LOCAL: u32 = 64;

/// Whether [`noise_on_gpu`] computes `noise` exactly as the CPU does, to f32 rounding at any
/// coordinate: true for an integer lacunarity from 1 to 2³² − 1 (the shader multiplies the
/// 32-bit fixed-point fraction by it). Otherwise the GPU evaluates in plain f32: close to the
/// CPU near the origin (within ~1e-4 for small grids), increasingly wrong far from it, and a
/// caller that needs far coordinates should use [`noise_on_cpu`].
pub fn noise_gpu_exact(noise: &Noise) -> bool {
    let l = noise.lacunarity;
    l.fract() == 0.0 && (1.0..=u32::MAX as f64).contains(&l)
}

/// The fractal noise of a `size` grid starting at `origin` with spacing `scale`, in f64 on the
/// CPU (spread over the available cores), as f32 in x-fastest order.
///
/// With an integer lacunarity the origin is first reduced modulo the period in f64 (exact:
/// `rem_euclid` is), then sample (i, j, k) is `origin mod n + (i, j, k) · scale` in f64. A
/// non-integer lacunarity makes the octaves' periods differ, so there the origin is used as is.
///
/// Errors name the parameter: a `noise` that fails [`Noise::check`], a `size` with a zero or
/// above [`NOISE_MAX_VOXELS`] (or too large to allocate), a non-finite `origin` or `scale`.
pub fn noise_on_cpu(noise: &Noise, size: [u32; 3], origin: [f64; 3], scale: f64) -> Result<Vec<f32>> {
    let total = check_grid(noise, size, origin, scale)?;
    let mut out: Vec<f32> = Vec::new();
    out.try_reserve_exact(total as usize)
        .map_err(|_| Error::Usage(format!("`size` {}: {} bytes cannot be allocated", show(size), total * 4)))?;
    out.resize(total as usize, 0.0);
    let n = noise.period as f64;
    let base = if noise.lacunarity.fract() == 0.0 { origin.map(|o| o.rem_euclid(n)) } else { origin };
    let w = size[0] as usize;
    let rows = out.len() / w;
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get()).min(rows).max(1);
    let per = rows.div_ceil(threads);
    // Each sample is independent, so splitting the rows between threads changes no value.
    std::thread::scope(|s| {
        for (c, chunk) in out.chunks_mut(per * w).enumerate() {
            s.spawn(move || {
                for (r, row) in chunk.chunks_mut(w).enumerate() {
                    let row_index = (c * per + r) as u64;
                    let j = (row_index % size[1] as u64) as f64;
                    let k = (row_index / size[1] as u64) as f64;
                    for (i, v) in row.iter_mut().enumerate() {
                        let p = [base[0] + i as f64 * scale, base[1] + j * scale, base[2] + k * scale];
                        *v = noise.fractal(p) as f32;
                    }
                }
            });
        }
    });
    Ok(out)
}

/// The same grid as [`noise_on_cpu`] (same arguments, same layout), computed on `ctx`'s device
/// in one submit and read back. See [`noise_gpu_exact`] for when it matches the CPU at any
/// coordinate (integer lacunarity: within ~1e-6 anywhere) and when it is plain f32.
///
/// Errors name the parameter, as [`noise_on_cpu`]'s, and also a `size` whose buffer exceeds the
/// device's `maxStorageBufferRange` ([`GpuError::Unsupported`], exit 2 in the CLI).
pub fn noise_on_gpu(ctx: &Context, noise: &Noise, size: [u32; 3], origin: [f64; 3], scale: f64) -> Result<Vec<f32>> {
    let total = check_grid(noise, size, origin, scale)?;
    let device = ctx.device();
    let limits = device.limits();
    let bytes = total * 4;
    if bytes > limits.max_storage_buffer_range as u64 {
        return Err(GpuError::Unsupported(format!(
            "`size` {}: {bytes} bytes of f32 exceed this device's maxStorageBufferRange of {} bytes",
            show(size),
            limits.max_storage_buffer_range
        ))
        .into());
    }
    // Spread the workgroups over x and y: a long 1D grid needs more than the 65,535 groups one
    // dimension is guaranteed.
    let groups = total.div_ceil(LOCAL as u64);
    let max = limits.max_compute_work_group_count;
    let gx = groups.min(max[0] as u64);
    let gy = groups.div_ceil(gx);
    if gy > max[1] as u64 {
        return Err(GpuError::Unsupported(format!("`size` {}: needs {gx}x{gy} workgroups, above this device's maxComputeWorkGroupCount", show(size))).into());
    }
    let gx = gx as u32;
    let push = push(noise, size, origin, scale, gx * LOCAL);

    let pipeline = shaders::compute(ctx, "noise.comp", "ashlar noise")?;
    pipeline.layout.expect_push_constant(std::mem::size_of::<Push>())?;
    let buffer = Buffer::new(device, "ashlar noise values", bytes, vk::BufferUsageFlags::STORAGE_BUFFER, MemoryLocation::GpuToCpu)?;
    let pool = DescriptorPool::new(device, &pipeline.layout, &[(0, 1)])?;
    let set = pool.allocate(&pipeline.layout, 0)?;
    write_buffer(device, set, 0, vk::DescriptorType::STORAGE_BUFFER, buffer.raw(), 0, bytes);
    device.one_shot(|cmd| {
        // SAFETY: `one_shot` hands a recording command buffer outside a render pass and waits for
        // it before returning; the set, its buffer and the pipeline live past that.
        unsafe { pipeline.dispatch(cmd, &[set], bytemuck::bytes_of(&push), [gx * LOCAL, gy as u32, 1], [LOCAL, 1, 1]) };
        // SAFETY: `cmd` is recording outside a render pass; the buffer outlives the wait.
        unsafe { record_buffer_barrier(device, cmd, buffer.raw(), vk::WHOLE_SIZE, BufferAccess::COMPUTE_WRITE, BufferAccess::HOST_READ) };
        Ok(())
    })?;
    let mapped = buffer.mapped().ok_or_else(|| GpuError::Config("the noise buffer is not host-visible".into()))?;
    let values = mapped[..bytes as usize].chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    // Drop order: the set's pool, then the buffer it points at, then the pipeline.
    drop(pool);
    drop(buffer);
    drop(pipeline);
    Ok(values)
}

/// Checks what both paths need, naming the parameter; returns the sample count.
fn check_grid(noise: &Noise, size: [u32; 3], origin: [f64; 3], scale: f64) -> Result<u64> {
    noise.check().map_err(Error::Usage)?;
    if size.contains(&0) {
        return Err(Error::Usage(format!("`size` must be at least 1 in every axis, got {}", show(size))));
    }
    let total = size.iter().map(|&s| s as u64).product::<u64>();
    if total > NOISE_MAX_VOXELS {
        return Err(Error::Usage(format!("`size` {} is {total} samples, above the limit of 4096³ = {NOISE_MAX_VOXELS}", show(size))));
    }
    if !origin.iter().all(|o| o.is_finite()) {
        return Err(Error::Usage(format!("`origin` must be finite, got {origin:?}")));
    }
    if !scale.is_finite() {
        return Err(Error::Usage(format!("`scale` must be finite, got {scale}")));
    }
    Ok(total)
}

fn show(size: [u32; 3]) -> String {
    format!("{}x{}x{}", size[0], size[1], size[2])
}

/// `noise.comp`'s push-constant block, field for field (each a 16-byte vector).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Push {
    grid: [u32; 4],
    params: [u32; 4],
    origin_i: [u32; 4],
    origin_hi: [u32; 4],
    origin_lo: [u32; 4],
    lac: [u32; 4],
    plain: [f32; 4],
    plain2: [f32; 4],
}

/// `x` as (floor(x) mod n, the fraction x − floor(x) as 64-bit fixed point). floor and fmod of
/// an integer are exact in f64, and so is x − floor(x) but for a tiny negative x, where it
/// rounds to 1, which carries into the cell. `as u64` truncates below 2^-64 (the f64 fraction of
/// a value below 2^53 has no bits there unless it is below 2^-11) and saturates at 2^64 − 1.
fn split(x: f64, n: u32) -> (u32, u64) {
    let fl = x.floor();
    let cell = fl.rem_euclid(n as f64) as u32;
    let f = x - fl;
    let (cell, f) = if f >= 1.0 { ((cell + 1) % n, f - 1.0) } else { (cell, f) };
    (cell, (f * 18_446_744_073_709_551_616.0) as u64)
}

fn push(noise: &Noise, size: [u32; 3], origin: [f64; 3], scale: f64, row: u32) -> Push {
    let n = noise.period;
    let interp = match noise.interp {
        Interp::Linear => 0,
        Interp::Cosine => 1,
        Interp::Smoothstep => 2,
        Interp::Quintic => 3,
    };
    let exact = noise_gpu_exact(noise);
    let mut p = Push {
        grid: [size[0], size[1], size[2], row],
        params: [n, noise.octaves, noise.seed, noise.dims | interp << 2 | (exact as u32) << 4],
        // The fallback reads the whole origin in f32: reducing it mod n would change the noise,
        // as the octaves' periods n / Lᵏ do not divide n.
        plain: [origin[0] as f32, origin[1] as f32, origin[2] as f32, scale as f32],
        plain2: [noise.gain as f32, noise.lacunarity as f32, 0.0, 0.0],
        ..Push::zeroed()
    };
    if !exact {
        return p;
    }
    let lac = noise.lacunarity as u32;
    p.lac = [lac, lac % n, 0, 0];
    // The origin's cell is reduced mod n in f64, before any f32 could lose it, and its fraction
    // travels in 64-bit fixed point (see shaders/noise.glsl for why not f32). The scale likewise:
    // idx · scale ≡ idx · (scale mod n) (mod n) for an integer idx, so its integer part travels
    // mod n, in the w components.
    for (a, &o) in origin.iter().chain([&scale]).enumerate() {
        let (cell, fixed) = split(o, n);
        p.origin_i[a] = cell;
        p.origin_hi[a] = (fixed >> 32) as u32;
        p.origin_lo[a] = fixed as u32;
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_reduces_exactly_and_carries() {
        const HALF: u64 = 1 << 63;
        assert_eq!(split(1e9 + 0.25, 16), ((1_000_000_000u64 % 16) as u32, HALF / 2));
        assert_eq!(split(-0.25, 16), (15, HALF + HALF / 2));
        assert_eq!(split(-1e-20, 16), (0, 0), "a fraction rounding to 1 carries");
        assert_eq!(split(-33.5, 16), (14, HALF));
        assert_eq!(split(0.1, 16).1, (0.1f64 * 2f64.powi(64)) as u64);
        assert!(noise_gpu_exact(&Noise::new(2, 8, Interp::Linear)));
        assert!(!noise_gpu_exact(&Noise { lacunarity: 1.9, ..Noise::new(2, 8, Interp::Linear) }));
    }
}
