//! Issue 12 §1 on the GPU: `shaders/noise.comp` against the f64 reference `model::noise`, far
//! coordinates, the seed's properties on GPU values, and bad grids named; the same noise
//! rendered into an R32_SFLOAT storage image (2D and 3D) and read back. Run under the
//! validation layer (scripts/test); every test ends with `common::finish`.

use crate::common;

use ashlar::gpu::{Context, ShaderCompiler};
use ashlar::model::noise::{Interp, Noise};
use ashlar::{noise_gpu_exact, noise_image_on_gpu, noise_on_cpu, noise_on_gpu};

const ALL: [Interp; 4] = [Interp::Linear, Interp::Cosine, Interp::Smoothstep, Interp::Quintic];

fn grid(dims: u32) -> [u32; 3] {
    match dims {
        1 => [64, 1, 1],
        2 => [12, 10, 1],
        _ => [6, 5, 4],
    }
}

fn max_diff(a: &[f32], b: &[f32]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (*x as f64 - *y as f64).abs()).fold(0.0, f64::max)
}

/// Every interpolation × dims 1-3 × octaves 1, 5, 16, for two lacunarity/gain/period sets,
/// GPU against CPU within 1e-6; returns the largest difference seen.
fn gpu_matches_cpu(ctx: &Context, label: &str) -> f64 {
    let mut worst = 0.0f64;
    for (lacunarity, gain, period, origin, scale) in [(2.0, 0.5, 8, [-3.7, 2.2, 5.1], 0.173), (3.0, 0.6, 13, [101.3, -7.77, 0.05], 0.391)] {
        for interp in ALL {
            for dims in 1..=3 {
                for octaves in [1, 5, 16] {
                    let seed = dims * 101 + octaves * 7 + interp as u32;
                    let noise = Noise { octaves, seed, lacunarity, gain, ..Noise::new(dims, period, interp) };
                    let size = grid(dims);
                    let cpu = noise_on_cpu(&noise, size, origin, scale).unwrap();
                    let gpu = noise_on_gpu(ctx, &noise, size, origin, scale).unwrap();
                    let d = max_diff(&gpu, &cpu);
                    eprintln!("{label}: L={lacunarity} n={period} {interp:?} {dims}D octaves {octaves}: max |gpu - cpu| = {d:.3e}");
                    assert!(d < 1e-6, "{label}: {interp:?} {dims}D octaves {octaves}: {d}");
                    assert!(gpu.iter().all(|v| (0.0..=1.0).contains(v)), "values in [0, 1]");
                    worst = worst.max(d);
                }
            }
        }
    }
    eprintln!("{label}: worst max |gpu - cpu| = {worst:.3e}");
    worst
}

#[test]
fn gpu_matches_the_cpu_reference() {
    let ctx = common::context(None);
    gpu_matches_cpu(&ctx, "glslang");
    common::finish(ctx);
}

#[test]
fn naga_compiled_noise_matches_too() {
    let ctx = common::context(Some(ShaderCompiler::Naga));
    gpu_matches_cpu(&ctx, "naga");
    common::finish(ctx);
}

#[test]
fn far_coordinates_give_the_noise_of_their_remainder_on_gpu() {
    let ctx = common::context(None);
    let n = 16i64;
    for (dims, octaves, interp) in [(3, 8, Interp::Quintic), (1, 16, Interp::Cosine), (2, 5, Interp::Linear)] {
        let noise = Noise { octaves, seed: 11, ..Noise::new(dims, n as u32, interp) };
        for far in [10_000_000i64, 1_000_000_000, -10_000_000, -1_000_000_000, 123_456_789] {
            // The remainders by integer arithmetic, independent of any f64 reduction.
            let axes = [far, far / 2 + 3, -far];
            let fractions = [0.25, 0.5, 0.125];
            let origin = [0, 1, 2].map(|a| axes[a] as f64 + fractions[a]);
            let near = [0, 1, 2].map(|a| axes[a].rem_euclid(n) as f64 + fractions[a]);
            let size = grid(dims);
            let gpu_far = noise_on_gpu(&ctx, &noise, size, origin, 0.37).unwrap();
            let gpu_near = noise_on_gpu(&ctx, &noise, size, near, 0.37).unwrap();
            let cpu_far = noise_on_cpu(&noise, size, origin, 0.37).unwrap();
            let d = max_diff(&gpu_far, &gpu_near);
            let dc = max_diff(&gpu_far, &cpu_far);
            eprintln!("{dims}D {interp:?} octaves {octaves} at {far}: |gpu(far) - gpu(near)| = {d:.3e}, |gpu(far) - cpu(far)| = {dc:.3e}");
            assert!(d < 1e-5 && dc < 1e-5, "{dims}D at {far}: {d} / {dc}");
        }
    }
    common::finish(ctx);
}

