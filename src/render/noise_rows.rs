//! The noise grid on the GPU a band of rows at a time (`shaders/noise.comp`), into one reused
//! host-visible buffer: the same bits as the whole grid in one dispatch (each band only says
//! which rows its invocations compute), so a grid larger than memory or than the device's
//! `maxStorageBufferRange` streams from the GPU as it does from the CPU.

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::noise_push::{push, LOCAL};
use crate::model::noise_grid::{check_grid, show};
use super::shaders;
use crate::model::NoiseGridError;
use crate::gpu::compute::ComputePipeline;
use crate::gpu::descriptors::{write_buffer, DescriptorPool};
use crate::gpu::{record_buffer_barrier, Buffer, BufferAccess, Context, Device, GpuError};
use crate::model::noise::Noise;
use crate::Result;

/// What the shader computes.
enum Shader {
    /// `noise.comp`, with its push constants but for the band.
    Noise(super::noise_push::Push),
    /// `noise_fill.comp`, the benchmark's trivial baseline: whole grids only.
    Fill,
}

/// A grid's rows (a row is W samples; row r is y = r mod H, z = r div H) computed on the GPU a
/// band at a time: the pipeline, the buffer and its set are made once.
pub struct GpuNoiseRows<'c> {
    device: &'c Device,
    shader: Shader,
    size: [u32; 3],
    /// Rows a band holds at most.
    band: u64,
    /// Workgroups over x and y for a full band, and the invocations per dispatch row.
    groups: [u32; 2],
    // Drop order: the set's pool, then the buffer it points at, then the pipeline.
    _pool: DescriptorPool,
    set: vk::DescriptorSet,
    buffer: Buffer,
    pipeline: ComputePipeline,
}

impl<'c> GpuNoiseRows<'c> {
    /// Rows of [`super::noise_on_gpu`]'s grid (same arguments), `band_rows` at a time at most.
    /// Errors name the parameter, as `noise_on_gpu`'s, and a band whose buffer exceeds the
    /// device's `maxStorageBufferRange` or workgroup counts.
    pub fn new(ctx: &'c Context, noise: &Noise, size: [u32; 3], origin: [f64; 3], scale: f64, band_rows: u64) -> Result<Self> {
        check_grid(noise, size, origin, scale)?;
        Self::with(ctx, Shader::Noise(push(noise, size, origin, scale, 0)), shaders::Shader::Noise, "ashlar noise", size, band_rows)
    }

    /// `noise_fill.comp` over the whole `size` grid in one band.
    pub(crate) fn fill(ctx: &'c Context, size: [u32; 3]) -> Result<Self> {
        check_grid(&Noise::new(1, 1, crate::model::noise::Interp::Linear), size, [0.0; 3], 1.0)?;
        Self::with(ctx, Shader::Fill, shaders::Shader::NoiseFill, "ashlar noise fill", size, size[1] as u64 * size[2] as u64)
    }

    fn with(ctx: &'c Context, shader: Shader, file: shaders::Shader, name: &str, size: [u32; 3], band_rows: u64) -> Result<Self> {
        let device = ctx.device();
        let limits = device.limits();
        let rows = size[1] as u64 * size[2] as u64;
        let band = band_rows.clamp(1, rows);
        let samples = band * size[0] as u64;
        let bytes = samples * 4;
        if bytes > limits.max_storage_buffer_range as u64 {
            let m = format!("`size` {}: {bytes} bytes of f32 exceed this device's maxStorageBufferRange of {} bytes", show(size), limits.max_storage_buffer_range);
            return Err(GpuError::Unsupported(m).into());
        }
        // Spread the workgroups over x and y: a long 1D grid needs more than the 65,535 groups
        // one dimension is guaranteed.
        let groups = samples.div_ceil(LOCAL as u64);
        let max = limits.max_compute_work_group_count;
        let gx = groups.min(max[0] as u64);
        let gy = groups.div_ceil(gx);
        if gy > max[1] as u64 {
            return Err(GpuError::Unsupported(format!("`size` {}: needs {gx}x{gy} workgroups, above this device's maxComputeWorkGroupCount", show(size))).into());
        }
        let pipeline = shaders::compute(ctx, file, name)?;
        let push_len = match shader {
            Shader::Noise(_) => std::mem::size_of::<super::noise_push::Push>(),
            Shader::Fill => 16,
        };
        pipeline.layout.expect_push_constant(push_len)?;
        let buffer = Buffer::new(device, &format!("{name} values"), bytes, vk::BufferUsageFlags::STORAGE_BUFFER, MemoryLocation::GpuToCpu)?;
        let pool = DescriptorPool::new(device, &pipeline.layout, &[(0, 1)])?;
        let set = pool.allocate(&pipeline.layout, 0)?;
        write_buffer(device, set, 0, vk::DescriptorType::STORAGE_BUFFER, buffer.raw(), 0, bytes);
        Ok(Self { device, shader, size, band, groups: [gx as u32, gy as u32], _pool: pool, set, buffer, pipeline })
    }

    /// Rows a band holds at most.
    pub fn band_rows(&self) -> u64 {
        self.band
    }

    /// Computes rows `first_row..first_row + n` (n ≤ [`GpuNoiseRows::band_rows`]) in one submit
    /// and returns them, x fastest, from the mapped buffer (valid until the next call).
    pub fn rows(&mut self, first_row: u64, n: u64) -> Result<&[f32]> {
        let rows = self.size[1] as u64 * self.size[2] as u64;
        if n > self.band || first_row + n > rows {
            return Err(NoiseGridError::RowsPastBand { first_row, end: first_row + n, size: self.size, band: self.band }.into());
        }
        let row_invocations = self.groups[0] * LOCAL;
        let push: Vec<u8> = match &self.shader {
            Shader::Noise(p) => {
                let mut p = *p;
                p.grid[3] = row_invocations;
                // Rows are below H·D ≤ 2^32 (each of H and D is a u32 and the grid ≤ 4096³).
                p.lac[2] = first_row as u32;
                p.lac[3] = n as u32;
                bytemuck::bytes_of(&p).to_vec()
            }
            Shader::Fill => bytemuck::bytes_of(&[self.size[0], self.size[1], self.size[2], row_invocations]).to_vec(),
        };
        let (device, buffer) = (self.device, self.buffer.raw());
        let (pipeline, set, gy) = (&self.pipeline, self.set, self.groups[1]);
        device.one_shot(|cmd| {
            // SAFETY: `one_shot` hands a recording command buffer outside a render pass and
            // waits for it before returning; the set, its buffer and the pipeline live past that.
            unsafe { pipeline.dispatch(cmd, &[set], &push, [row_invocations, gy, 1], [LOCAL, 1, 1]) };
            // SAFETY: `cmd` is recording outside a render pass; the buffer outlives the wait.
            unsafe { record_buffer_barrier(device, cmd, buffer, vk::WHOLE_SIZE, BufferAccess::COMPUTE_WRITE, BufferAccess::HOST_READ) };
            Ok(())
        })?;
        let mapped = self.buffer.mapped().ok_or_else(|| GpuError::NotHostVisible { what: "the noise buffer" })?;
        let len = (n * self.size[0] as u64) as usize;
        // Mapped memory is aligned to minMemoryMapAlignment (at least 64 bytes).
        // Mapped memory is aligned to minMemoryMapAlignment, so the cast cannot fail on alignment.
        bytemuck::try_cast_slice::<u8, f32>(&mapped[..len * 4]).map_err(|_| GpuError::NotHostVisible { what: "the noise buffer (as aligned f32s)" }.into())
    }
}
