//! `ashlar bench cubemap`: in one run, the equirectangular → six-face conversion by the GPU
//! compute pass against the CPU reference conversion (level 0 only, so the chain is left out),
//! and the cube's mip chain by blits against the CPU box chain, on HDR faces (RGBA16F, what a
//! converted environment is) and 8-bit faces (SRGB8, the test pattern).
//!
//! Every time is `Renderer::read_cube`'s: from staging to the end of the submit, readback
//! excluded. On lavapipe the "GPU" is llvmpipe's threads on the same CPU, so GPU against CPU
//! compares two ways of using the CPU there; the run says which device it measured.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::{median, ms, ratio};
use ashlar::gpu::{can_blit, Context, ContextOptions};
use ashlar::model::cubemap::equirect_to_cube;
use ashlar::model::{Environment, EnvironmentImage, EnvironmentSource};
use ashlar::render::{CubeMade, CubeOptions, Renderer, RenderOptions, HDR_FORMAT, LDR_FORMAT};
use crate::{Error, Result};

/// Options of `ashlar bench cubemap`.
#[derive(clap::Args, Debug, Clone)]
pub struct CubemapBenchArgs {
    /// Equirectangular source (default: the test assets' courtyard.exr)
    #[arg(long)]
    pub source: Option<PathBuf>,
    /// Face size of the cube
    #[arg(long, default_value_t = 512)]
    pub size: u32,
    /// Runs per measurement (the median is reported)
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// Device, as for `render`
    #[arg(long)]
    pub device: Option<String>,
}

/// Median bake time of `env` with `options` over `runs`, checking how level 0 was made.
fn bake(renderer: &Renderer, env: &Environment, options: CubeOptions, runs: usize, want: CubeMade) -> Result<Duration> {
    let mut times = Vec::new();
    for _ in 0..runs {
        let b = renderer.read_cube(env, &options, false)?;
        if b.made != want {
            return Err(Error::Usage(format!("expected the cube {want:?}, but it was {:?}; nothing to compare", b.made)));
        }
        times.push(b.time);
    }
    Ok(median(times))
}

/// The chain figures of one faces source: level 0 alone, with the blit chain, with the CPU chain.
fn chains(renderer: &Renderer, env: &Environment, runs: usize) -> Result<[Duration; 3]> {
    let opts = |mipmaps, cpu_mips| CubeOptions { cpu_conversion: false, cpu_mips, mipmaps };
    // One untimed run of each: first uses of the blit and copy paths are JIT-compiled.
    for o in [opts(false, false), opts(true, false), opts(true, true)] {
        renderer.read_cube(env, &o, false)?;
    }
    let mut all: [Vec<Duration>; 3] = Default::default();
    // Interleaved, so a slow spell of the machine falls on all three alike.
    for _ in 0..runs {
        for (i, o) in [opts(false, false), opts(true, false), opts(true, true)].into_iter().enumerate() {
            all[i].push(bake(renderer, env, o, 1, CubeMade::Uploaded)?);
        }
    }
    Ok(all.map(median))
}

fn print_chain(what: &str, blits: bool, [plain, blit, cpu]: [Duration; 3]) {
    let (b, c) = (blit.saturating_sub(plain), cpu.saturating_sub(plain));
    println!("   {what}{}", if blits { "" } else { " (the device cannot blit this format: both rows are the CPU chain)" });
    println!("     level 0 upload only (baseline) {:8.1} ms  1.00x", ms(plain));
    println!("     + blit chain (vkCmdBlitImage)  {:8.1} ms  {:5.2}x   chain alone {:.1} ms", ms(blit), ratio(blit, plain), ms(b));
    println!("     + CPU box chain                {:8.1} ms  {:5.2}x   chain alone {:.1} ms", ms(cpu), ratio(cpu, plain), ms(c));
    println!("     blit chain / CPU chain (chains alone): {:.2}x", ratio(b, c));
}