#[test]
fn gpu_values_have_the_seeds_properties() {
    let ctx = common::context(None);
    for interp in ALL {
        for dims in 1..=3u32 {
            // g(i) = rand(i) at lattice points: one octave, scale 1, from an origin that is a
            // whole number of periods away (so the reduction is exercised too).
            let n = 8u32;
            let noise = Noise { seed: 5 + dims, ..Noise::new(dims, n, interp) };
            let size = [0, 1, 2].map(|a| if a < dims { n } else { 1 });
            let origin = [0, 1, 2].map(|a| if a < dims { -3.0 * n as f64 } else { 0.0 });
            let v = noise_on_gpu(&ctx, &noise, size, origin, 1.0).unwrap();
            for (idx, got) in v.iter().enumerate() {
                let i = idx as u32;
                let at = [i % size[0], (i / size[0]) % size[1], i / (size[0] * size[1])];
                assert_eq!(*got, noise.lattice(at) as f32, "{interp:?} {dims}D: g = rand at {at:?}");
            }

            // g(t + n) = g(t): a grid spanning two periods repeats, bit for bit (scale 1/4 is
            // exact in the shader's fixed point, so both halves reach the same cell state).
            let noise = Noise { octaves: 5, seed: 9, ..Noise::new(dims, 4, interp) };
            let size = [0, 1, 2].map(|a| if a < dims { 32 } else { 1 });
            let v = noise_on_gpu(&ctx, &noise, size, [-1.5, 0.75, 2.0], 0.25).unwrap();
            let at = |i: u32, j: u32, k: u32| v[(i + size[0] * (j + size[1] * k)) as usize];
            for k in 0..size[2] {
                for j in 0..size[1] {
                    for i in 0..size[0] {
                        let here = at(i, j, k);
                        assert!((0.0..=1.0).contains(&here));
                        if i + 16 < size[0] {
                            assert_eq!(here, at(i + 16, j, k), "{interp:?} {dims}D x period");
                        }
                        if j + 16 < size[1] {
                            assert_eq!(here, at(i, j + 16, k), "{interp:?} {dims}D y period");
                        }
                        if k + 16 < size[2] {
                            assert_eq!(here, at(i, j, k + 16), "{interp:?} {dims}D z period");
                        }
                    }
                }
            }
        }
        // Continuity: neighbours 1e-4 apart differ by at most 1e-4 times the steepest weight's
        // slope (1.875, quintic), plus f32 rounding.
        let noise = Noise { seed: 2, ..Noise::new(1, 8, interp) };
        let v = noise_on_gpu(&ctx, &noise, [4096, 1, 1], [3.9, 0.0, 0.0], 1e-4).unwrap();
        let jump = v.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0f32, f32::max);
        assert!(jump < 1.875e-4 + 1e-6, "{interp:?}: jump {jump}");
    }
    common::finish(ctx);
}

#[test]
fn a_non_integer_lacunarity_falls_back_to_plain_f32() {
    let ctx = common::context(None);
    let noise = Noise { octaves: 5, seed: 4, lacunarity: 1.5, ..Noise::new(2, 8, Interp::Smoothstep) };
    assert!(!noise_gpu_exact(&noise));
    assert!(noise_gpu_exact(&Noise { lacunarity: 3.0, ..noise }));
    let cpu = noise_on_cpu(&noise, [12, 10, 1], [-1.3, 2.6, 0.0], 0.173).unwrap();
    let gpu = noise_on_gpu(&ctx, &noise, [12, 10, 1], [-1.3, 2.6, 0.0], 0.173).unwrap();
    let d = max_diff(&gpu, &cpu);
    eprintln!("L=1.5 near the origin: max |gpu - cpu| = {d:.3e}");
    assert!(d < 1e-4, "{d}");
    common::finish(ctx);
}

