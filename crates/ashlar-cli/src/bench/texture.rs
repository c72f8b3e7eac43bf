//! `ashlar bench texture`: mip-chain generation for a large RGBA8 texture, the GPU blit chain
//! against the CPU box-filter chain, and upload throughput against a plain memcpy of the same
//! bytes, all in one run.

use std::time::{Duration, Instant};

use super::{median, ms, ratio};
use ashlar::gpu::mips_cpu::{self, Encoding};
use ashlar::gpu::{MipPath, Texture, TextureDesc};
use ashlar::gpu::{vk, Context, ContextOptions};
use crate::{Error, Result};

#[derive(clap::Args, Debug, Clone)]
pub struct TextureBenchArgs {
    /// Texture side (square)
    #[arg(long, default_value_t = 4096)]
    pub size: u32,
    /// Runs per measurement (the median is reported)
    #[arg(long, default_value_t = 3)]
    pub runs: usize,
    #[arg(long)]
    pub device: Option<String>,
}

fn texels(size: u32) -> Vec<u8> {
    // A smooth pattern with fine detail: mips have work to do, the data is not all zeros.
    let mut v = Vec::with_capacity((size * size * 4) as usize);
    for y in 0..size {
        for x in 0..size {
            v.extend_from_slice(&[(x ^ y) as u8, (x.wrapping_mul(3) + y) as u8, (y / 3) as u8, 255]);
        }
    }
    v
}

fn time<T>(f: impl FnOnce() -> Result<T>) -> Result<(Duration, T)> {
    let t = Instant::now();
    let v = f()?;
    Ok((t.elapsed(), v))
}

pub fn run(args: &TextureBenchArgs) -> Result<()> {
    let runs = args.runs.max(1);
    let ctx = Context::new(&ContextOptions { device: args.device.clone(), pipeline_cache: crate::settings::pipeline_cache_dir(), ..Default::default() })?;
    let d = ctx.device();
    let n = args.size;
    let level0 = vec![texels(n)];
    let bytes = level0[0].len();
    let format = vk::Format::R8G8B8A8_UNORM;
    let desc = |mipmaps, force_cpu_mips| TextureDesc { mipmaps, force_cpu_mips, ..TextureDesc::d2(n, n, format, &level0) };
    println!("ashlar bench texture: {n}x{n} RGBA8 ({:.0} MB), {runs} runs each (medians), on {}", bytes as f64 / 1e6, ctx.adapter().name);

    let mut plain = Vec::new();
    let mut blit = Vec::new();
    let mut cpu = Vec::new();
    let mut cpu_compute = Vec::new();
    let mut memcpy = Vec::new();
    let mut dst = vec![0u8; bytes];
    for _ in 0..runs {
        plain.push(time(|| Ok(Texture::upload(d, "plain", &desc(false, false))?))?.0);
        let (t, tex) = time(|| Ok(Texture::upload(d, "blit", &desc(true, false))?))?;
        if tex.path != MipPath::Blit {
            return Err(Error::Usage("this device cannot blit RGBA8; nothing to compare".into()));
        }
        blit.push(t);
        cpu.push(time(|| Ok(Texture::upload(d, "cpu", &desc(true, true))?))?.0);
        cpu_compute.push(time(|| Ok(mips_cpu::chain(&level0[0], n, n, Encoding::Unorm8, mips_cpu::box_reduce)))?.0);
        let t = Instant::now();
        dst.copy_from_slice(std::hint::black_box(&level0[0]));
        std::hint::black_box(&dst);
        memcpy.push(t.elapsed());
    }
    let (plain, blit, cpu, cpu_compute, memcpy) = (median(plain), median(blit), median(cpu), median(cpu_compute), median(memcpy));
    let mbps = |t: Duration| bytes as f64 / 1e6 / t.as_secs_f64();
    println!("\n1. mip chain (upload included)");
    println!("   level 0 only (baseline)       {:8.1} ms  1.00x", ms(plain));
    println!("   + blit chain (vkCmdBlitImage) {:8.1} ms  {:5.2}x   chain alone {:.1} ms", ms(blit), ratio(blit, plain), ms(blit.saturating_sub(plain)));
    println!(
        "   + CPU box chain               {:8.1} ms  {:5.2}x   chain alone {:.1} ms (its CPU filter {:.1} ms)",
        ms(cpu),
        ratio(cpu, plain),
        ms(cpu.saturating_sub(plain)),
        ms(cpu_compute)
    );
    println!("   CPU chain / blit chain: {:.2}x", ratio(cpu.saturating_sub(plain), blit.saturating_sub(plain)));
    println!("\n2. upload throughput (staging copy + one-shot submit)");
    println!("   memcpy of the same bytes (baseline) {:8.0} MB/s  1.00x", mbps(memcpy));
    println!("   texture upload                      {:8.0} MB/s  {:5.2}x", mbps(plain), mbps(plain) / mbps(memcpy));
    Ok(())
}
