//! The seed's fractal value noise over a grid, on the CPU: f64 throughout, spread over the
//! available cores (each sample is independent, so the split changes no value). The GPU
//! computes the same grid in `render::noise`, checked by the same `check_grid`.

use super::noise::Noise;
use crate::Result;

/// The most samples one grid may have: 4096³.
pub const NOISE_MAX_VOXELS: u64 = 4096 * 4096 * 4096;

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
    noise_on_cpu_with(noise, size, origin, scale, &crate::asset::Progress::none())
}

/// As [`noise_on_cpu`], reporting rows done to `progress` (octaves × samples lookups, about
/// 140 ns each for 2D quintic on one core of this 2-core machine).
pub fn noise_on_cpu_with(noise: &Noise, size: [u32; 3], origin: [f64; 3], scale: f64, progress: &crate::asset::Progress) -> Result<Vec<f32>> {
    let total = check_grid(noise, size, origin, scale)?;
    let mut out: Vec<f32> = Vec::new();
    out.try_reserve_exact(total as usize)
        .map_err(|_| NoiseGridError::Allocation { size, bytes: total * 4 })?;
    out.resize(total as usize, 0.0);
    let rows = total / size[0] as u64;
    fill_rows(noise, size, origin, scale, 0, &mut out, &|d| progress.report("noise rows", d, rows));
    Ok(out)
}

/// Rows `first_row..` of [`noise_on_cpu`]'s grid (a row is W samples; row r is y = r mod H,
/// z = r div H) into `out`, whose length is a whole number of rows: the same values, so a
/// caller can stream a grid too large to hold. `done` gets the rows finished so far, counted
/// from `first_row`'s start of the grid.
pub fn noise_rows_on_cpu(noise: &Noise, size: [u32; 3], origin: [f64; 3], scale: f64, first_row: u64, out: &mut [f32], done: &(dyn Fn(u64) + Sync)) -> Result<()> {
    let total = check_grid(noise, size, origin, scale)?;
    let w = size[0] as u64;
    if !(out.len() as u64).is_multiple_of(w) || first_row * w + out.len() as u64 > total {
        return Err(NoiseGridError::RowsOutside { first_row, samples: out.len() as u64, size }.into());
    }
    fill_rows(noise, size, origin, scale, first_row, out, &|d| done(first_row + d));
    Ok(())
}

/// Fills whole rows from `first_row`, split between the CPU's threads (each sample is
/// independent, so the split changes no value).
fn fill_rows(noise: &Noise, size: [u32; 3], origin: [f64; 3], scale: f64, first_row: u64, out: &mut [f32], done: &(dyn Fn(u64) + Sync)) {
    let n = noise.period as f64;
    let base = if noise.lacunarity.fract() == 0.0 { origin.map(|o| o.rem_euclid(n)) } else { origin };
    let w = size[0] as usize;
    let rows = out.len() / w;
    if rows == 0 {
        return;
    }
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get()).min(rows).max(1);
    let per = rows.div_ceil(threads);
    let finished = std::sync::atomic::AtomicU64::new(0);
    let finished = &finished;
    std::thread::scope(|s| {
        for (c, chunk) in out.chunks_mut(per * w).enumerate() {
            s.spawn(move || {
                for (r, row) in chunk.chunks_mut(w).enumerate() {
                    let row_index = first_row + (c * per + r) as u64;
                    let j = (row_index % size[1] as u64) as f64;
                    let k = (row_index / size[1] as u64) as f64;
                    for (i, v) in row.iter_mut().enumerate() {
                        let p = [base[0] + i as f64 * scale, base[1] + j * scale, base[2] + k * scale];
                        *v = noise.fractal(p) as f32;
                    }
                    done(finished.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
                }
            });
        }
    });
}

/// Checks what both paths need, naming the parameter; returns the sample count.
pub(crate) fn check_grid(noise: &Noise, size: [u32; 3], origin: [f64; 3], scale: f64) -> Result<u64> {
    noise.check().map_err(NoiseGridError::Noise)?;
    if size.contains(&0) {
        return Err(NoiseGridError::EmptySize { size }.into());
    }
    let total = size.iter().map(|&s| s as u64).product::<u64>();
    if total > NOISE_MAX_VOXELS {
        return Err(NoiseGridError::TooManySamples { size, total, limit: NOISE_MAX_VOXELS }.into());
    }
    if !origin.iter().all(|o| o.is_finite()) {
        return Err(NoiseGridError::Origin { origin }.into());
    }
    if !scale.is_finite() {
        return Err(NoiseGridError::Scale { scale }.into());
    }
    Ok(total)
}

/// A grid as `WxHxD`, the way the noise functions' messages name it.
pub(crate) fn show(size: [u32; 3]) -> String {
    format!("{}x{}x{}", size[0], size[1], size[2])
}

/// A noise grid out of range, naming the parameter.
#[derive(Debug, thiserror::Error)]
pub enum NoiseGridError {
    /// The noise's own parameters (octaves, period, …; `model::noise::Noise::check`).
    #[error("{0}")]
    Noise(String),
    /// A side of zero.
    #[error("`size` must be at least 1 in every axis, got {}", grid(.size))]
    EmptySize {
        /// The grid.
        size: [u32; 3],
    },
    /// More samples than the noise functions compute.
    #[error("`size` {} is {total} samples, above the limit of 4096³ = {limit}", grid(.size))]
    TooManySamples {
        /// The grid.
        size: [u32; 3],
        /// Its samples.
        total: u64,
        /// The limit.
        limit: u64,
    },
    /// A NaN or infinite origin.
    #[error("`origin` must be finite, got {origin:?}")]
    Origin {
        /// The origin given.
        origin: [f64; 3],
    },
    /// A NaN or infinite scale.
    #[error("`scale` must be finite, got {scale}")]
    Scale {
        /// The scale given.
        scale: f64,
    },
    /// The grid's f32s could not be allocated.
    #[error("`size` {}: {bytes} bytes cannot be allocated", grid(.size))]
    Allocation {
        /// The grid.
        size: [u32; 3],
        /// The bytes asked for.
        bytes: u64,
    },
    /// Rows asked of a grid that are not all in it (or not whole rows).
    #[error("noise rows {first_row}.. of {samples} samples: out of the {} grid", grid(.size))]
    RowsOutside {
        /// The first row.
        first_row: u64,
        /// The samples asked for.
        samples: u64,
        /// The grid.
        size: [u32; 3],
    },
    /// Rows asked of a GPU band that exceed it or the grid.
    #[error("noise rows {first_row}..{end} of a {} grid, bands of {band}", grid(.size))]
    RowsPastBand {
        /// The first row.
        first_row: u64,
        /// One past the last.
        end: u64,
        /// The grid.
        size: [u32; 3],
        /// Rows a band holds.
        band: u64,
    },
}

/// A grid as `WxHxD` for the messages above.
fn grid(size: &[u32; 3]) -> String {
    show(*size)
}