#[test]
fn bad_grids_are_named() {
    let ctx = common::context(None);
    let ok = Noise::new(2, 8, Interp::Linear);
    let err = |r: ashlar::Result<Vec<f32>>| {
        let e = r.unwrap_err();
        // The grid is at fault, not the device: a variant a host can match on.
        assert!(matches!(e, ashlar::Error::Render(ashlar::RenderError::NoiseGrid(_)) | ashlar::Error::Gpu(ashlar::GpuError::Unsupported(_))), "{e:?}");
        e.to_string()
    };
    for gpu in [false, true] {
        let run = |noise: &Noise, size: [u32; 3], origin: [f64; 3], scale: f64| {
            if gpu { noise_on_gpu(&ctx, noise, size, origin, scale) } else { noise_on_cpu(noise, size, origin, scale) }
        };
        assert!(err(run(&ok, [0, 4, 1], [0.0; 3], 1.0)).contains("`size`"));
        assert!(err(run(&ok, [4097, 4096, 4096], [0.0; 3], 1.0)).contains("4096³"));
        assert!(err(run(&Noise { period: 0, ..ok }, [4, 4, 1], [0.0; 3], 1.0)).contains("period"));
        assert!(err(run(&Noise { octaves: 33, ..ok }, [4, 4, 1], [0.0; 3], 1.0)).contains("octaves"));
        assert!(err(run(&ok, [4, 4, 1], [f64::NAN, 0.0, 0.0], 1.0)).contains("`origin`"));
        assert!(err(run(&ok, [4, 4, 1], [0.0; 3], f64::INFINITY)).contains("`scale`"));
    }
    // 2³¹ samples are within 4096³ but their 8 GiB exceed any maxStorageBufferRange (a u32).
    let e = err(noise_on_gpu(&ctx, &ok, [2048, 2048, 512], [0.0; 3], 1.0));
    assert!(e.contains("`size`") && e.contains("maxStorageBufferRange"), "{e}");
    common::finish(ctx);
}

#[test]
fn the_cpu_grid_is_the_fractal_at_each_sample_x_fastest() {
    let noise = Noise { octaves: 4, seed: 8, ..Noise::new(3, 8, Interp::Cosine) };
    let (size, origin, scale) = ([5, 4, 3], [1e9 + 0.5, -2.25, 17.0], 0.3);
    let v = noise_on_cpu(&noise, size, origin, scale).unwrap();
    assert_eq!(v.len(), 60);
    let base = origin.map(|o| o.rem_euclid(8.0));
    for k in 0..3 {
        for j in 0..4 {
            for i in 0..5 {
                let p = [base[0] + i as f64 * scale, base[1] + j as f64 * scale, base[2] + k as f64 * scale];
                assert_eq!(v[i + 5 * (j + 4 * k)], noise.fractal(p) as f32);
            }
        }
    }
}

/// The test: noise rendered into an R32_SFLOAT image (2D for a 1D or 2D grid of one
/// slice, 3D otherwise) and read back equals the f64 reference within 1e-6, near the origin and
/// at 1e7 and ±1e9, for every interpolation, 1 to 16 octaves and two lacunarity/gain sets; and
/// it is the buffer path's grid bit for bit (both shaders call `noise_grid.glsl`'s one sample
/// function, and lavapipe compiles it alike). Returns the largest difference from the CPU.
fn image_matches_cpu_and_buffer(ctx: &Context, label: &str) -> f64 {
    let origins = [[-3.7, 2.2, 5.1], [1e7 + 0.25, -1e7 + 0.5, 1e7 + 0.125], [1e9 + 0.731, -1e9 + 0.25, 1e9 - 0.375]];
    let mut worst = 0.0f64;
    let mut case = 0usize;
    for (lacunarity, gain, period, scale) in [(2.0, 0.5, 8, 0.173), (3.0, 0.6, 13, 0.391)] {
        for interp in ALL {
            for (dims, size) in [(1, [64, 1, 1]), (2, [12, 10, 1]), (2, [5, 4, 3]), (3, [6, 5, 4]), (3, [9, 7, 1])] {
                for octaves in [1, 5, 16] {
                    // Every origin for every configuration would be 3x the submits; cycle them.
                    let origin = origins[case % origins.len()];
                    case += 1;
                    let seed = dims * 31 + octaves * 3 + interp as u32;
                    let noise = Noise { octaves, seed, lacunarity, gain, ..Noise::new(dims, period, interp) };
                    let cpu = noise_on_cpu(&noise, size, origin, scale).unwrap();
                    let image = noise_image_on_gpu(ctx, &noise, size, origin, scale).unwrap();
                    let buffer = noise_on_gpu(ctx, &noise, size, origin, scale).unwrap();
                    let d = max_diff(&image, &cpu);
                    let what = format!("{label}: L={lacunarity} n={period} {interp:?} {dims}D {size:?} octaves {octaves} at {:e}", origin[0]);
                    assert!(d < 1e-6, "{what}: max |image - cpu| = {d}");
                    let differing = image.iter().zip(&buffer).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
                    assert_eq!(differing, 0, "{what}: {differing} samples differ between the image and the buffer");
                    worst = worst.max(d);
                }
            }
        }
    }
    eprintln!("{label}: {case} grids, image = buffer bit for bit, worst max |image - cpu| = {worst:.3e}");
    worst
}