/// Runs the benchmark and prints its figures.
pub fn run(args: &CubemapBenchArgs) -> Result<()> {
    let runs = args.runs.max(1);
    let n = args.size.max(1);
    let ctx = Context::new(&ContextOptions { device: args.device.clone(), pipeline_cache: crate::settings::pipeline_cache_dir(), ..Default::default() })?;
    let device = ctx.device();
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let path = match &args.source {
        Some(p) => p.clone(),
        None => crate::fixtures::path("courtyard.exr")?,
    };
    let mut env = Environment::new(EnvironmentSource::Equirect(path.clone()));
    env.size = Some(n);
    env.decode(device.limits().max_image_dimension_cube, ashlar::model::MAX_SIZE)?;
    let Some(EnvironmentImage::Equirect { image, hdr }) = env.image.as_deref() else {
        return Err(Error::Usage(format!("{}: `bench cubemap` needs an equirectangular image", path.display())));
    };
    let name = path.file_name().map_or_else(|| path.display().to_string(), |f| f.to_string_lossy().into_owned());
    println!("ashlar bench cubemap: {name} ({}x{}) to 6x{n}², {runs} runs each (medians), on {}", image.width, image.height, ctx.adapter().name);
    if ctx.adapter().name.contains("llvmpipe") {
        println!("note: this device is lavapipe, so the \"GPU\" paths run on the CPU too (llvmpipe's threads); GPU/CPU compares two CPU paths");
    }

    // 1. Conversion, level 0 only. One untimed run each: the compute pipeline compiles (and
    // lavapipe JIT-compiles it) on first use.
    let level0 = |cpu_conversion| CubeOptions { cpu_conversion, cpu_mips: false, mipmaps: false };
    renderer.read_cube(&env, &level0(false), false)?;
    renderer.read_cube(&env, &level0(true), false)?;
    let (mut gpu, mut cpu, mut filter) = (Vec::new(), Vec::new(), Vec::new());
    let linear = match hdr {
        true => image.clone(),
        false => ashlar::model::cubemap::RgbaF32 {
            texels: image.texels.iter().enumerate().map(|(i, &v)| if i % 4 == 3 { v } else { ashlar::color::srgb_to_linear(v) }).collect(),
            ..image.clone()
        },
    };
    for _ in 0..runs {
        gpu.push(bake(&renderer, &env, level0(false), 1, CubeMade::GpuConverted)?);
        cpu.push(bake(&renderer, &env, level0(true), 1, CubeMade::CpuConverted)?);
        let t = Instant::now();
        std::hint::black_box(equirect_to_cube(std::hint::black_box(&linear), n));
        filter.push(t.elapsed());
    }
    let (gpu, cpu, filter) = (median(gpu), median(cpu), median(filter));
    println!("\n1. equirectangular to cube, level 0 only (source upload or face upload included)");
    println!("   CPU reference conversion (baseline) {:8.1} ms  1.00x   (its conversion alone {:.1} ms)", ms(cpu), ms(filter));
    println!("   GPU compute pass                    {:8.1} ms  {:5.2}x", ms(gpu), ratio(gpu, cpu));
    println!("   GPU / CPU: {:.2}x ({:.1}x faster)", ratio(gpu, cpu), ratio(cpu, gpu));

    // 2. Chains, on faces sources: the converted cube's own faces (HDR) and the test pattern.
    let faces = renderer.read_cube(&env, &level0(false), false)?.levels.remove(0).faces();
    // Decoded faces stand in for files; the source only names the cube in labels.
    let mut hdr_faces = Environment::new(EnvironmentSource::TestPattern(n));
    hdr_faces.image = Some(Arc::new(EnvironmentImage::Faces(ashlar::model::FaceBytes::from_f32(&faces, true))));
    let mut pattern = Environment::new(EnvironmentSource::TestPattern(n));
    pattern.decode(device.limits().max_image_dimension_cube, ashlar::model::MAX_SIZE)?;
    println!("\n2. cube mip chain, all six layers per level (upload included)");
    print_chain(&format!("RGBA16F faces ({name} converted)"), can_blit(device, HDR_FORMAT), chains(&renderer, &hdr_faces, runs)?);
    print_chain("SRGB8 faces (test pattern)", can_blit(device, LDR_FORMAT), chains(&renderer, &pattern, runs)?);
    Ok(())
}