#[test]
fn noise_rendered_into_an_r32_image_matches_the_cpu_and_the_buffer() {
    let ctx = common::context(None);
    image_matches_cpu_and_buffer(&ctx, "glslang");
    common::finish(ctx);
}

/// A 2D image larger than one fill band (4M texels) is filled band by band, as noise
/// textures are: the same bits as the buffer's whole grid, band seams included.
#[test]
fn an_image_filled_in_bands_holds_the_bits_of_one_fill() {
    let ctx = common::context(None);
    let noise = Noise { octaves: 2, ..Noise::new(2, 8, Interp::Quintic) };
    let size = [1500, 2900, 1];
    let image = noise_image_on_gpu(&ctx, &noise, size, [3.5, -2.25, 0.0], 0.011).unwrap();
    let buffer = noise_on_gpu(&ctx, &noise, size, [3.5, -2.25, 0.0], 0.011).unwrap();
    assert!(image.len() > 1 << 22, "more than one band");
    if let Some(i) = image.iter().zip(&buffer).position(|(a, b)| a.to_bits() != b.to_bits()) {
        panic!("texel {i} (row {}): image {} vs buffer {}", i / 1500, image[i], buffer[i]);
    }
    common::finish(ctx);
}

#[test]
fn naga_compiled_image_noise_matches_too() {
    let ctx = common::context(Some(ShaderCompiler::Naga));
    image_matches_cpu_and_buffer(&ctx, "naga");
    common::finish(ctx);
}

#[test]
fn image_sizes_above_the_device_limits_are_named() {
    let ctx = common::context(None);
    let limits = *ctx.device().limits();
    let err = |noise: &Noise, size: [u32; 3]| {
        let e = noise_image_on_gpu(&ctx, noise, size, [0.0; 3], 1.0).unwrap_err();
        // The grid is at fault, not the device: a variant a host can match on.
        assert!(matches!(e, ashlar::Error::Render(ashlar::RenderError::NoiseGrid(_)) | ashlar::Error::Gpu(ashlar::GpuError::Unsupported(_))), "{e:?}");
        e.to_string()
    };
    let d3 = limits.max_image_dimension3_d;
    let e = err(&Noise::new(3, 8, Interp::Linear), [d3 + 1, 2, 2]);
    assert!(e.contains(&format!("`size` {}x2x2 exceeds this device's maxImageDimension3D of {d3}", d3 + 1)), "{e}");
    // A 2D grid of several slices is a 3D image too.
    let e = err(&Noise::new(2, 8, Interp::Linear), [2, 2, d3 + 1]);
    assert!(e.contains("maxImageDimension3D"), "{e}");
    let d2 = limits.max_image_dimension2_d;
    let e = err(&Noise::new(1, 8, Interp::Linear), [d2 + 1, 1, 1]);
    assert!(e.contains(&format!("`size` {}x1x1 exceeds this device's maxImageDimension2D of {d2}", d2 + 1)), "{e}");
    // The grid's own checks come first, as on the other paths.
    assert!(err(&Noise::new(2, 8, Interp::Linear), [0, 4, 1]).contains("`size`"));
    assert!(err(&Noise { octaves: 0, ..Noise::new(2, 8, Interp::Linear) }, [4, 4, 1]).contains("octaves"));
    eprintln!("maxImageDimension2D {d2}, maxImageDimension3D {d3}");
    common::finish(ctx);
}

#[test]
fn a_bad_grid_is_a_variant_naming_its_parameter() {
    use ashlar::{Error, NoiseGridError, RenderError};
    let noise = Noise::new(2, 8, Interp::Linear);
    let e = noise_on_cpu(&noise, [4, 4, 1], [f64::NAN, 0.0, 0.0], 1.0).unwrap_err();
    assert!(matches!(&e, Error::Render(RenderError::NoiseGrid(NoiseGridError::Origin { origin })) if origin[0].is_nan()), "{e:?}");
    let e = noise_on_cpu(&noise, [0, 4, 1], [0.0; 3], 1.0).unwrap_err();
    assert!(matches!(e, Error::Render(RenderError::NoiseGrid(NoiseGridError::EmptySize { size: [0, 4, 1] }))), "{e:?}");
    // What a person reads is unchanged.
    assert_eq!(e.to_string(), "`size` must be at least 1 in every axis, got 0x4x1");
}
